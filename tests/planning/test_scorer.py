import numpy as np
import pytest

from prednbv.errors import ConfigError
from prednbv.geometry import invert, look_at, look_at_many, transform_points
from prednbv.planning.scorer import ViewScorer, hpr_visible, in_image, to_camera
from prednbv.sensors import DepthCamera


def _sphere(n=4000, seed=0):
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def test_hpr_on_sphere_keeps_near_hemisphere():
    points = _sphere()
    eye = np.array([10.0, 0.0, 0.0])
    visible = hpr_visible(points - eye, radius=np.linalg.norm(points - eye, axis=1).max() * 100)
    # From distance 10 the visible cap is x > 1/10; HPR keeps it and drops the far side.
    assert visible[points[:, 0] > 0.3].mean() > 0.9
    assert visible[points[:, 0] < -0.1].mean() < 0.02


def test_gain_of_fully_observed_prediction_is_zero():
    points = _sphere() * 2 + [0, 0, 5]
    poses = look_at_many(np.array([[8.0, 0, 5], [0, 8.0, 5]]), [0, 0, 5])
    scores = ViewScorer(DepthCamera(64, 48), unobserved_radius=0.01).score(points, points, poses)
    assert np.all(scores.gains == 0)


def test_unobserved_half_is_seen_from_its_side():
    points = _sphere() * 2
    observed = points[points[:, 0] > 0]
    poses = look_at_many(np.array([[8.0, 0, 0], [-8.0, 0, 0]]), [0, 0, 0])
    for gain in ("points", "pixels"):
        g = ViewScorer(DepthCamera(160, 120), gain=gain, unobserved_radius=0.05, hpr_points=None).score(
            points, observed, poses).gains
        assert g[0] < 0.05 * g[1] and g[1] > 0


def test_vectorised_camera_frames_and_in_image_match_the_camera():
    camera = DepthCamera(80, 60, fov_deg=70, max_range=9)
    points = np.random.default_rng(1).uniform(-6, 6, (2000, 3))
    poses = look_at_many(np.array([[7.0, 1, 0], [0, -6, 2]]), [0, 0, 0])
    cam = to_camera(points, poses)
    for k in range(2):
        assert np.allclose(cam[k], transform_points(points, invert(poses[k])))
        assert np.array_equal(in_image(camera, cam[k]), camera.in_image(cam[k]))


def test_point_behind_camera_is_not_in_image():
    T = look_at([0, 0, 0], [1, 0, 0])
    cam = transform_points(np.array([[5.0, 0, 0], [-5.0, 0, 0]]), invert(T))
    assert in_image(DepthCamera(32, 32), cam).tolist() == [True, False]


def test_bad_options():
    with pytest.raises(ConfigError):
        ViewScorer(gain="votes")
    with pytest.raises(ConfigError):
        ViewScorer(unobserved_radius=0)
