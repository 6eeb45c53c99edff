from dataclasses import replace

import numpy as np
import pytest
import trimesh

from prednbv.errors import ConfigError
from prednbv.geometry import look_at
from prednbv.planning import make_planner
from prednbv.planning.baselines.basic_nbv import (
    BasicNBVOptions,
    BasicNBVPlanner,
    Geometry,
    camera_rays,
    sphere_poses,
    view_gains,
)
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner, run_episode
from prednbv.planning.mapping.occupancy import OccupancyMap
from prednbv.planning.mapping.raycast import (
    BLOCKING,
    COUNTED,
    VoxelCodes,
    counted_per_ray,
    near_keys,
    occupied_keys,
    ray_voxels,
    unknown_mask,
)
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera


def _grid(lo, hi):
    axes = [np.arange(a, b) for a, b in zip(lo, hi, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def _hand_map(free_lo, free_hi, unknown=(), walls=(), resolution=1.0):
    """A map at ``resolution`` whose voxels in [free_lo, free_hi) are free except the ``unknown`` keys (never
    observed) and the ``walls`` keys (occupied)."""
    m = OccupancyMap(resolution)
    keys = _grid(free_lo, free_hi)
    drop = {tuple(k) for k in (*unknown, *walls)}
    free = np.array([k for k in keys.tolist() if tuple(k) not in drop])
    m.tree.updateNodes((free + 0.5) * resolution, False, lazy_eval=True)
    for key in walls:
        centre = (np.asarray(key) + 0.5) * resolution
        m.insert_hits(centre[None], origin=centre)  # origin in the hit voxel: no ray, only the hit
    m.tree.updateInnerOccupancy()
    return m


def _block(lo, hi):
    return [tuple(k) for k in _grid(lo, hi).tolist()]


# ----------------------------------------------------------------------------- the traversal
def test_traversal_is_face_connected_and_starts_at_the_origin_voxel():
    rng = np.random.default_rng(0)
    origins, directions = rng.uniform(-5, 5, (300, 3)), rng.normal(size=(300, 3))
    rays = ray_voxels(origins, directions, 7.3, 0.7)
    for keys, valid, origin in zip(rays.keys, rays.valid, origins, strict=True):
        keys = keys[valid]
        assert np.array_equal(keys[0], np.floor(origin / 0.7))
        assert np.all(np.abs(np.diff(keys, axis=0)).sum(axis=1) == 1)  # each step crosses exactly one face


def test_traversal_matches_a_fine_march():
    rng = np.random.default_rng(1)
    origins, directions = rng.uniform(-3, 3, (40, 3)), rng.normal(size=(40, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    rays = ray_voxels(origins, directions, 4.0, 0.5)
    t = np.linspace(0, 4.0, 40001)
    for r in range(40):
        march = np.floor((origins[r] + t[:, None] * directions[r]) / 0.5).astype(int)
        march = march[np.r_[True, np.any(np.diff(march, axis=0) != 0, axis=1)]]
        exact = rays.keys[r][rays.valid[r]]
        assert {tuple(k) for k in march} <= {tuple(k) for k in exact}
        assert len(exact) - len(march) <= 1  # only a sliver of a voxel at a corner can escape the march


def test_box_clipping_keeps_the_voxels_inside_the_box():
    rng = np.random.default_rng(2)
    origins, directions = rng.uniform(-6, 6, (200, 3)), rng.normal(size=(200, 3))
    box = np.array([[-3, -2, -1], [2, 3, 1]])
    full, clipped = ray_voxels(origins, directions, 9.0, 1.0), ray_voxels(origins, directions, 9.0, 1.0, box)
    for r in range(200):
        keys = full.keys[r][full.valid[r]]
        inside = keys[np.all((keys >= box[0]) & (keys <= box[1]), axis=1)]
        assert np.array_equal(inside, clipped.keys[r][clipped.valid[r]])


def test_first_blocking_voxel_is_octomaps_cast_ray():
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    m = OccupancyMap(0.1, max_free_range=6.0)
    m.insert(DepthCamera(64, 48, fov_deg=60).capture(Scene(box), look_at([4.0, 0, 0], [0, 0, 0])))
    origin = np.array([4.0, 0.03, 0.02])
    directions = np.array([-1.0, 0, 0]) + np.random.default_rng(3).normal(scale=0.08, size=(40, 3))
    occupied = occupied_keys(m, 0.1)
    codes = VoxelCodes(occupied, np.full(len(occupied), BLOCKING))(ray_voxels(np.tile(origin, (40, 1)), directions,
                                                                                8.0, 0.1).keys)
    rays = ray_voxels(np.tile(origin, (40, 1)), directions, 8.0, 0.1)
    for r in range(40):
        end = np.zeros(3)
        hit = m.tree.castRay(origin, directions[r], end, ignoreUnknownCells=True, maxRange=8.0)
        blocked = (codes[r] == BLOCKING) & rays.valid[r]
        assert hit == blocked.any()
        if hit:
            assert np.array_equal(rays.keys[r][blocked.argmax()], np.floor(end / 0.1))


# ----------------------------------------------------------------------------- counting unknown voxels
def test_ray_counts_a_known_block_and_stops_at_a_wall():
    block = _block([5, -1, -1], [8, 2, 2])  # 3 x 3 x 3 unknown voxels, x = 5..7
    codes = VoxelCodes(np.array(block + [(10, 0, 0)]), [COUNTED] * len(block) + [BLOCKING])
    origin = np.array([[0.5, 0.5, 0.5]])
    along_x = np.array([[1.0, 0, 0]])
    assert counted_per_ray(origin, along_x, 20.0, 1.0, codes)[0] == 3
    assert counted_per_ray(origin, along_x, 6.2, 1.0, codes)[0] == 2  # range ends inside voxel 6
    wall = VoxelCodes(np.array(block + [(6, 0, 0)]), [COUNTED] * len(block) + [BLOCKING])
    assert counted_per_ray(origin, along_x, 20.0, 1.0, wall)[0] == 1  # only voxel 5 lies before the wall
    diagonal = np.array([[1.0, 1.0, 0.0]])  # through (5,5,0): misses the block entirely
    assert counted_per_ray(origin, diagonal, 20.0, 1.0, codes)[0] == 0


def test_view_gains_on_a_hand_built_map():
    block = _block([5, -1, -1], [8, 2, 2])
    beyond = _block([11, -1, -1], [13, 2, 2])
    m = _hand_map([-2, -3, -3], [14, 4, 4], unknown=block + beyond, walls=_block([9, -1, -1], [10, 2, 2]))
    eye = np.array([0.5, 0.5, 0.5])
    pose = look_at(eye, eye + [1.0, 0, 0])[None]
    geometry = Geometry(eye, 1.0, 20.0, 1.0, 0.1)
    forward = np.array([[0.0, 0.0, 1.0]])  # the optical axis: along world +x
    assert view_gains(m, pose, forward, geometry, None)[0] == 3  # the block; the voxels past the wall are hidden
    # every unknown voxel of the map outside the free box counts too when no region is given: look away instead
    away = look_at(eye, eye + [0.0, 0, 1.0])[None]
    assert view_gains(m, away, forward, geometry, None)[0] == 20.0 - 3.5 + 0.5  # from z = 4 to the 20 m range
    near = near_keys(np.array([[6.5, 0.5, 0.5]]), 1.0, 1.0)  # the block's centre voxel and its 6 neighbours
    counted = near[unknown_mask(m, near, 1.0)]
    assert len(counted) == 7
    assert view_gains(m, pose, forward, geometry, counted)[0] == 3
    assert view_gains(m, away, forward, geometry, counted)[0] == 0


def test_near_keys_is_the_centre_distance_rule():
    points = np.array([[0.2, 0.3, 0.1], [2.6, 0.1, 0.9]])
    keys = near_keys(points, 0.5, 2.0)
    grid = _grid([-8, -8, -8], [14, 8, 8])
    distance = np.linalg.norm((grid + 0.5)[:, None] * 0.5 - points[None], axis=2).min(axis=1)
    expected = grid[distance <= 1.0]
    assert {tuple(k) for k in keys.tolist()} == {tuple(k) for k in expected.tolist()}


def test_coarse_voxels_follow_octomaps_inner_node_rule():
    fine = _hand_map([0, 0, 0], [1, 1, 1], resolution=0.5)  # one fine voxel free: cube (0,0,0) of 1 m is known
    keys = np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0]])
    assert unknown_mask(fine, keys, 1.0).tolist() == [False, True, True]
    assert unknown_mask(fine, keys, 0.5).tolist() == [False, True, True]  # at the map resolution: its labels
    wall = _hand_map([0, 0, 0], [0, 0, 0], walls=[(1, 1, 1)], resolution=0.5)
    assert occupied_keys(wall, 1.0).tolist() == [[0, 0, 0]]


# ----------------------------------------------------------------------------- candidates and options
def test_default_views_look_at_the_centre_from_just_below_it():
    center = np.array([1.0, 2.0, 3.0])
    poses = sphere_poses(center, 10.0, 92.0, 30.0)
    assert poses.shape == (12, 4, 4)
    np.testing.assert_allclose(np.linalg.norm(poses[:, :3, 3] - center, axis=1), 10.0)
    np.testing.assert_allclose(poses[:, 2, 3], 3.0 - 10.0 * np.sin(np.radians(2.0)))
    aim = (center - poses[:, :3, 3]) / 10.0
    np.testing.assert_allclose(np.einsum("ki,ki->k", poses[:, :3, 2], aim), 1.0)


def test_release_views_are_level_headings_that_include_the_centre():
    poses = sphere_poses(np.zeros(3), 17.0, 92.0, 30.0, yaw_step_deg=30.0)
    assert poses.shape == (144, 4, 4)
    np.testing.assert_allclose(poses[:, 2, 2], 0.0, atol=1e-12)  # optical axes level
    toward = -poses[::12, :3, 3] / np.linalg.norm(poses[::12, :3, 3], axis=1, keepdims=True)
    axes = poses[:, :3, 2].reshape(12, 12, 3)
    assert np.all(np.einsum("pyi,pi->py", axes, toward).max(axis=1) > np.cos(np.radians(2.1)))


def test_camera_rays_span_the_field_of_view():
    d = camera_rays(30, 90.0)
    assert d.shape == (900, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    tan = d[:, :2] / d[:, 2:]
    assert np.abs(tan).max() == pytest.approx(29 / 30)  # the outer pixel centres of a 90° pinhole: tan 45° · 29/30


def test_options_validate_and_release():
    for bad in ({"orientation": "spin"}, {"region": "near"}, {"distances": "metres"}, {"near_target": 0},
                {"latitude_deg": 180}, {"rays": 2.5}, {"fov_deg": 0}, {"yaw_step_deg": 0}):
        with pytest.raises(ConfigError):
            BasicNBVOptions(**bad)
    release = BasicNBVOptions.release()
    assert (release.orientation, release.region, release.distances) == ("yaws", "all", "release")
    with pytest.raises(ConfigError):
        BasicNBVPlanner(options={"region": "all"})


# ----------------------------------------------------------------------------- the planner in an episode
CAMERA = DepthCamera(96, 72)
CONFIG = EpisodeConfig(max_steps=3, seed=1, surface_samples=4000, map_resolution=0.08)


def test_scaled_and_release_geometry(scene):
    state = EpisodeRunner(scene, BasicNBVPlanner(), CAMERA, CONFIG).reset()
    points = state.observed.points
    d = np.linalg.norm(points - points.mean(axis=0), axis=1).max()
    g = BasicNBVPlanner().geometry(state)
    assert g.radius == pytest.approx(1.5 * d) and g.max_range == pytest.approx(2.5 * d)
    assert g.voxel == state.occupancy.resolution and g.revisit_radius == pytest.approx(g.radius * 2 / 17)
    assert BasicNBVPlanner(BasicNBVOptions.release()).geometry(state)[1:] == (17.0, 10.0, 1.0, 2.0)


def test_decision_flies_to_the_best_reachable_view(scene):
    runner = EpisodeRunner(scene, BasicNBVPlanner(), CAMERA, CONFIG)
    state = runner.reset()
    decision = runner.planner.select(state)
    assert decision.candidates.shape == (12, 4, 4) and decision.index is not None
    assert decision.gain == decision.gains[decision.reachable].max() > 0
    assert set(decision.timings) == {"scoring", "path_planning"}


def test_basic_nbv_episode_sees_more_never_collides_and_repeats(scene):
    a, b = (run_episode(scene, make_planner("basic_nbv"), CAMERA, CONFIG) for _ in range(2))
    seen = [s.points_seen for s in a.steps]
    assert a.planner == "basic_nbv" and a.collisions == 0 and len(seen) >= 2 and seen[-1] > seen[0]
    assert a.steps[1].candidates == 12 and a.stop_reason
    assert [s.index for s in a.steps] == [s.index for s in b.steps] and a.points_seen == b.points_seen


def test_release_planner_decides(scene):
    state = EpisodeRunner(scene, BasicNBVPlanner(), CAMERA, CONFIG).reset()
    planner = make_planner("basic_nbv", options=replace(BasicNBVOptions.release(), rays=8))  # 8 x 8: fast
    planner.reset(np.random.default_rng(0))
    decision = planner.select(state)
    assert decision.candidates.shape == (144, 4, 4) and decision.gains.max() > 0
    # a 17 m sphere about a 2 m box lies outside the flight box (3 bounding radii): nothing can be flown to
    assert decision.index is None and "unreachable" in decision.reason
