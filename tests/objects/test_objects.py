"""Procedural objects: grounded, finite, plausibly sized, closed parts, deterministic, rescalable, validated."""

import dataclasses

import numpy as np
import pytest

from prednbv import objects
from prednbv.errors import InvalidSceneConfig
from prednbv.objects import _mesh
from prednbv.objects.gallery import entries

# (min, max) of the largest bounding-box side, metres, over the parameter ranges of each (class, family).
SIZES = {
    ("airplane", "classic"): (8, 80), ("airplane", "airliner"): (24, 80), ("airplane", "fighter"): (14, 24),
    ("airplane", "glider"): (15, 27), ("airplane", "propeller"): (10, 44),
    ("rocket", "classic"): (15, 115), ("rocket", "heavy"): (45, 80), ("rocket", "soyuz"): (38, 52),
    ("rocket", "sounding"): (6, 20),
    ("tower", "classic"): (15, 80), ("tower", "clock_tower"): (20, 105), ("tower", "church"): (20, 105),
    ("tower", "silo"): (12, 80), ("tower", "water_tower"): (18, 60), ("tower", "chimney"): (30, 152),
    ("tower", "lattice_mast"): (30, 130), ("tower", "pylon"): (15, 47),
    ("train", "classic"): (30, 140), ("train", "diesel_freight"): (40, 190), ("train", "steam"): (15, 150),
    ("watercraft", "classic"): (20, 130), ("watercraft", "cruise_ship"): (120, 320),
    ("watercraft", "patrol_boat"): (20, 65), ("watercraft", "motor_yacht"): (20, 75),
    ("watercraft", "sailing_yacht"): (9, 55),
    ("bridge", None): (40, 200), ("building", None): (10, 160), ("wind_turbine", None): (40, 190),
    ("crane", "tower"): (30, 130), ("crane", "gantry"): (40, 150), ("crane", "crawler"): (30, 110),
    ("storage_tank", "vertical"): (10, 155), ("storage_tank", "sphere"): (10, 90),
    ("storage_tank", "bullet"): (6, 45), ("storage_tank", "gasholder"): (10, 70),
    ("radar", "radome"): (12, 70), ("radar", "dish"): (8, 90), ("radar", "array"): (15, 50),
    ("house", "gable"): (6, 25), ("house", "hip"): (6, 25), ("house", "l_shape"): (6, 32), ("house", "barn"): (10, 45),
    **{("composite", f): (3, 60) for f in objects.families("composite")},
}
ROWS = entries()
SEEDS = range(4)

# Vertex and face counts and vertex sums of the original eight classes' objects, recorded before families existed:
# family="classic" must keep building them.
LEGACY = {
    ("airplane", 0): (1038, 1984, (442.25223, 0.003939, 3408.229646)),
    ("airplane", 1): (874, 1672, (1210.667112, 0.003678, 3263.566998)),
    ("airplane", 2): (1038, 1984, (748.238523, 0.001401, 2401.507766)),
    ("airplane", 3): (754, 1432, (1149.901959, 0.000881, 1124.236886)),
    ("rocket", 0): (682, 1320, (-531.454406, 528.755161, 20891.230511)),
    ("rocket", 1): (1180, 2296, (-1278.190056, -0.0, 23654.636561)),
    ("rocket", 2): (700, 1360, (240.688646, 240.688646, 11798.163038)),
    ("rocket", 3): (768, 1496, (-0.0, 0.0, 7286.824616)),
    ("tower", 0): (220, 424, (-0.0, 0.0, 3947.467672)),
    ("tower", 1): (498, 908, (-1540.018389, -0.0, 19514.617994)),
    ("tower", 2): (272, 520, (-621.652933, 0.0, 4217.749228)),
    ("tower", 3): (230, 440, (-520.171544, 0.0, 3640.97063)),
    ("train", 0): (1908, 3568, (4028.711923, -0.000261, 2483.446499)),
    ("train", 1): (1142, 2144, (1680.842256, -0.0, 1551.773734)),
    ("train", 2): (2334, 4384, (1032.465857, -0.0, 3459.486843)),
    ("train", 3): (2052, 3856, (9216.221792, -0.000216, 2750.91585)),
    ("watercraft", 0): (500, 964, (941.666315, -0.0, 1177.959864)),
    ("watercraft", 1): (466, 912, (8037.46418, -0.0, 3739.700534)),
    ("watercraft", 2): (460, 896, (1484.712891, -0.0, 865.191746)),
    ("watercraft", 3): (460, 896, (1754.783963, -0.0, 1030.808382)),
    ("bridge", 0): (922, 1552, (0.0, -0.0, 16808.355427)),
    ("bridge", 1): (582, 944, (-0.0, 0.0, 24121.055231)),
    ("bridge", 2): (1002, 1680, (-0.0, -0.0, 18355.217485)),
    ("bridge", 3): (942, 1584, (-0.0, 0.0, 24169.779784)),
    ("building", 0): (130, 208, (-0.0, -0.0, 1722.542811)),
    ("building", 1): (134, 224, (111.222826, 216.939289, 2894.204232)),
    ("building", 2): (424, 688, (725.011861, 83.545095, 27660.845086)),
    ("building", 3): (290, 464, (-70.92841, 0.0, 16238.136644)),
    ("wind_turbine", 0): (338, 648, (896.018748, 1280.440398, 20973.044249)),
    ("wind_turbine", 1): (338, 648, (762.823392, 2669.305495, 18376.908032)),
    ("wind_turbine", 2): (338, 648, (818.161714, -1443.302497, 13206.436219)),
    ("wind_turbine", 3): (338, 648, (535.768388, -131.644677, 9561.844821)),
}


def test_registry_lists_the_paper_classes_first():
    assert objects.PAPER_CLASSES == ("airplane", "rocket", "tower", "train", "watercraft")
    assert objects.CLASSES[:8] == objects.PAPER_CLASSES + ("bridge", "building", "wind_turbine")
    assert set(SIZES) == set(ROWS)


@pytest.mark.parametrize("name,family", ROWS)
def test_grounded_finite_sized_closed(name, family):
    for seed in SEEDS:
        mesh = objects.generate(name, seed, family=family)
        assert len(mesh.faces) >= 40 and np.isfinite(mesh.vertices).all()
        lo, hi = mesh.bounds
        assert lo[2] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose((lo + hi)[:2] / 2, 0.0, atol=1e-9)
        low, high = SIZES[name, family]
        assert low <= mesh.extents.max() <= high, (name, family, seed, mesh.extents)
        # closed parts wound outward: every edge in two faces, consistent winding, positive volume
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0


@pytest.mark.parametrize("name,family", ROWS)
def test_same_seed_same_bits_other_seed_other_mesh(name, family):
    a, b = objects.generate(name, 7, family=family), objects.generate(name, 7, family=family)
    c = objects.generate(name, 8, family=family)
    assert a.vertices.tobytes() == b.vertices.tobytes() and a.faces.tobytes() == b.faces.tobytes()
    assert a.vertices.shape != c.vertices.shape or not np.array_equal(a.vertices, c.vertices)


@pytest.mark.parametrize("key", sorted(LEGACY))
def test_classic_family_builds_the_original_objects(key):
    name, seed = key
    mesh = objects.generate(name, seed, family="classic" if objects.families(name) else None)
    vertices, faces, sums = LEGACY[key]
    assert (len(mesh.vertices), len(mesh.faces)) == (vertices, faces)
    np.testing.assert_allclose(mesh.vertices.sum(axis=0), sums, rtol=1e-6, atol=1e-4)


@pytest.mark.parametrize("name", [n for n in objects.CLASSES if objects.families(n)])
def test_families_are_drawn_and_pinning_one_changes_nothing_else(name):
    drawn = {objects.generate_with_params(name, seed)[1].family for seed in range(40)}
    assert len(drawn) >= min(3, len(objects.families(name)))
    for seed in range(3):
        mesh, params = objects.generate_with_params(name, seed)
        pinned = objects.generate(name, seed, family=params.family)
        assert pinned.vertices.tobytes() == mesh.vertices.tobytes()


def _check_ranges(params):
    for f in dataclasses.fields(params):
        value = getattr(params, f.name)
        if "range" in f.metadata:
            assert f.metadata["range"][0] <= value <= f.metadata["range"][1], (f.name, value)
        elif "choices" in f.metadata:
            assert value in f.metadata["choices"]
        elif value is not None:
            _check_ranges(value)  # a family's own parameters


@pytest.mark.parametrize("name", objects.CLASSES)
def test_sampled_params_lie_in_documented_ranges(name):
    module = objects.module(name)
    rng = np.random.default_rng(0)
    for _ in range(60):
        _check_ranges(module.sample_params(rng))


def test_unknown_family_names_the_known_ones():
    with pytest.raises(InvalidSceneConfig, match="unknown family 'blimp'.*airliner.*fighter"):
        objects.generate("airplane", 0, family="blimp")
    with pytest.raises(InvalidSceneConfig, match="its families: none"):
        objects.generate("bridge", 0, family="arch")


def test_hand_made_family_params_build_and_are_checked():
    from prednbv.objects.airplane import AirplaneParams, build
    from prednbv.objects.families.fighter import FighterParams

    default = build(AirplaneParams(family="fighter"))  # the family's default parameters
    assert 14.0 <= default.extents.max() <= 24.0
    assert build(AirplaneParams(family="fighter", variant=FighterParams(length=20.0))).extents[0] > 19.0
    with pytest.raises(InvalidSceneConfig, match="FighterParams"):
        build(AirplaneParams(family="glider", variant=FighterParams()))
    with pytest.raises(InvalidSceneConfig, match=r"length must be in \[14.0, 22.0\]"):
        FighterParams(length=40.0)


def test_size_rescales_largest_side_and_keeps_ground():
    mesh, params = objects.generate_with_params("rocket", 3, size=12.5)
    assert mesh.extents.max() == pytest.approx(12.5)
    assert mesh.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
    assert type(params).__name__ == "RocketParams"
    big = objects.generate("rocket", 3)
    np.testing.assert_allclose(mesh.vertices, big.vertices * 12.5 / big.extents.max())


def test_generator_seed_is_advanced():
    rng = np.random.default_rng(1)
    a, b = objects.generate("train", rng), objects.generate("train", rng)
    assert a.vertices.shape != b.vertices.shape or not np.array_equal(a.vertices, b.vertices)


def test_unknown_class_names_the_known_ones():
    with pytest.raises(InvalidSceneConfig, match="unknown object class 'blimp'.*airplane.*watercraft.*composite"):
        objects.generate("blimp", 0)


@pytest.mark.parametrize("size", [0.0, -3.0, float("nan"), float("inf"), True])
def test_bad_size(size):
    with pytest.raises(InvalidSceneConfig, match="size"):
        objects.generate("tower", 0, size=size)


@pytest.mark.parametrize("seed", [-1, 1.5, "0", True])
def test_bad_seed(seed):
    with pytest.raises(InvalidSceneConfig, match="seed"):
        objects.generate("tower", seed)


def test_params_are_validated_against_their_ranges():
    from prednbv.objects.airplane import AirplaneParams, build

    with pytest.raises(InvalidSceneConfig, match=r"span must be in \[10.0, 60.0\]"):
        AirplaneParams(span=500.0)
    with pytest.raises(InvalidSceneConfig, match="engines must be one of"):
        AirplaneParams(engines=7)
    with pytest.raises(InvalidSceneConfig, match="family must be one of"):
        AirplaneParams(family="zeppelin")
    span = build(AirplaneParams(span=40.0, wing_sweep=0.0, wing_dihedral=0.0)).extents[1]
    assert span == pytest.approx(40.0, rel=0.02)  # straight wings: the y extent is the span


def test_airplane_engine_count_changes_geometry():
    from prednbv.objects.airplane import AirplaneParams, build

    counts = [len(build(AirplaneParams(engines=n)).faces) for n in (0, 2, 4)]
    assert counts[0] < counts[1] < counts[2]


def test_composite_size_is_exact_and_symmetry_holds():
    from prednbv.objects.composite import CompositeParams, build

    for family, flip in (("mirror", [1, -1, 1]), ("mirror2", [-1, 1, 1])):
        mesh = build(CompositeParams(family=family, size=10.0, detail_seed=5))
        assert mesh.extents.max() == pytest.approx(10.0)
        from scipy.spatial import cKDTree

        assert cKDTree(mesh.vertices).query(mesh.vertices * flip)[0].max() < 1e-6
    rot = build(CompositeParams(family="rot4", size=10.0, detail_seed=5))
    turned = rot.vertices[:, [1, 0, 2]] * [-1, 1, 1]
    from scipy.spatial import cKDTree

    assert cKDTree(rot.vertices).query(turned)[0].max() < 1e-6


def test_box_primitive_is_a_closed_unit_cube():
    part = _mesh.boxes([[0.0, 0.0, 0.5]], [[1.0, 2.0, 1.0]])
    mesh = _mesh.grounded(*part)
    assert mesh.volume == pytest.approx(2.0) and mesh.is_watertight
    np.testing.assert_allclose(mesh.extents, [1.0, 2.0, 1.0])


def test_strut_cylinder_volume_and_cone():
    cyl = _mesh.grounded(*_mesh.struts([[0, 0, 0]], [[0, 0, 3.0]], 1.0, sides=64))
    assert cyl.volume == pytest.approx(np.pi * 3.0, rel=0.01)
    cone = _mesh.grounded(*_mesh.struts([[0, 0, 0]], [[2.0, 0, 0]], 1.0, 0.0, sides=64))
    assert cone.volume == pytest.approx(np.pi * 2.0 / 3.0, rel=0.01) and cone.is_watertight


@pytest.mark.parametrize("part,volume", [
    (_mesh.ellipsoids([[0, 0, 0]], [[1.0, 2.0, 3.0]], m=64, k=32), 8.0 * np.pi),
    (_mesh.capsules([[0, 0, 0]], [[0, 0, 2.0]], 1.0, m=64, k=16), 2.0 * np.pi + 4.0 / 3.0 * np.pi),
    (_mesh.pyramids([[0, 0, 0]], [[1.0, 2.0]], 3.0), 8.0),
    (_mesh.gables([[0, 0, 0]], [[4.0, 2.0]], 1.0), 4.0),
])
def test_new_primitives_are_closed_with_the_right_volume(part, volume):
    mesh = _mesh.grounded(*part)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume == pytest.approx(volume, rel=0.01)


def test_lattice_spans_its_ends_and_tapers():
    mesh = _mesh.grounded(*_mesh.lattice([0, 0, 0], [0, 0, 10.0], 1.0, 0.5, panels=5, chords=3, chord_r=0.05))
    assert mesh.is_watertight and mesh.extents[2] == pytest.approx(10.0 + 0.1, abs=0.1)
    top = mesh.vertices[mesh.vertices[:, 2] > 9.9]
    assert np.linalg.norm(top[:, :2] - mesh.vertices[:, :2].mean(axis=0), axis=1).max() < 0.7
