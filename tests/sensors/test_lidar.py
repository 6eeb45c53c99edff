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


def _at_elevation(degrees: float, distance: float = 10.0, azimuth: float = 0.0) -> np.ndarray:
    """A point in the LiDAR's own frame (x forward, z up) at ``degrees`` elevation."""
    e, a = np.radians(degrees), np.radians(azimuth)
    return distance * np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def test_field_of_view_is_the_channels_band_all_around():
    lidar = Lidar(optical_mount=False)  # VLP-16: channels every 2 degrees from -15 to +15
    points = np.stack([_at_elevation(0.0), _at_elevation(14.0), _at_elevation(20.0), _at_elevation(-17.0),
                       _at_elevation(5.0, azimuth=180.0), _at_elevation(-9.0, azimuth=-90.0)])
    assert lidar.in_view(points).tolist() == [True, True, False, False, True, True]  # behind it too
    near, far = _at_elevation(5.0, distance=0.2), _at_elevation(5.0, distance=150.0)
    assert not lidar.in_view(np.stack([near, far])).any()  # outside 0.5 to 100 m


def test_field_of_view_with_a_tolerance_needs_a_laser_near_the_point():
    lidar = Lidar(optical_mount=False)
    on, between = _at_elevation(1.0), _at_elevation(2.0)  # a channel at +1 degree; +2 lies 1 degree from two
    assert lidar.in_view(np.stack([on, between]), tolerance=0.05).tolist() == [True, False]
    assert lidar.in_view(between, tolerance=0.2)  # 1 degree at 10 m: 0.17 m from a laser


def test_a_level_lidar_ignores_the_pose_pitch_and_a_tilt_turns_its_fan_down():
    aimed_down = look_at([0.0, 0.0, 10.0], [10.0, 0.0, 0.0])  # 45 degrees down
    frame = Lidar(level=True).ray_frames(aimed_down)
    np.testing.assert_allclose(frame[:3, :3], np.eye(3), atol=1e-12)  # heading +x, z up
    np.testing.assert_allclose(frame[:3, 3], [0, 0, 10.0])
    below = np.array([10.0, 0.0, -10.0])  # 45 degrees down, in the level frame
    assert not Lidar(level=True).in_view(below) and Lidar(level=True, tilt_deg=45.0).in_view(below)


def test_level_mount_captures_what_its_field_of_view_says():
    ground = trimesh.creation.box((400.0, 400.0, 0.2))
    ground.apply_translation([0, 0, -0.1])
    lidar = Lidar(azimuth_step_deg=2.0, level=True, tilt_deg=10.0)
    pose = look_at([0, 0, 5.0], [3.0, 0.0, 0.0])
    frame = lidar.capture(Scene(ground), pose)
    local = (frame.points - pose[:3, 3]) @ lidar.ray_frames(pose)[:3, :3]
    assert len(frame.points) > 0 and lidar.in_view(local).all()


def test_default_pattern_is_unchanged():
    # scan and make-data draw with these directions: the level mount and tilt must not change the optical one
    lidar = Lidar()
    el, az = np.meshgrid(np.radians(lidar.elevations_deg), np.radians(np.arange(1800) * 0.2), indexing="ij")
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1).reshape(-1, 3)
    optical = np.array([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    assert np.array_equal(lidar.directions, (d @ optical.T).astype(np.float32))


def test_the_band_is_the_channels_fan_swept_round_the_lidar():
    lidar = Lidar(level=True)  # a VLP-16: channels from +15° to -15°
    band = lidar.band(look_at([1.0, 2.0, 3.0], [11.0, 2.0, 3.0]), radius=10.0, segments=4)
    top, bottom = band.vertices[:4], band.vertices[4:]
    up, out = 10 * np.sin(np.radians(15)), 10 * np.cos(np.radians(15))  # 2.588 m up, 9.659 m out
    np.testing.assert_allclose(top[:, 2], 3 + up)
    np.testing.assert_allclose(bottom[:, 2], 3 - up)
    np.testing.assert_allclose(np.linalg.norm(top[:, :2] - [1, 2], axis=1), out)
    np.testing.assert_allclose(top[0], [1 + out, 2, 3 + up], atol=1e-12)  # azimuth 0: the heading, +x
    np.testing.assert_allclose(top[1], [1, 2 + out, 3 + up], atol=1e-12)  # 90°: to the left
    assert len(band.faces) == 8  # two triangles per segment, round the whole 360°


def test_a_sweep_takes_one_firing_per_azimuth_step():
    from prednbv.sensors import DepthCamera

    assert Lidar().acquisition_time == pytest.approx(1800 * 55.296e-6)  # 0.2°: 0.0995 s, 10 Hz
    assert Lidar(azimuth_step_deg=0.4).acquisition_time == pytest.approx(900 * 55.296e-6)  # 20 Hz
    assert DepthCamera().acquisition_time == pytest.approx(1 / 30)


def test_a_level_lidar_reaches_its_top_and_bottom_channels_about_the_horizon_less_its_tilt():
    assert Lidar(level=True).vertical_reach == pytest.approx((np.radians(15), np.radians(15)))
    assert Lidar(level=True, tilt_deg=10).vertical_reach == pytest.approx((np.radians(5), np.radians(25)))
    assert Lidar().vertical_reach is None  # on the optical pose its band turns with the aim, as a camera's
