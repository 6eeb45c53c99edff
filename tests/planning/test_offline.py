import numpy as np
import pytest
import trimesh

from prednbv.errors import ConfigError
from prednbv.geometry import look_at
from prednbv.planning import make_planner
from prednbv.planning.baselines.offline import (
    OfflineOptions,
    OfflinePlanner,
    greedy_cover,
    in_view,
    sphere_views,
    tour_order,
    visibility,
)
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner, run_episode
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera, Lidar

CAMERA = DepthCamera(96, 72)
CONFIG = EpisodeConfig(max_steps=12, seed=1, surface_samples=2000, map_resolution=0.08)


@pytest.fixture(scope="module")
def scene():
    box = trimesh.creation.box((2.0, 1.0, 1.0))
    box.apply_translation([0, 0, 0.5])
    return Scene(box, name="box")


def _planned(scene, seed=0):
    planner = OfflinePlanner(scene, surface_samples=2000)
    runner = EpisodeRunner(scene, planner, CAMERA, CONFIG)
    state = runner.reset()
    planner.reset(np.random.default_rng(seed))
    return planner, state


def test_greedy_cover_takes_the_largest_new_sets_first():
    seen = np.array([[1, 1, 0, 0, 0, 0], [0, 0, 1, 1, 1, 0], [1, 0, 1, 0, 0, 0], [0, 0, 0, 0, 0, 1]], dtype=bool)
    assert greedy_cover(seen, np.zeros(6, bool), goal=6) == [1, 0, 3]
    assert greedy_cover(seen, np.zeros(6, bool), goal=4) == [1, 0]
    assert greedy_cover(seen, seen[1], goal=6) == [0, 3]  # what the start view sees is covered already
    assert greedy_cover(seen[:2], np.zeros(6, bool), goal=6) == [1, 0]  # stops when nothing new is left


def test_tour_order_is_an_open_tour_from_the_start():
    x = np.array([0.0, 5.0, 1.0, 3.0, 2.0, 4.0])  # the start at 0 on a line: the best open tour walks outward
    dist = np.abs(x[:, None] - x[None])
    for method in ("greedy", "threshold_accepting", "simulated_annealing"):
        assert tour_order(dist, method, seed=3) == [0, 2, 4, 3, 5, 1]
    rng = np.random.default_rng(0)
    points = rng.uniform(-1, 1, (9, 3))
    order = tour_order(np.linalg.norm(points[:, None] - points[None], axis=2), seed=1)
    assert order[0] == 0 and sorted(order) == list(range(9))


def test_sphere_views_one_view_per_radius_at_the_poles():
    views = sphere_views(np.zeros(3), np.array([2.0, 3.0]), (-90.0, 0.0, 90.0), 30.0)
    assert len(views) == 2 * (12 + 2)
    np.testing.assert_allclose(np.sort(np.linalg.norm(views, axis=1)), np.repeat([2.0, 3.0], 14))


def test_visibility_sees_the_near_face_only_and_not_behind_an_obstacle():
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    wall = trimesh.creation.box((0.1, 3.0, 3.0))
    wall.apply_translation([-2.0, 0, 0])
    scene = Scene(box, (wall,))
    samples = np.array([[0.5, 0.1, 0.0], [-0.5, 0.1, 0.0], [0.1, 0.5, 0.2]])  # +x face, -x face, +y face
    front, behind = look_at([3.0, 0.05, 0.02], [0, 0, 0]), look_at([-4.0, 0.05, 0.02], [0, 0, 0])
    normals = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0]])
    camera = DepthCamera(320, 240)
    seen = visibility(scene, np.stack([front, behind]), samples, camera, 0.05, normals)
    assert seen[0].tolist() == [True, False, False]  # the +y face is seen edge-on from +x: too grazing
    assert seen[1].tolist() == [False, False, False]  # the wall hides the -x face
    assert visibility(scene, front[None], samples, camera, 0.05)[0].tolist() == [True, False, False]  # own normals


def test_lidar_view_needs_a_laser_near_the_point():
    lidar = Lidar(channels=3, vertical_fov_deg=20.0, optical_mount=False)  # lasers at +10, 0, -10 degrees
    on = np.array([[10.0, 0.0, 0.0], [10.0 * np.cos(np.radians(10)), 0, 10.0 * np.sin(np.radians(10))]])
    between = np.array([[10.0 * np.cos(np.radians(5)), 0, 10.0 * np.sin(np.radians(5))]])  # 0.87 m from a laser
    assert in_view(lidar, on, 0.1).all() and not in_view(lidar, between, 0.1).any()
    assert in_view(lidar, between, 1.0).all()


def test_chosen_views_cover_95_percent_of_what_can_be_seen(scene):
    planner, state = _planned(scene)
    tour = planner.plan(state)
    assert 1 <= len(tour.poses) <= 8 and tour.candidates > 100
    tolerance = 2 * state.observed.voxel_size
    start = visibility(scene, state.pose[None], planner.samples, CAMERA, tolerance)[0]
    seen = visibility(scene, tour.poses, planner.samples, CAMERA, tolerance)
    everything = visibility(scene, planner.candidates(state), planner.samples, CAMERA, tolerance).any(axis=0)
    coverable = everything | start
    assert coverable.mean() > 0.75  # the underside of a box on the ground is never in view
    together = (start | seen.any(axis=0))[coverable].mean()
    assert together >= 0.95 and together == pytest.approx(tour.covered, abs=0.01)
    assert np.all(tour.gains > 0)  # no view of the tour is redundant in flying order


def test_tour_flies_each_view_once_then_completes(scene):
    planner, state = _planned(scene)
    poses, ends = [], []
    while True:
        decision = planner.select(state)
        if decision.index is None:
            break
        assert np.allclose(decision.path.waypoints[0], state.position)  # each leg starts where the robot is
        poses.append(decision.pose)
        state.pose = decision.pose  # fly there, as the episode loop does
        state.visited = np.concatenate([state.visited, decision.pose[None, :3, 3]])
        ends.append(decision.index)
    assert decision.reason == "tour complete" and ends == list(range(len(planner.tour.poses)))
    assert np.array_equal(np.stack(poses), planner.tour.poses)
    assert len(np.unique(np.round(np.stack(poses)[:, :3, 3], 9), axis=0)) == len(poses)


def test_same_seed_same_tour(scene):
    (a, sa), (b, sb) = _planned(scene, seed=4), _planned(scene, seed=4)
    ta, tb = a.plan(sa), b.plan(sb)
    assert np.array_equal(ta.poses, tb.poses) and np.array_equal(ta.gains, tb.gains)
    assert [leg.length for leg in ta.legs] == [leg.length for leg in tb.legs]


def test_offline_episode_flies_the_whole_tour_and_never_collides(scene):
    planner = make_planner("offline", scene=scene, surface_samples=2000)
    record = run_episode(scene, planner, CAMERA, CONFIG)
    assert record.planner == "offline" and record.collisions == 0 and record.views >= 2
    assert record.stop_reason == "tour complete" and record.views == 1 + len(planner.tour.poses)
    assert record.coverage > record.steps[0].coverage


def test_options_validate():
    for bad in ({"coverage": 0}, {"radii": (0.5,)}, {"radii": ()}, {"elevations_deg": (95.0,)},
                {"azimuth_step_deg": 0}, {"visibility_tolerance": -1.0}, {"tour": "christofides"},
                {"obstacle_density": 0}):
        with pytest.raises(ConfigError):
            OfflineOptions(**bad)
    with pytest.raises(ConfigError):
        make_planner("offline")  # it must be handed the scene
