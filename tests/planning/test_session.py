"""The planning session: captures in, next views out; the episode loop runs through it, so replaying an episode's
captures into a fresh session gives the episode's decisions."""

import numpy as np
import pytest

from prednbv.errors import ConfigError
from prednbv.geometry import look_at
from prednbv.planning import make_planner
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner, episode_seeds, run_episode
from prednbv.planning.session import Capture, PlanningSession, SessionSettings
from prednbv.sensors import DepthCamera

CAMERA = DepthCamera(96, 72)
CONFIG = EpisodeConfig(max_steps=3, seed=2, surface_samples=2000, map_resolution=0.08)


def test_a_replayed_episode_gives_the_episodes_decisions(scene):
    record = run_episode(scene, make_planner("frontier"), CAMERA, CONFIG)
    assert len(record.steps) >= 3
    runner_settings = EpisodeRunner(scene, make_planner("frontier"), CAMERA, CONFIG).settings()
    sensor_seed, planner_seed, _ = episode_seeds(CONFIG.seed)
    rng = np.random.default_rng(sensor_seed)
    session = PlanningSession(make_planner("frontier"), CAMERA, runner_settings, planner_seed)
    for step, following in zip(record.steps, record.steps[1:], strict=False):
        session.add(CAMERA.capture(scene, step.pose, rng), step.pose)  # the captures, rebuilt from the poses
        view = session.next_view()
        np.testing.assert_array_equal(view.pose, following.pose)
        assert view.decision.index == following.index and not view.stop


def test_a_depth_image_becomes_a_world_cloud_through_the_intrinsics():
    depth = np.full((3, 4), 2.0)
    depth[0, 0] = np.nan  # no return
    K = np.array([[2.0, 0, 1.5], [0, 2.0, 1.0], [0, 0, 1]])
    T_world_camera = look_at(eye=[0.0, -5.0, 1.0], target=[0.0, 0.0, 1.0])  # looking along +y
    capture = Capture.from_depth(depth, K, T_world_camera, target_mask=np.eye(3, 4, dtype=bool))
    assert len(capture.points) == 11 and len(capture.target_points) == 2  # (1, 1) and (2, 2); (0, 0) is NaN
    np.testing.assert_allclose(capture.points[:, 1], -3.0)  # 2 m in front of the camera
    # pixel (u=3, v=2): x = (3 - 1.5) * 2 / 2 = 1.5 right, y = (2 - 1) * 2 / 2 = 1 down
    np.testing.assert_allclose(capture.points[-1], [1.5, -3.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(capture.origin, [0.0, -5.0, 1.0])


def test_settings_for_a_box_follow_the_episodes_rules():
    settings = SessionSettings.for_box([[0, 0, 0], [10, 4, 2]])
    assert settings.voxel_size == 0.1 and settings.map_resolution == 0.2 and settings.safety_radius == 0.5
    radius = np.linalg.norm([10, 4, 2]) / 2
    np.testing.assert_allclose(settings.bounds, [[-3 * radius, -3 * radius, 0.5],
                                                 [10 + 3 * radius, 4 + 3 * radius, 2 + 3 * radius]])
    assert settings.max_free_range == pytest.approx(3 * radius)
    with pytest.raises(ConfigError, match="min < max"):
        SessionSettings.for_box([[0, 0, 0], [1, 1, 0]])


def test_a_session_fed_a_cloud_answers_a_view_and_stops_when_nothing_is_new(scene):
    session = PlanningSession.for_box(make_planner("frontier"), CAMERA, scene.target.bounds)
    with pytest.raises(ConfigError, match="seen no target point"):
        session.next_view()
    pose = look_at([0.0, -3.0, 0.5], [0.0, 0.0, 0.5])
    frame = CAMERA.capture(scene, pose)
    added = session.add(Capture.from_cloud(frame.target_points, pose), pose)
    assert added.new_points == added.points_seen > 0 and added.stop_reason == ""
    view = session.next_view()
    assert view.pose.shape == (4, 4) and len(view.path) >= 2 and not view.stop
    np.testing.assert_allclose(view.path[0], pose[:3, 3])
    again = session.add(Capture.from_cloud(frame.target_points, pose), pose)  # the same cloud again: nothing new
    assert again.new_points == 0 and again.stop_reason.startswith("converged")
    assert session.next_view().stop
