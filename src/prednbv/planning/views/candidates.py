"""Candidate views on three rings around a (predicted) cloud, as in the paper (§III-B).

With c the cloud's centroid, d_max the distance of its farthest point from c and z-range its height: one ring at
c's height with radius 1.5 d_max, and one 0.25 z-range above and one below with radius 1.2 d_max, every 30°
(12 × 3 = 36 views), each camera aimed at c. The authors' release instead puts the outer rings at c ± half the
cloud's top height above c (``heights='release'``). ``heights='band'`` fits the outer rings to a sensor held level
with a band of channels (a UAV's LiDAR, ±15°: from 1.2 d_max its band spans ±0.32 d_max at c's axis, so a tall
object's foot and top lie outside every paper ring's band): each moves out from the paper's height, where needed,
until its band reaches the top (bottom) of the cloud and of a given extent (the inspection box) at c's axis; a
camera, aimed at c, keeps the paper's rings. Views below the lowest allowed altitude are lifted to it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.errors import PlanningError, check_choice
from prednbv.geometry import look_at_many

RING_HEIGHTS = ("paper", "release", "band")


class Candidates(NamedTuple):
    """Candidate views.

    poses : (K, 4, 4) T_world_camera, optical frames aimed at ``center``.
    positions : (K, 3) world frame (``poses[:, :3, 3]``).
    center : (3,) the cloud's centroid, world frame.
    d_max : metres from ``center`` to the farthest point.
    z_range : metres between the cloud's lowest and highest points.
    """

    poses: np.ndarray
    positions: np.ndarray
    center: np.ndarray
    d_max: float
    z_range: float


def validate_prediction(points: np.ndarray, what: str = "prediction") -> np.ndarray:
    """(N, 3) float64 copy of ``points``; PlanningError if empty, non-finite or all in one spot."""
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise PlanningError(f"degenerate {what}: need a non-empty (N, 3) cloud, got shape {points.shape}")
    if not np.all(np.isfinite(points)):
        raise PlanningError(f"degenerate {what}: {int((~np.isfinite(points)).any(axis=1).sum())} of {len(points)}"
                            " points are NaN or inf; the completer must return finite points")
    if np.ptp(points, axis=0).max() <= 1e-9 * max(1.0, np.abs(points).max()):
        raise PlanningError(f"degenerate {what}: all {len(points)} points lie in one spot "
                            f"{points[0].round(4).tolist()}; candidate rings need a cloud with extent")
    return points


def ring_offsets(d_max: float, z_range: float, top: float, heights: str = "paper",
                 step_deg: float = 30.0, scale: float = 1.0, reach: tuple[float, float] | None = None,
                 span: tuple[float, float] | None = None) -> np.ndarray:
    """(K, 3) candidate positions relative to the centre: centre ring first, then above, then below.

    top : metres from the centre up to the cloud's highest point (used by ``heights='release'``).
    scale : the rings' radii × this (1: the paper's 1.5 and 1.2 d_max).
    reach, span : with ``heights='band'``, the (up, down) radians a level sensor sees above and below its horizon
        (None: a sensor aimed at the centre, the paper's rings) and the (down, up) metres below and above the
        centre its outer rings' bands must reach.
    """
    check_choice("ring heights", heights, RING_HEIGHTS)
    dz = 0.5 * top if heights == "release" else 0.25 * z_range
    outer = 1.2 * scale * d_max
    up, down = (dz, dz) if heights != "band" or reach is None else band_heights(dz, outer, reach, span)
    azimuth = np.radians(np.arange(0.0, 360.0 - 1e-9, step_deg))
    circle = np.stack([np.cos(azimuth), np.sin(azimuth), np.zeros_like(azimuth)], axis=1)
    rings = [(1.5 * scale * d_max, 0.0), (outer, up), (outer, -down)]
    return np.concatenate([circle * radius + [0.0, 0.0, z] for radius, z in rings])


def band_heights(dz: float, radius: float, reach: tuple[float, float],
                 span: tuple[float, float]) -> tuple[float, float]:
    """(up, down) metres above and below the centre of the outer rings at ``radius`` metres from its axis: the
    paper's ``dz``, or farther where a level sensor's band there, ``reach`` (up, down) radians about its horizon,
    would not reach the ``span`` (down, up) metres below and above the centre on that axis."""
    return (max(dz, span[1] - radius * np.tan(reach[0])), max(dz, span[0] - radius * np.tan(reach[1])))


def ring_candidates(points: np.ndarray, heights: str = "paper", bounds: np.ndarray | None = None,
                    min_z: float | None = None, step_deg: float = 30.0, scale: float = 1.0,
                    reach: tuple[float, float] | None = None, extent: np.ndarray | None = None) -> Candidates:
    """Candidate views around (N, 3) world-frame ``points``.

    bounds : (2, 3) flight box; its lower z is the lowest altitude allowed (``min_z`` overrides it).
    reach : with ``heights='band'``, the sensor's :attr:`~prednbv.sensors.Sensor.vertical_reach` (None: the
        paper's rings). extent : (2,) world z [bottom, top] the outer rings' bands must reach besides the cloud's
        own (the inspection box's; None: the cloud's alone).
    Views below that altitude are lifted to it and still aimed at the centre.
    """
    points = validate_prediction(points)
    center = points.mean(axis=0)
    d_max = float(np.linalg.norm(points - center, axis=1).max())
    z_range = float(np.ptp(points[:, 2]))
    low, high = points[:, 2].min(), points[:, 2].max()
    if extent is not None:
        low, high = min(low, float(extent[0])), max(high, float(extent[1]))
    positions = center + ring_offsets(d_max, z_range, points[:, 2].max() - center[2], heights, step_deg, scale,
                                      reach, (center[2] - low, high - center[2]))
    floor = min_z if min_z is not None else (None if bounds is None else float(np.asarray(bounds)[0, 2]))
    if floor is not None:
        positions[:, 2] = np.maximum(positions[:, 2], floor)
    aim = center
    if np.any(np.linalg.norm(positions - aim, axis=1) < 1e-9):
        aim = center + [0.0, 0.0, -1e-3]
    return Candidates(look_at_many(positions, aim), positions, center, d_max, z_range)
