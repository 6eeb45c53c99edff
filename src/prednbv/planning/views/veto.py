"""The occupancy map as the judge of a prediction: a predicted point in space a sensor has seen empty is wrong.

Whatever produced a prediction (PoinTr-C, the symmetry of the observed cloud, an ensemble), the map knows where
there is nothing: every voxel a ray passed through. :func:`veto_free` drops the predicted points in those voxels
and keeps the ones in unknown space (the prediction's whole point) and in occupied space (surface already seen).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.io import validate_points

__all__ = ["Vetoed", "veto_free"]


class Vetoed(NamedTuple):
    """What survives the map's verdict.

    Attributes
    ----------
    points : (K, 3) float64, world frame, the kept points
    confidence : (K,) float64 or None, their confidence (None when none was given)
    kept : (M,) bool, which of the M predicted points were kept
    """

    points: np.ndarray
    confidence: np.ndarray | None
    kept: np.ndarray


def veto_free(points: np.ndarray, occupancy, confidence: np.ndarray | None = None) -> Vetoed:
    """Drop the predicted points that lie in voxels the map has observed free.

    Parameters
    ----------
    points : (M, 3) float64, world frame
        A prediction (M may be 0).
    occupancy : prednbv.planning.mapping.occupancy.OccupancyMap
        Anything with ``is_free((M, 3)) -> (M,) bool``.
    confidence : (M,) float, optional
        Per-point confidence (``Predictions.agreement``), filtered alongside.

    Returns
    -------
    Vetoed
    """
    pts = validate_points(points, what="predicted cloud", allow_empty=True)
    kept = ~np.asarray(occupancy.is_free(pts), dtype=bool).reshape(len(pts))
    if confidence is None:
        return Vetoed(pts[kept], None, kept)
    return Vetoed(pts[kept], np.asarray(confidence, dtype=np.float64).reshape(len(pts))[kept], kept)
