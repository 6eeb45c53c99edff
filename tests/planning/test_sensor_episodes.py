"""Episodes with a LiDAR, range noise, dropout and pose error; the camera's episodes as they were."""

import numpy as np
import pytest
import trimesh

from prednbv.experiments import SensorConfig
from prednbv.planning import make_planner
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner, run_episode
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera, Noise, PoseError

CONFIG = EpisodeConfig(max_steps=2, seed=1, surface_samples=2000, map_resolution=0.08)
LIDAR = SensorConfig(kind="lidar", lidar_step=1.0)
NOISY = dict(range_noise=0.01, dropout=0.05, pose_error=(0.02, 1.0))


@pytest.fixture(scope="module")
def large_box():
    """A 20 x 10 x 10 m box: a LiDAR's scale (the 2 m box's views come nearer than the VLP-16's 0.5 m minimum
    range, where it is blind)."""
    box = trimesh.creation.box((20.0, 10.0, 10.0))
    box.apply_translation([0, 0, 5.0])
    return Scene(box, name="large box")


def _planner(name, scene):
    return make_planner(name, scene=scene) if name in ("oracle", "offline") else make_planner(name)


@pytest.mark.parametrize("name", ["frontier", "oracle", "basic_nbv"])
def test_a_lidar_episode_flies_without_collisions_and_repeats(large_box, name):
    config = EpisodeConfig(max_steps=2, seed=1, surface_samples=2000)
    a, b = (run_episode(large_box, _planner(name, large_box), LIDAR.build(), config) for _ in range(2))
    assert a.collisions == 0 and a.views == 3 and a.points_seen > a.steps[0].points_seen
    assert np.array_equal(a.trajectory, b.trajectory) and np.array_equal(a.observed_points, b.observed_points)


@pytest.mark.parametrize("sensor", [SensorConfig((64, 48), **NOISY), SensorConfig(kind="lidar", lidar_step=1.0,
                                                                                  **NOISY)])
def test_a_noisy_episode_runs_and_repeats(large_box, sensor):
    config = EpisodeConfig(max_steps=2, seed=1, surface_samples=2000)
    a, b = (run_episode(large_box, make_planner("oracle", scene=large_box), sensor.build(), config,
                        sensor.pose_error_model()) for _ in range(2))
    assert a.collisions == 0 and a.views == 3 and np.array_equal(a.observed_points, b.observed_points)


def test_pose_error_moves_the_capture_not_the_pose_flown(scene):
    camera = DepthCamera(64, 48)
    clean = EpisodeRunner(scene, make_planner("random"), camera, CONFIG)
    moved = EpisodeRunner(scene, make_planner("random"), camera, CONFIG, PoseError(0.05, 1.0))
    a, b = clean.reset(), moved.reset()
    np.testing.assert_array_equal(a.pose, b.pose)  # the robot is where it was commanded to be
    assert len(a.observed) and not np.array_equal(a.observed.points, b.observed.points)
    # the error is one rigid motion of the whole capture, so the registered cloud keeps the box's size
    np.testing.assert_allclose(np.ptp(b.observed.points, axis=0), np.ptp(a.observed.points, axis=0), atol=0.1)


class Blinded(DepthCamera):
    """A camera whose every capture after the first returns nothing (all its rays dropped)."""

    def __init__(self):
        super().__init__(64, 48, noise=Noise(dropout=1e-12))
        self.captures = 0

    def _add_noise(self, t_hit, rng):
        self.captures += 1
        return t_hit if self.captures == 1 else np.full_like(t_hit, np.inf)


@pytest.mark.parametrize("name", ["frontier", "oracle", "basic_nbv", "observed", "offline"])
def test_an_all_dropout_capture_ends_or_continues_the_episode_cleanly(scene, name):
    record = run_episode(scene, _planner(name, scene), Blinded(), CONFIG)
    assert record.steps[0].points_seen > 0 and record.stop_reason
    assert all(s.new_points == 0 for s in record.steps[1:]) and record.points_seen == record.steps[0].points_seen


# The box episodes main's code flew before the sensors' field of view moved onto the sensors (points seen per
# step, metres flown): a camera's episode must stay as it was, to the last bit.
CAMERA_EPISODES = {"oracle": ([2594, 4814, 6716, 8610], 3.0862650052851377),
                   "frontier": ([2594, 4760, 5768, 7922], 9.49924777587873),
                   "basic_nbv": ([2594, 4765, 7420, 9813], 9.825363261838778)}


@pytest.mark.parametrize("name", sorted(CAMERA_EPISODES))
def test_camera_episodes_are_unchanged(scene, name):
    config = EpisodeConfig(max_steps=3, seed=1, surface_samples=4000, map_resolution=0.08)
    record = run_episode(scene, _planner(name, scene), SensorConfig((96, 72)).build(), config)
    seen, distance = CAMERA_EPISODES[name]
    assert [s.points_seen for s in record.steps] == seen and record.distance == pytest.approx(distance, abs=1e-9)


def test_the_default_map_gain_follows_the_sensor_and_the_stop_follows_the_gain():
    from prednbv.planning.prednbv.options import ConsensusOptions, MapGainOptions
    from prednbv.planning.prednbv.tour_options import TourOptions
    from prednbv.sensors import Lidar

    camera, lidar = DepthCamera(64, 48), Lidar()
    assert (camera.sparse_rays, lidar.sparse_rays) == (False, True)
    assert MapGainOptions().measure_for(camera) == "frontier" and MapGainOptions().measure_for(lidar) == "volume"
    assert MapGainOptions(measure="frontier").measure_for(lidar) == "frontier"
    assert MapGainOptions(measure="volume").measure_for(camera) == "volume"
    judge = ConsensusOptions().judge_for
    assert (judge("volume"), judge("frontier"), judge(None)) == ("forecast", "share", "share")
    assert ConsensusOptions(judge="share").judge_for("volume") == "share"
    tour = TourOptions()  # the tour keeps the frontier count and the share with every sensor (its tuning)
    assert tour.map_gain.measure_for(lidar) == "frontier" and tour.consensus.judge_for("volume") == "share"


def test_a_default_lidar_episode_is_the_volume_gain_and_forecast_stop_episode(large_box):
    from prednbv.planning.prednbv.options import ConsensusOptions, MapGainOptions, PredNBVOptions

    config = EpisodeConfig(max_steps=2, seed=1, surface_samples=2000)
    explicit = PredNBVOptions(map_gain=MapGainOptions(measure="volume"), consensus=ConsensusOptions(judge="forecast"))
    a, b = (run_episode(large_box, make_planner("oracle", scene=large_box, options=o), LIDAR.build(), config)
            for o in (None, explicit))
    assert np.array_equal(a.trajectory, b.trajectory) and [s.points_seen for s in a.steps] == \
        [s.points_seen for s in b.steps]
    frontier = PredNBVOptions(map_gain=MapGainOptions(measure="frontier"), consensus=ConsensusOptions(judge="share"))
    c = run_episode(large_box, make_planner("oracle", scene=large_box, options=frontier), LIDAR.build(), config)
    assert [s.points_seen for s in c.steps] != [s.points_seen for s in a.steps]  # the frontier count flies otherwise
