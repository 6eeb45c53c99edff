import numpy as np
import pytest

from prednbv.errors import PredNBVError
from prednbv.geometry import invert, look_at, look_at_many, rotation_about_z, transform_points


def test_pose_composed_with_inverse_is_identity():
    T = look_at([3.0, -2.0, 5.0], [0.5, 1.0, 0.0])
    np.testing.assert_allclose(T @ invert(T), np.eye(4), atol=1e-12)
    np.testing.assert_allclose(invert(T) @ T, np.eye(4), atol=1e-12)


def test_look_at_is_an_optical_frame_aimed_at_the_target():
    T = look_at([10.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    R = T[:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(R[:, 2], [-1, 0, 0], atol=1e-12)  # z forward, toward the target
    np.testing.assert_allclose(R[:, 1], [0, 0, -1], atol=1e-12)  # y down
    np.testing.assert_allclose(R[:, 0], [0, 1, 0], atol=1e-12)  # x right: looking along -x, right is +y
    # the target is on the camera's optical axis, 10 m ahead
    np.testing.assert_allclose(transform_points([[0.0, 0.0, 0.0]], invert(T)), [[0, 0, 10]], atol=1e-12)


def test_look_at_straight_down_is_well_defined():
    T = look_at([0.0, 0.0, 5.0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0)


def test_look_at_many_matches_look_at():
    eyes = np.array([[5.0, 1.0, 2.0], [-3.0, 4.0, 0.5], [0.0, 0.0, 9.0]])
    many = look_at_many(eyes, [0.0, 0.0, 1.0])
    for eye, T in zip(eyes, many, strict=True):
        np.testing.assert_allclose(T, look_at(eye, [0.0, 0.0, 1.0]), atol=1e-12)


def test_look_at_rejects_eye_on_target():
    with pytest.raises(PredNBVError, match="eye != target"):
        look_at([1, 1, 1], [1, 1, 1])


def test_rotation_about_z_quarter_turn():
    np.testing.assert_allclose(rotation_about_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-12)


def test_segment_samples_include_both_ends_at_most_a_step_apart():
    from prednbv.geometry import sample_segments

    starts, ends = np.array([[0.0, 0, 0], [1, 1, 1]]), np.array([[1.0, 0, 0], [1, 1, 1]])
    samples, owner = sample_segments(starts, ends, 0.3)
    assert owner.tolist() == [0] * 5 + [1] * 2  # ceil(1 / 0.3) + 1 samples; a zero-length segment has two
    np.testing.assert_allclose(samples[:5, 0], [0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(samples[5:], [[1, 1, 1], [1, 1, 1]])


@pytest.mark.parametrize("T, message", [
    (np.eye(3), r"\(4, 4\).*got shape \(3, 3\)"),
    (np.full((4, 4), np.nan), "NaN or inf"),
    (np.diag([1.0, 1.0, -1.0, 1.0]), "not a rotation"),     # a reflection
    (np.diag([2.0, 2.0, 2.0, 1.0]), "not a rotation"),      # a scale
    (np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]), "last row"),
    ("pose", "array of numbers"),
])
def test_validate_pose_refuses_what_is_not_a_rigid_transform(T, message):
    from prednbv.errors import InvalidPose
    from prednbv.geometry import validate_pose

    with pytest.raises(InvalidPose, match=message):
        validate_pose(T)


def test_validate_pose_accepts_look_at_and_float32_poses():
    from prednbv.geometry import validate_pose

    T = look_at([3.0, -2.0, 5.0], [0.5, 1.0, 0.0])
    np.testing.assert_array_equal(validate_pose(T.astype(np.float32)), T.astype(np.float32))
