import numpy as np
import pytest
import trimesh

from prednbv.errors import InvalidSensorConfig
from prednbv.geometry import look_at
from prednbv.scene.scene import Scene
from prednbv.sensors import Lidar


def test_vlp16_pattern():
    lidar = Lidar()
    assert lidar.image_shape == (16, 1800)
    np.testing.assert_allclose(lidar.elevations_deg[[0, -1]], [15, -15])
    np.testing.assert_allclose(np.linalg.norm(lidar.directions, axis=1), 1.0, atol=1e-6)


def test_range_to_a_sphere_around_the_sensor():
    inside_out = trimesh.creation.icosphere(subdivisions=5, radius=10.0)
    frame = Lidar(azimuth_step_deg=1.0).capture(Scene(inside_out), np.eye(4))
    assert len(frame.points) == 16 * 360
    np.testing.assert_allclose(np.linalg.norm(frame.points, axis=1), 10.0, atol=0.02)


def test_mounted_on_an_optical_pose_the_lidar_is_level():
    # A sensor at height 2 looking horizontally: the elevation fan is about the world horizontal.
    lidar = Lidar(azimuth_step_deg=1.0)
    ground = trimesh.creation.box((400.0, 400.0, 0.2))
    ground.apply_translation([0, 0, -0.1])
    frame = lidar.capture(Scene(ground), look_at([0, 0, 2.0], [10.0, 0, 2.0]))
    np.testing.assert_allclose(frame.points[:, 2], 0.0, atol=1e-4)
    # the steepest channel (-15 deg) meets the ground at 2 / tan(15 deg)
    nearest = np.linalg.norm(frame.points[:, :2], axis=1).min()
    assert nearest == pytest.approx(2.0 / np.tan(np.radians(15)), rel=1e-3)


def test_wall_ahead_range():
    wall = trimesh.creation.box((0.2, 200.0, 200.0))
    wall.apply_translation([20.1, 0, 0])
    frame = Lidar(azimuth_step_deg=0.5).capture(Scene(wall), look_at([0, 0, 0], [1.0, 0, 0]))
    forward = np.argmin(np.linalg.norm(frame.points[:, 1:], axis=1))
    assert frame.points[forward, 0] == pytest.approx(20.0, abs=1e-3)


@pytest.mark.parametrize("kwargs", [dict(channels=0), dict(azimuth_step_deg=0), dict(min_range=3, max_range=1),
                                    dict(vertical_fov_deg=200)])
def test_invalid(kwargs):
    with pytest.raises(InvalidSensorConfig):
        Lidar(**kwargs)
