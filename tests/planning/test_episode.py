import json

import numpy as np
import pytest
import trimesh

from prednbv.errors import ConfigError, PlanningError
from prednbv.geometry import look_at
from prednbv.planning import make_planner
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner, run_episode
from prednbv.planning.episode.loop import decision_to, split_route
from prednbv.planning.prednbv import PredNBVOptions, PredNBVPlanner
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera

CAMERA = DepthCamera(96, 72)
CONFIG = EpisodeConfig(max_steps=3, seed=1, surface_samples=4000, map_resolution=0.08)


def test_oracle_episode_sees_more_and_never_collides(scene):
    record = run_episode(scene, make_planner("oracle", scene=scene), CAMERA, CONFIG)
    seen = [s.points_seen for s in record.steps]
    assert record.collisions == 0 and record.views == len(seen) >= 2
    assert all(b >= a for a, b in zip(seen, seen[1:], strict=False)) and seen[-1] > seen[0] and record.distance > 0
    assert record.stop_reason
    assert record.steps[0].new_surface == seen[0]  # the first capture is all new surface
    assert all(0 <= s.new_surface <= s.new_points for s in record.steps[1:])
    assert record.machine["cpu"] and "numpy" in record.machine["packages"]  # where it ran
    out = json.loads(json.dumps(record.to_json()))
    assert out["steps"][1]["candidates"] == 36 and set(out["steps"][1]["timings"]) >= {"capture", "scoring"}
    assert len(record.trajectory) >= record.views and record.last_prediction.shape[1] == 3


def test_same_seed_same_episode(scene):
    a, b = (run_episode(scene, make_planner("random"), CAMERA, CONFIG) for _ in range(2))
    assert [s.index for s in a.steps] == [s.index for s in b.steps]
    assert np.array_equal(a.trajectory, b.trajectory) and a.points_seen == b.points_seen


def test_start_pose_that_misses_the_target(scene):
    away = look_at([6.0, 0, 0.5], [12.0, 0, 0.5])
    with pytest.raises(PlanningError, match="does not see the target"):
        run_episode(scene, make_planner("random"), CAMERA, EpisodeConfig(start_pose=away))


def test_all_candidates_unreachable_ends_the_episode(scene):
    # a flight box too small to hold any candidate: the decision records why, the episode stops cleanly
    runner = EpisodeRunner(scene, make_planner("oracle", scene=scene), CAMERA, CONFIG)
    state = runner.reset()
    state.bounds = np.stack([state.position - 0.01, state.position + 0.01])
    assert runner.step(runner.planner.select(state)) is None
    assert runner.done and "unreachable" in runner.stop_reason


def test_inspection_box_is_the_target_box_grown_by_the_safety_radius(scene):
    from dataclasses import replace

    state = EpisodeRunner(scene, make_planner("random"), CAMERA, CONFIG).reset()
    np.testing.assert_allclose(state.inspection_box, [[-1.0, -0.5, 0], [1, 0.5, 1]])
    box = state.path_planner(np.zeros((0, 3))).known_only_box
    np.testing.assert_allclose(box, state.inspection_box + [[-state.safety_radius], [state.safety_radius]])
    off = EpisodeRunner(scene, make_planner("random"), CAMERA, replace(CONFIG, inspection_box=False)).reset()
    assert off.inspection_box is None and off.path_planner(np.zeros((0, 3))).known_only_box is None


def test_runner_step_to_candidate(scene):
    runner = EpisodeRunner(scene, make_planner("random"), CAMERA, CONFIG)
    runner.reset()
    candidates = runner.candidates()
    assert candidates.shape == (36, 4, 4)
    step = runner.step_to(0)
    assert step.step == 1 and not runner.done
    np.testing.assert_allclose(step.pose, candidates[0])
    np.testing.assert_allclose(step.waypoints[[0, -1]], [runner.record_.steps[0].position, candidates[0, :3, 3]])


def test_invalid_options():
    with pytest.raises(ConfigError):
        PredNBVOptions(gain="voxels")
    with pytest.raises(ConfigError):
        PredNBVOptions(revisit_radius=-1.0)
    with pytest.raises(ConfigError):
        PredNBVPlanner(completer=object())
    with pytest.raises(ConfigError):
        EpisodeConfig(stop_ratio=1.5)
    with pytest.raises(ConfigError):
        make_planner("greedy")
    assert PredNBVOptions.release().threshold == "release"




def test_degenerate_prediction_is_a_planning_error(scene):
    from prednbv.completion.base import Completer

    class OneSpot(Completer):
        def complete(self, points):
            return np.zeros((100, 3))

    runner = EpisodeRunner(scene, PredNBVPlanner(OneSpot()), CAMERA, CONFIG)
    state = runner.reset()
    with pytest.raises(PlanningError, match="one spot"):
        runner.planner.select(state)


@pytest.mark.parametrize("which, value, message", [
    ("scene", None, "scene must be a prednbv.scene.scene.Scene, got NoneType"),
    ("sensor", None, "sensor must be a prednbv.sensors.base.Sensor, got NoneType"),
    ("config", {"max_steps": 3}, "config must be an EpisodeConfig"),
])
def test_the_episode_loop_refuses_what_is_not_a_scene_sensor_or_config(scene, which, value, message):
    from prednbv.planning.baselines.random_planner import RandomPlanner

    parts = dict(scene=scene, planner=RandomPlanner(), sensor=CAMERA, config=None) | {which: value}
    with pytest.raises(ConfigError, match=message):
        EpisodeRunner(**parts)


def pole_scene():
    """A 10 m cube on the ground at the origin, and a 1 x 1 x 12 m pole at (12, -14) outside its inspection box."""
    cube = trimesh.creation.box((10.0, 10.0, 10.0))
    cube.apply_translation([0, 0, 5])
    pole = trimesh.creation.box((1.0, 1.0, 12.0))
    pole.apply_translation([12, -14, 6])
    return Scene(cube, (pole,), name="cube and pole")


@pytest.mark.parametrize("look_ahead", [False, True])
def test_a_leg_through_unseen_space_is_watched_before_it_is_flown(look_ahead):
    # From (0, -20, 5), looking at the cube (+y, 90° camera), the pole is 63° off the axis: unseen, unknown in the
    # map. The leg to (24, -8, 5) runs straight through it (its midpoint is the pole's axis), outside the cube's
    # inspection box, where unknown space is flown: blind, it collides; watched, the look along the leg sees the
    # pole 13.4 m ahead, marks it occupied, and the leg is re-planned around it. A piece is at most 0.2 m (the map
    # voxel, 10 m / 50) × 48 pixels per radian (a 96-pixel 90° image) = 9.6 m: nearer than max_free_range, 26 m.
    config = EpisodeConfig(seed=0, surface_samples=2000, look_ahead=look_ahead,
                           start_pose=look_at([0.0, -20.0, 5.0], [0.0, 0.0, 5.0]))
    runner = EpisodeRunner(pole_scene(), make_planner("random"), CAMERA, config)
    state = runner.reset()
    assert np.all(state.occupancy.is_unknown([[12.0, -14.0 - 0.6, z] for z in range(1, 11)]))  # the pole's face
    goal = look_at([24.0, -8.0, 5.0], [0.0, 0.0, 5.0])
    decision = decision_to(state, goal[None], 0)
    assert len(decision.path.waypoints) == 2  # planned straight, through the unseen pole
    step = runner.step(decision)
    assert runner.look_ahead_range() == pytest.approx(9.6)
    assert step.collisions == (0 if look_ahead else 1)
    np.testing.assert_allclose(step.waypoints[[0, -1]], [[0, -20, 5], [24, -8, 5]])
    assert (len(step.waypoints) > 2) == look_ahead and (step.path_length > np.hypot(24, 12)) == look_ahead
    if look_ahead:  # the first look found the straight leg blocked
        watch = step.diagnostics["look_ahead"]
        assert watch["replans"] >= 1 and watch["looks"] >= 3 and not watch["cut_short"]


def test_a_route_is_cut_at_its_reach():
    route = np.array([[0.0, 0, 0], [3, 0, 0], [3, 4, 0]])
    piece, rest = split_route(route, 5.0)
    np.testing.assert_allclose(piece, [[0, 0, 0], [3, 0, 0], [3, 2, 0]])
    np.testing.assert_allclose(rest, [[3, 2, 0], [3, 4, 0]])
    piece, rest = split_route(route, 7.0)
    assert piece is route and np.array_equal(rest, [[3, 4, 0]])


def test_a_leg_to_a_view_beside_an_unseen_pole_is_cut_short_and_not_judged():
    # The view at (12, -14.9, 5) is 0.4 m from the pole's face (y = -14.5): within the safety radius (0.5 m, 2.5 map
    # voxels of 0.2 m) once the pole is seen, so the look along the leg leaves no route to it: the robot stays at the
    # start (0 m flown), takes the view there, and the stop rule does not judge it (the episode goes on).
    config = EpisodeConfig(seed=0, surface_samples=2000, look_ahead=True,
                           start_pose=look_at([0.0, -20.0, 5.0], [0.0, 0.0, 5.0]))
    runner = EpisodeRunner(pole_scene(), make_planner("random"), CAMERA, config)
    state = runner.reset()
    step = runner.step(decision_to(state, look_at([12.0, -14.9, 5.0], [0.0, 0.0, 5.0])[None], 0))
    assert step.diagnostics["look_ahead"] == {"looks": 1, "replans": 1, "cut_short": True}
    assert step.path_length == 0 and step.collisions == 0 and not runner.done
    np.testing.assert_allclose(step.pose[:3, 3], [0, -20, 5])
