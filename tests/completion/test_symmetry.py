import time

import numpy as np
import pytest
import trimesh

from prednbv.completion.base import Completer, Predictions
from prednbv.completion.free_space import ViewFreeSpace
from prednbv.completion.symmetry import SymmetryCompleter
from prednbv.completion.symmetry_fit import fit_vertical_axis, reflect
from prednbv.errors import ConfigError, InvalidPointCloud
from prednbv.geometry import look_at_many
from prednbv.scene.scene import Scene
from prednbv.training.data import DataSpec


def _view(mesh, sensor="camera", direction=(2.0, 1.2, 1.0), free_space=False):
    """(points seen by the training data's sensor from ``direction`` bounding radii away, a dense true surface,
    the bounding radius[, the view's free space])."""
    scene = Scene(mesh, name="object")
    eye = scene.target_center + np.asarray(direction) * scene.target_radius
    device, T_world_sensor = DataSpec().sensor(sensor), look_at_many(eye[None], scene.target_center)[0]
    frame = device.capture(scene, T_world_sensor, np.random.default_rng(0))
    out = frame.target_points, trimesh.sample.sample_surface_even(mesh, 40000, seed=0)[0], scene.target_radius
    return (*out, ViewFreeSpace.from_frame(device, T_world_sensor, frame, 0.01 * scene.target_radius)) \
        if free_space else out


def _near_surface(points, surface, distance):
    from scipy.spatial import cKDTree

    return cKDTree(surface).query(points)[0] < distance


@pytest.mark.parametrize("sensor", ["camera", "lidar"])
@pytest.mark.parametrize("judged", [False, True])
def test_a_cylinder_seen_from_one_side_is_completed_by_its_axis(sensor, judged):
    mesh = trimesh.creation.cylinder(radius=0.5, height=2.0, sections=128)
    points, surface, radius, free = _view(mesh, sensor, free_space=True)
    many = SymmetryCompleter().complete_many(points, free_space=free if judged else None)
    new = many.cloud[~_near_surface(many.cloud, points, 1e-9)]
    assert len(new) > 2000
    assert _near_surface(new, surface, 0.01 * radius).mean() > 0.95
    assert (new[:, :2] @ [2.0, 1.2] < 0).mean() > 0.3  # much of it on the far side, out of sight
    assert many.agreement.min() > 0.8


def test_a_box_seen_from_a_corner_is_completed_by_its_mirror_planes():
    points, surface, radius = _view(trimesh.creation.box((1.0, 0.6, 1.5)))
    cloud = SymmetryCompleter().complete(points)
    new = cloud[~_near_surface(cloud, points, 1e-9)]
    assert len(new) > 1000
    assert _near_surface(new, surface, 0.02 * radius).mean() > 0.8
    assert (new[:, 1] < -0.28).sum() > 500  # the hidden -y face


def test_judged_by_the_views_free_space_no_copy_lies_where_the_sensor_saw_nothing():
    points, surface, radius, free = _view(trimesh.creation.box((1.0, 0.6, 1.5)), free_space=True)
    many = SymmetryCompleter().complete_many(points, free_space=free)
    new = many.cloud[~_near_surface(many.cloud, points, 1e-9)]
    assert len(new) > 500 and not free.is_free(new).any()
    assert _near_surface(new, surface, 0.02 * radius).mean() > 0.6  # a second plane 2 % off: the view can't tell
    assert many.agreement.shape == (len(many.cloud),) and ((many.agreement > 0) & (many.agreement <= 1)).all()


def test_a_plane_whose_mirror_lands_in_seen_empty_space_is_refused():
    """An L of two boxes seen from the side of its long leg: the mirror through the middle of the view maps the
    short leg to where the camera saw nothing; the surface alone cannot tell (the mirror lands far from any point)."""
    parts = [trimesh.creation.box((2.0, 0.4, 1.0)), trimesh.creation.box((0.4, 1.2, 1.0)).apply_translation(
        (0.8, 0.8, 0.0))]
    points, _, _, free = _view(trimesh.util.concatenate(parts), direction=(0.3, -2.5, 0.6), free_space=True)
    copies, _ = SymmetryCompleter().copies(points, np.random.default_rng(0), free)
    assert all(free.is_free(c).mean() < 0.1 for c in copies)


def test_a_shape_with_no_symmetry_comes_back_alone_with_zero_confidence():
    parts = [trimesh.creation.box((1, 1, 1)), trimesh.creation.box((0.5, 0.3, 2)).apply_translation((0.4, 0.3, 0.5)),
             trimesh.creation.cylinder(0.2, 1.0).apply_translation((-0.5, 0.2, 0.3))]
    points, _, _ = _view(trimesh.util.concatenate(parts))
    many = SymmetryCompleter().complete_many(points)
    np.testing.assert_array_equal(many.cloud, points)
    assert not many.agreement.any()  # it says it found nothing: no point is a prediction


class _Fixed(Completer):
    """A witness that predicts the same cloud whatever it sees."""

    def __init__(self, points):
        self.points = points

    def complete(self, points):
        return self.points


def test_a_witness_keeps_the_copies_of_weaker_symmetries_it_predicts_too():
    parts = [trimesh.creation.box((1, 1, 1)), trimesh.creation.box((0.5, 0.3, 2)).apply_translation((0.4, 0.3, 0.5)),
             trimesh.creation.cylinder(0.2, 1.0).apply_translation((-0.5, 0.2, 0.3))]
    points, surface, _ = _view(trimesh.util.concatenate(parts))
    alone = SymmetryCompleter().complete(points)  # no symmetry strong enough: the cloud alone
    far = SymmetryCompleter(witness=_Fixed(surface + 100.0)).complete(points)
    np.testing.assert_array_equal(alone, points)
    np.testing.assert_array_equal(far, points)  # a witness that agrees with nothing adds nothing
    truth = SymmetryCompleter(witness=_Fixed(surface)).complete_many(points)
    new = truth.cloud[~_near_surface(truth.cloud, points, 1e-9)]
    assert len(new) > 100  # weaker planes' copies where the true surface is
    radius = np.linalg.norm(points - points.mean(axis=0), axis=1).max()
    assert _near_surface(new, surface, 0.01 * radius * (1 + 1e-9)).all()  # each within 1 % of a witness point
    assert (truth.agreement > 0).all()


def test_deterministic_shapes_dtypes_and_fast():
    points, _, _ = _view(trimesh.creation.cylinder(radius=0.5, height=2.0, sections=128))
    completer = SymmetryCompleter(num_points=3000)
    tic = time.perf_counter()
    first = completer.complete_many(points)
    seconds = time.perf_counter() - tic
    second = completer.complete_many(points)
    assert isinstance(first, Predictions) and len(first.clouds) == 1
    assert first.cloud.shape == (3000, 3) and first.cloud.dtype == np.float64
    assert first.agreement.shape == (3000,) and first.agreement.dtype == np.float64
    assert ((first.agreement >= 0) & (first.agreement <= 1)).all()
    np.testing.assert_array_equal(first.cloud, second.cloud)
    np.testing.assert_array_equal(completer.complete(points), first.cloud)
    assert seconds < 1.0  # 0.02-0.3 s unloaded; the margin is for a loaded test machine


def test_the_axis_of_exact_circles_is_found():
    angle = np.tile(np.linspace(0, np.pi, 40), 5)
    z = np.repeat(np.arange(5.0), 40)
    r = 1.0 + 0.2 * z
    pts = np.stack([3 + r * np.cos(angle), -1 + r * np.sin(angle), z], axis=1)
    axis = fit_vertical_axis(pts, tolerance=1e-3, slice_height=0.5)
    np.testing.assert_allclose(axis.centre, [3, -1], atol=1e-9)
    assert axis.score == 1.0 and abs(axis.span_deg - 180) < 2


def test_reflect_is_an_involution():
    pts = np.random.default_rng(0).normal(size=(10, 3))
    n = np.array([np.cos(0.3), np.sin(0.3), 0.0])
    np.testing.assert_allclose(reflect(reflect(pts, n, 0.7), n, 0.7), pts)


def test_tiny_and_invalid_input():
    assert SymmetryCompleter().complete(np.zeros((1, 3))).shape == (1, 3)
    with pytest.raises(InvalidPointCloud):
        SymmetryCompleter().complete(np.full((4, 3), np.nan))
    with pytest.raises(ConfigError):
        SymmetryCompleter(turns=1)
    with pytest.raises(ConfigError):
        SymmetryCompleter(min_plane_score=2)
    with pytest.raises(ConfigError, match="witness must be a Completer"):
        SymmetryCompleter(witness="pointr_c")
    with pytest.raises(ConfigError, match="witness_radius"):
        SymmetryCompleter(witness_radius=0)


def test_a_copied_point_is_as_sure_as_its_symmetry_times_the_share_of_symmetries_that_predict_it():
    from prednbv.completion.symmetry import copy_confidence

    a, b = np.array([[0.0, 0, 0], [5.0, 0, 0]]), np.array([[0.0, 0, 0.001]])
    conf_a, conf_b = copy_confidence([a, b], [0.9, 0.6], radius=0.01)
    np.testing.assert_allclose(conf_a, [0.9 * 2 / 2, 0.9 * 1 / 2])
    np.testing.assert_allclose(conf_b, [0.6])
    np.testing.assert_allclose(copy_confidence([a], [0.7], radius=0.01)[0], [0.7, 0.7])


def test_the_tolerance_is_at_least_a_voxel_of_a_map_that_judges():
    from prednbv.planning.mapping.occupancy import OccupancyMap

    completer = SymmetryCompleter(tolerance=0.005)
    assert completer.metres(2.0) == pytest.approx(0.01)  # 0.5 % of a 2 m radius
    assert completer.metres(2.0, OccupancyMap(0.08)) == pytest.approx(0.08)  # the map tells points apart per voxel
    assert completer.metres(40.0, OccupancyMap(0.08)) == pytest.approx(0.2)


def test_fill_gaps_samples_each_chord_every_step():
    from prednbv.completion.cloud_sampling import fill_gaps

    pts = np.array([[0.0, 0, 0], [0.1, 0, 0], [5.0, 0, 0], [5.02, 0, 0]])
    filled = fill_gaps(pts, step=0.03, max_gap=0.5, neighbours=3)
    # 0 -> 0.1: floor(0.1 / 0.03) = 3 points at quarters; 5 -> 5.02 is within a step, 0.1 -> 5 beyond the gap
    np.testing.assert_allclose(np.sort(filled[:, 0]), [0.025, 0.05, 0.075])
    assert fill_gaps(pts[:1], 0.03, 0.5, 3).shape == (0, 3)


def test_spread_sample_keeps_the_sparse_points_a_random_sample_would_drop():
    from prednbv.completion.cloud_sampling import spread_sample

    rng = np.random.default_rng(0)
    cluster = rng.normal(scale=1e-3, size=(1000, 3))
    far = np.stack([np.arange(1.0, 11.0), np.zeros(10), np.zeros(10)], axis=1)
    keep = spread_sample(np.concatenate([cluster, far]) + 0.5, 11, rng)  # the cluster inside one cell
    assert len(keep) == len(np.unique(keep)) == 11
    assert (keep >= 1000).sum() >= 8  # a random 11 of 1010 holds 0.1 of the 10 far points on average


def test_a_lidar_like_plate_has_its_line_gaps_filled_on_the_plate():
    x, y = np.meshgrid(np.arange(0.0, 1.0001, 0.005), np.arange(0.0, 1.0001, 0.1))  # lines 0.1 apart
    plate = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    radius = np.linalg.norm(plate - plate.mean(axis=0), axis=1).max()  # 0.707
    cloud = SymmetryCompleter(num_points=20000, fill_step=0.01, fill_gap=0.16).complete(plate)
    assert np.abs(cloud[:, 2]).max() < 1e-12  # every chord of a plane lies on it
    gx, gy = np.meshgrid(np.linspace(0.05, 0.95, 30), np.linspace(0.05, 0.95, 30))
    grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
    from scipy.spatial import cKDTree

    gap = cKDTree(cloud).query(grid)[0]
    assert gap.max() < 0.01 * radius  # chords 0.1 long sampled every 1 % of the radius, 0.0071
    assert (cKDTree(plate).query(grid)[0] > 0.02).mean() > 0.5  # the lines alone leave most of it farther


def test_filled_and_judged_no_point_lies_where_the_sensor_saw_nothing():
    points, surface, radius, free = _view(trimesh.creation.box((1.0, 0.6, 1.5)), free_space=True)
    many = SymmetryCompleter(fill_gap=0.12).complete_many(points, free_space=free)
    new = many.cloud[~_near_surface(many.cloud, points, 1e-9)]
    assert len(new) > 1000 and not free.is_free(new).any()
    assert _near_surface(new, surface, 0.01 * radius).mean() > 0.6


def test_linearity_tells_scan_lines_from_a_grid_of_pixels():
    from prednbv.completion.cloud_sampling import linearity

    line = np.stack([np.arange(50.0), np.zeros(50), np.zeros(50)], axis=1)
    assert linearity(line, neighbours=5) == pytest.approx(1.0)  # neighbourhoods with one direction only
    gx, gy = np.meshgrid(np.arange(20.0), np.arange(20.0))
    grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
    assert linearity(grid, neighbours=5) == pytest.approx(0.0, abs=1e-9)  # itself and its 4 neighbours: a cross


# --------------------------------------------------------------------------------------------- gravity not known
def _turn(degrees: float, axis) -> np.ndarray:
    """(3, 3) rotation by ``degrees`` about the unit ``axis`` (Rodrigues)."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(np.radians(degrees) * np.asarray(axis) / np.linalg.norm(axis)).as_matrix()


def test_frame_towards_turns_a_direction_to_z_and_leaves_z_alone():
    from prednbv.completion.symmetry_fit import frame_towards

    d = np.array([1.0, 2.0, -2.0]) / 3.0
    R = frame_towards(d)
    np.testing.assert_allclose(R @ -d, [0, 0, 1], atol=1e-12)  # an axis has no sign: -d is the one above
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(frame_towards(np.array([0.0, 0, 1])), np.eye(3))


def test_a_leaning_axis_is_found_from_a_direction_15_degrees_off():
    """Half circles of radius 1 + 0.2 z (a cone's front) about an axis turned 50° about (1, 1, 0) through
    (0.3, -0.2, 0.5): from a guess 15° off, the fitted axis is the known one."""
    from prednbv.completion.symmetry_fit import fit_axis

    angle = np.tile(np.linspace(0, np.pi, 60), 21)
    z = np.repeat(np.linspace(0.0, 2.0, 21), 60)
    r = 1.0 + 0.2 * z
    local = np.stack([r * np.cos(angle), r * np.sin(angle), z], axis=1)
    R, through = _turn(50, (1, 1, 0)), np.array([0.3, -0.2, 0.5])
    points = local @ R.T + through
    axis_true = R[:, 2]
    guess = _turn(15, np.cross(axis_true, [1.0, 0, 0])) @ axis_true
    axis = fit_axis(points, guess, tolerance=1e-3, slice_height=0.05)
    found = axis.frame.T @ [0.0, 0, 1]
    assert abs(found @ axis_true) > np.cos(np.radians(0.1))
    centre = axis.frame.T @ [*axis.centre, 0.0]  # a point of the found axis, in the world
    off = (centre - through) - ((centre - through) @ axis_true) * axis_true
    assert np.linalg.norm(off) < 1e-3 and axis.score > 0.99


def _box_faces(size, step=0.02) -> np.ndarray:
    """Points every ``step`` on the +x, +y and +z faces of a box of ``size`` centred on the origin (what a corner
    view sees)."""
    half = np.asarray(size) / 2
    faces = []
    for axis in range(3):
        u, v = [a for a in range(3) if a != axis]
        gu, gv = np.meshgrid(np.arange(-half[u], half[u] + 1e-9, step), np.arange(-half[v], half[v] + 1e-9, step))
        face = np.zeros((gu.size, 3))
        face[:, axis], face[:, u], face[:, v] = half[axis], gu.ravel(), gv.ravel()
        faces.append(face)
    return np.concatenate(faces)


def test_a_turned_box_mirrors_in_its_own_planes_without_gravity():
    """Three faces of a 1 x 0.6 x 1.5 box (+x, +y, +z, as a corner view sees it) turned 35° about (1, -2, 0.5) and
    moved to (2, -1, 0.5): the planes found that predict (score > 0.8, support > 0.2, new > 5 %) are the box's own,
    normals R eᵢ to 1°, through its centre to 3 % of the radius (the offset comes from the extent along the normal:
    a face mirrored onto itself slides along itself, whatever the offset); the upright search finds none."""
    from prednbv.completion.symmetry_fit import principal_directions, surface
    from prednbv.completion.symmetry_planes import find_planes

    R, centre = _turn(35, (1, -2, 0.5)), np.array([2.0, -1.0, 0.5])
    points = _box_faces((1.0, 0.6, 1.5)) @ R.T + centre
    surf, radius = surface(points), np.linalg.norm(points - points.mean(axis=0), axis=1).max()
    sample = points[np.random.default_rng(0).choice(len(points), 300, replace=False)]
    planes = [p for p in find_planes(surf, sample, 0.005 * radius, poles=principal_directions(points, surf.normals))
              if p.score > 0.8 and p.support > 0.2 and p.new > 0.05]
    assert len(planes) >= 2
    for p in planes:
        face = np.abs(R.T @ p.normal)
        assert face.max() > np.cos(np.radians(1.0))  # a face normal of the box
        assert abs(p.normal @ centre - p.offset) < 0.03 * radius  # through the box's centre
    copies, _ = SymmetryCompleter().copies(points, np.random.default_rng(0))
    assert not copies  # gravity assumed, none of the tilted planes is vertical


def test_a_turned_box_seen_from_a_corner_is_completed_without_gravity():
    """The rendered view of the same box turned (it sees the +x and +y faces): its mirrored copies land on its
    surface, on the hidden -y face."""
    R = _turn(35, (1, -2, 0.5))
    box = trimesh.creation.box((1.0, 0.6, 1.5))
    box.apply_transform(np.block([[R, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]))
    points, true_surface, radius = _view(box)
    copies = SymmetryCompleter(orientation="free").copies(points, np.random.default_rng(0))[0]
    new = np.concatenate(copies)
    assert _near_surface(new, true_surface, 0.02 * radius).mean() > 0.8
    hidden = (new @ R[:, 1] < -0.28) & _near_surface(new, true_surface, 0.02 * radius)
    assert hidden.sum() > 400  # the view sees +x and +y (1309 and 540 points): the y plane mirrors +y onto -y


@pytest.mark.parametrize("orientation", ["free", "both"])
def test_a_lying_cylinder_is_completed_by_its_axis_without_gravity(orientation):
    """A cylinder turned 90° (lying, its axis along x), seen from one side: no vertical axis; the free one (with
    ``both`` too: gravity first, and no vertical axis passes)."""
    mesh = trimesh.creation.cylinder(radius=0.5, height=2.0, sections=128)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    points, surface, radius = _view(mesh, direction=(0.4, 2.0, 1.0))
    assert SymmetryCompleter().rotation(points, radius) is None
    cloud = SymmetryCompleter(orientation=orientation).complete(points)
    new = cloud[~_near_surface(cloud, points, 1e-9)]
    assert len(new) > 2000 and _near_surface(new, surface, 0.01 * radius).mean() > 0.95
    assert (new[:, 1] < -0.2).mean() > 0.2  # the far side, out of sight


def test_an_unknown_orientation_is_refused():
    with pytest.raises(ConfigError, match="orientation must be one of upright, free, both"):
        SymmetryCompleter(orientation="sideways")
