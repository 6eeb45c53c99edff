"""Procedural objects: grounded, finite, plausibly sized, closed parts, deterministic, rescalable, validated."""

import dataclasses

import numpy as np
import pytest

from prednbv import objects
from prednbv.errors import InvalidSceneConfig
from prednbv.objects import _mesh

# (min, max) of the largest bounding-box side, metres, over the class's parameter ranges.
PLAUSIBLE = {"airplane": (8.0, 80.0), "rocket": (15.0, 115.0), "tower": (15.0, 80.0), "train": (30.0, 140.0),
             "watercraft": (20.0, 130.0), "bridge": (40.0, 200.0), "building": (10.0, 160.0),
             "wind_turbine": (40.0, 190.0)}
SEEDS = range(6)


def test_registry_lists_the_paper_classes_first():
    assert objects.PAPER_CLASSES == ("airplane", "rocket", "tower", "train", "watercraft")
    assert objects.CLASSES[:5] == objects.PAPER_CLASSES and set(PLAUSIBLE) == set(objects.CLASSES)


@pytest.mark.parametrize("name", objects.CLASSES)
def test_grounded_finite_sized_closed(name):
    for seed in SEEDS:
        mesh = objects.generate(name, seed)
        assert len(mesh.faces) > 100 and np.isfinite(mesh.vertices).all()
        lo, hi = mesh.bounds
        assert lo[2] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose((lo + hi)[:2] / 2, 0.0, atol=1e-9)
        low, high = PLAUSIBLE[name]
        assert low <= mesh.extents.max() <= high, (name, seed, mesh.extents)
        # closed parts wound outward: every edge in two faces, consistent winding, positive volume
        assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0


@pytest.mark.parametrize("name", objects.CLASSES)
def test_same_seed_same_bits_other_seed_other_mesh(name):
    a, b, c = objects.generate(name, 7), objects.generate(name, 7), objects.generate(name, 8)
    assert a.vertices.tobytes() == b.vertices.tobytes() and a.faces.tobytes() == b.faces.tobytes()
    assert a.vertices.shape != c.vertices.shape or not np.array_equal(a.vertices, c.vertices)


@pytest.mark.parametrize("name", objects.CLASSES)
def test_sampled_params_lie_in_documented_ranges(name):
    module = objects.module(name)
    rng = np.random.default_rng(0)
    for _ in range(50):
        params = module.sample_params(rng)
        for f in dataclasses.fields(params):
            value = getattr(params, f.name)
            if "range" in f.metadata:
                assert f.metadata["range"][0] <= value <= f.metadata["range"][1], (f.name, value)
            else:
                assert value in f.metadata["choices"]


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
    with pytest.raises(InvalidSceneConfig, match="unknown object class 'blimp'.*airplane.*watercraft"):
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
    span = build(AirplaneParams(span=40.0, wing_sweep=0.0, wing_dihedral=0.0)).extents[1]
    assert span == pytest.approx(40.0, rel=0.02)  # straight wings: the y extent is the span


def test_airplane_engine_count_changes_geometry():
    from prednbv.objects.airplane import AirplaneParams, build

    counts = [len(build(AirplaneParams(engines=n)).faces) for n in (0, 2, 4)]
    assert counts[0] < counts[1] < counts[2]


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
