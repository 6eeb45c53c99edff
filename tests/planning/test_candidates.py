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


def _mast():
    # a 20 m mast: centroid (0, 0, 10), d_max 10, z-range 20; the outer rings 1.2 d_max = 12 m from its axis
    return np.array([[0.0, 0, 0], [0, 0, 20]])


def test_band_heights_move_the_outer_rings_until_a_level_lidars_band_reaches_the_top_and_bottom():
    vlp16 = (np.radians(15.0), np.radians(15.0))  # a level VLP-16: 12 tan 15° = 3.215 m above and below at the axis
    paper = ring_candidates(_mast())
    assert np.allclose(paper.positions[12:24, 2], 15) and np.allclose(paper.positions[24:, 2], 5)  # ± 0.25 x 20
    band = ring_candidates(_mast(), heights="band", reach=vlp16)
    assert np.allclose(band.positions[12:24, 2], 20 - 12 * np.tan(vlp16[0]))  # 16.785: its lowest ray hits 20 m
    assert np.allclose(band.positions[24:, 2], 12 * np.tan(vlp16[1]))  # 3.215: its lowest ray hits the foot at 0
    assert np.allclose(band.positions[:12], paper.positions[:12])  # the centre ring as the paper's
    boxed = ring_candidates(_mast(), heights="band", reach=vlp16, extent=np.array([0.0, 30.0]))
    assert np.allclose(boxed.positions[12:24, 2], 30 - 12 * np.tan(vlp16[0]))  # the inspection box's top, 26.785
    camera = ring_candidates(_mast(), heights="band", reach=None)  # a sensor aimed at the centre: the paper's
    assert np.allclose(camera.positions, paper.positions)
    wide = np.array([[-50.0, 0, 0], [50, 0, 5]])  # from 60 m a level band spans ±16 m: the paper's ±1.25 m stand
    assert np.allclose(ring_candidates(wide, heights="band", reach=vlp16).positions,
                       ring_candidates(wide).positions)
