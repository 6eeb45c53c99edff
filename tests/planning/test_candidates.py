import numpy as np
import pytest

from prednbv.errors import ConfigError, PlanningError
from prednbv.planning.views.candidates import ring_candidates


def _cloud():
    # 8 box corners: centroid (0, 0, 5), d_max = sqrt(4 + 1 + 1), z-range 2
    return np.array([[x, y, z] for x in (-2, 2) for y in (-1, 1) for z in (4, 6)], dtype=float)


def test_rings_as_in_the_paper():
    c = ring_candidates(_cloud())
    d_max = np.sqrt(6.0)
    assert len(c.poses) == 36 and np.allclose(c.center, [0, 0, 5]) and np.isclose(c.d_max, d_max)
    rel = c.positions - c.center
    radius = np.linalg.norm(rel[:, :2], axis=1)
    assert np.allclose(radius[:12], 1.5 * d_max) and np.allclose(radius[12:], 1.2 * d_max)
    assert np.allclose(rel[:12, 2], 0) and np.allclose(rel[12:24, 2], 0.5) and np.allclose(rel[24:, 2], -0.5)
    azimuth = np.degrees(np.arctan2(rel[:12, 1], rel[:12, 0])) % 360
    assert np.allclose(azimuth, np.arange(0, 360, 30))


def test_ring_scale_shrinks_the_radii_not_the_heights():
    c = ring_candidates(_cloud(), scale=0.5)
    rel = c.positions - c.center
    radius = np.linalg.norm(rel[:, :2], axis=1)
    assert np.allclose(radius[:12], 0.75 * np.sqrt(6.0)) and np.allclose(radius[12:], 0.6 * np.sqrt(6.0))
    assert np.allclose(rel[12:24, 2], 0.5) and np.allclose(rel[24:, 2], -0.5)


def test_cameras_aim_at_centre():
    c = ring_candidates(_cloud())
    forward = c.poses[:, :3, 2]
    to_center = c.center - c.positions
    assert np.allclose(forward, to_center / np.linalg.norm(to_center, axis=1, keepdims=True))


def test_release_heights_and_lifting():
    c = ring_candidates(_cloud(), heights="release")
    assert np.allclose(c.positions[12:24, 2], 5.5) and np.allclose(c.positions[24:, 2], 4.5)
    low = ring_candidates(_cloud(), min_z=4.8)
    assert low.positions[:, 2].min() == pytest.approx(4.8)
    with pytest.raises(ConfigError):
        ring_candidates(_cloud(), heights="sideways")


@pytest.mark.parametrize("cloud", [np.zeros((0, 3)), np.full((5, 3), np.nan), np.ones((7, 3))])
def test_degenerate_prediction_raises(cloud):
    with pytest.raises(PlanningError, match="degenerate"):
        ring_candidates(cloud)
