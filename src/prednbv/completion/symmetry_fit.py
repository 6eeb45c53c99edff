"""Finding symmetry in an observed cloud: a rotation axis from circles fitted per slice across it (mirror planes:
:mod:`~prednbv.completion.symmetry_planes`); the geometry SymmetryCompleter stands on.

With gravity known (Z up) the axis is vertical and the planes are vertical. Without it the hypotheses come from the
cloud itself (:func:`principal_directions`: its principal axes and those of its normals): an axis is sought along
each direction, in the frame that turns it to Z (:func:`frame_towards`), and tilted until the slices' circles share
one centre (the centre moving with height is the axis leaning: :func:`fit_vertical_axis` with ``tilt``); mirror
planes are sought with normals around each direction's great circle, and refined out of it."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from prednbv.completion.base import rotation_about_z


class Axis(NamedTuple):
    """A vertical axis of rotational symmetry.

    Attributes
    ----------
    centre : (2,) float64, world x and y of the axis
    inliers : (N,) bool, points within the tolerance of their slice's circle
    score : float in [0, 1], the share of inliers
    span_deg : float, median angle the slices' arcs cover about the axis, degrees
    radius : float, median distance of the inliers to the axis, metres
    tilt : (2,) float64, the centre's shift per metre of height (0 unless fitted with ``tilt``: the axis leans)
    frame : (3, 3) float64 rotation, or None: the axis is vertical in ``points @ frame.T`` (None: in the world)
    """

    centre: np.ndarray
    inliers: np.ndarray
    score: float
    span_deg: float
    radius: float
    tilt: np.ndarray = np.zeros(2)
    frame: np.ndarray | None = None


class Plane(NamedTuple):
    """A plane ``{p : n · p = offset}`` (vertical with gravity known: ``n = (cos θ, sin θ, 0)``), and how well the
    cloud mirrors in it.

    Attributes
    ----------
    normal : (3,) float64 unit normal
    offset : float, metres
    score : float in [0, 1], the share of mirrored points near observed surface that lie on it
    support : float in [0, 1], the share of all mirrored points that lie on observed surface
    new : float in [0, 1], the share of mirrored points that land far from observed surface (the prediction)
    """

    normal: np.ndarray
    offset: float
    score: float
    support: float
    new: float


class Surface(NamedTuple):
    """An observed cloud prepared for agreement queries.

    Attributes
    ----------
    points : (N, 3) float64
    tree : cKDTree of ``points``
    normals : (N, 3) float64 unit normals of the local tangent planes (PCA of ``k`` neighbours), unoriented
    gap : float, metres: a query point on an observed tangent plane but farther than this from every observed point
        continues a seen face past its seen edge, where a sensor that saw the face would have seen it too
    near : float, metres: a query point within this of an observed point lies where surface was observed
    """

    points: np.ndarray
    tree: cKDTree
    normals: np.ndarray
    gap: float
    near: float

    def agree(self, queries: np.ndarray, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
        """(near, on) (Q,) bool: near observed surface, and on it (within ``tolerance`` of the nearest observed
        point's tangent plane and within ``gap`` of that point)."""
        dist, idx = self.tree.query(queries, distance_upper_bound=self.near)
        near = np.isfinite(dist)
        idx = np.where(near, idx, 0)
        off = np.abs(np.einsum("ij,ij->i", queries - self.points[idx], self.normals[idx]))
        return near, near & (off < tolerance) & (dist < self.gap)


def surface(points: np.ndarray, k: int = 10) -> Surface:
    """:class:`Surface` of a (N, 3) cloud, N >= 3: normals from the ``k`` nearest neighbours; ``gap`` 1.5 and
    ``near`` 4 times the median distance of a point to its nearest neighbour."""
    tree = cKDTree(points)
    dist, idx = tree.query(points, k=min(k, len(points)))
    local = points[idx] - points[idx].mean(axis=1, keepdims=True)
    normals = np.linalg.eigh(np.einsum("nki,nkj->nij", local, local))[1][:, :, 0]
    spacing = float(np.median(dist[:, 1]))
    return Surface(points, tree, normals, 1.5 * spacing, 4.0 * spacing)


def reflect(points: np.ndarray, normal: np.ndarray, offset: float) -> np.ndarray:
    """(N, 3) points mirrored in the plane ``n · p = offset`` (``n`` (3,) unit): ``p - 2 (n · p - offset) n``."""
    return points - 2.0 * (points @ normal - offset)[:, None] * normal


def turn_about_axis(points: np.ndarray, centre: np.ndarray, angle: float,
                    frame: np.ndarray | None = None) -> np.ndarray:
    """(N, 3) points turned by ``angle`` radians about the vertical axis through ``centre`` (2,) (vertical in
    ``points @ frame.T`` when a (3, 3) rotation ``frame`` is given)."""
    origin = np.array([centre[0], centre[1], 0.0])
    if frame is None:
        return (points - origin) @ rotation_about_z(angle).T + origin
    return ((points @ frame.T - origin) @ rotation_about_z(angle).T + origin) @ frame


def frame_towards(direction: np.ndarray) -> np.ndarray:
    """(3, 3) rotation R turning the unit (3,) ``direction`` to +Z (``R @ direction = e_z``), the least turn."""
    d = np.asarray(direction, dtype=np.float64) / np.linalg.norm(direction)
    if d[2] < 0:
        d = -d  # an axis or a great circle has no sign
    v, c = np.cross(d, [0.0, 0.0, 1.0]), float(d[2])
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def principal_directions(points: np.ndarray, normals: np.ndarray, min_angle_deg: float = 10.0) -> np.ndarray:
    """(K, 3) unit directions a cloud offers as axes of symmetry or poles of mirror normals when gravity is not
    known, K <= 6: the principal axes of the (N, 3) points, then those of their (N, 3) unit normals (a surface of
    revolution's normals meet its axis: the least of them), each kept when ``min_angle_deg`` from every one before."""
    out: list[np.ndarray] = []
    for cloud in (points - points.mean(axis=0), normals):
        for d in np.linalg.eigh(cloud.T @ cloud)[1].T[::-1]:
            if all(abs(d @ e) < np.cos(np.radians(min_angle_deg)) for e in out):
                out.append(d)
    return np.array(out)


# --------------------------------------------------------------------------------------------- rotation
def _slices(z: np.ndarray, height: float) -> np.ndarray:
    """(N,) int slice index of each height."""
    return np.floor((z - z.min()) / height).astype(np.int64)


def _axis_lstsq(xy: np.ndarray, slices: np.ndarray, weights: np.ndarray, z: np.ndarray | None = None) \
        -> np.ndarray | None:
    """Common centre (2,) of circles, one per slice: ``|xy|² = 2 c · xy + k_slice``, k eliminated by centring; with
    heights ``z`` (N,) the centre moves with height, ``c = c₀ + z t``, and (c₀, t) (4,) is returned (to first order
    in t, a leaning axis's slices are circles about it)."""
    counts = np.bincount(slices, weights=weights)
    safe = np.where(counts > 0, counts, 1.0)
    q = (xy**2).sum(axis=1)
    columns = xy if z is None else np.concatenate([xy, z[:, None] * xy], axis=1)
    means = np.stack([np.bincount(slices, weights * col) for col in columns.T], axis=1) / safe[:, None]
    mean_q = np.bincount(slices, weights * q) / safe
    A = 2.0 * (columns - means[slices]) * np.sqrt(weights)[:, None]
    b = (q - mean_q[slices]) * np.sqrt(weights)
    solution, _, rank, _ = np.linalg.lstsq(A, b, rcond=None)
    return None if rank < A.shape[1] else solution


def _slice_medians(values: np.ndarray, slices: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Per-slice median of ``values`` over the points of positive weight (NaN for an empty slice)."""
    order = np.lexsort((values, slices))
    keep = order[weights[order] > 0]
    out = np.full(slices.max() + 1, np.nan)
    ids, start, count = np.unique(slices[keep], return_index=True, return_counts=True)
    out[ids] = values[keep][start + count // 2]
    return out


def _arc_span(angles: np.ndarray, slices: np.ndarray) -> float:
    """Median over slices of the angle (degrees) an arc covers: 360 less its largest angular gap."""
    order = np.lexsort((angles, slices))
    a, s = angles[order], slices[order]
    gaps = np.diff(a, append=np.nan)
    same = np.diff(s, append=-1) == 0
    first = np.r_[True, s[1:] != s[:-1]]
    last = np.r_[s[1:] != s[:-1], True]
    wrap = a[first] + 2 * np.pi - a[last]
    largest = np.maximum.reduceat(np.where(same, gaps, 0.0), np.flatnonzero(first))
    return float(np.degrees(np.median(2 * np.pi - np.maximum(largest, wrap))))


def fit_vertical_axis(points: np.ndarray, tolerance: float, slice_height: float, iterations: int = 3,
                      tilt: bool = False) -> Axis | None:
    """Fit a vertical axis of rotational symmetry (see the module notes).

    Parameters
    ----------
    points : (N, 3) float64, world frame, Z up
    tolerance : float
        A point is an inlier within this distance (metres) of its slice's circle; the trimming keeps 3x this.
    slice_height : float
        Height of the horizontal slices, metres, > 0.
    iterations : int
        Fit-trim rounds.
    tilt : bool
        Let the centre move with height (``Axis.tilt``, metres per metre about the mean height): the axis may lean.

    Returns
    -------
    Axis, or None when the slices cannot pin a centre down (fewer than two distinct directions).
    """
    xy, slices = points[:, :2], _slices(points[:, 2], slice_height)
    z = points[:, 2] - points[:, 2].mean() if tilt else None
    weights = np.ones(len(points))
    fit = centre = None
    for _ in range(iterations):
        fit = _axis_lstsq(xy, slices, weights, z)
        if fit is None:
            return None
        centre = fit if z is None else fit[:2] + z[:, None] * fit[2:]
        rho = np.linalg.norm(xy - centre, axis=1)
        residual = np.abs(rho - _slice_medians(rho, slices, weights)[slices])
        weights = (residual < 3 * tolerance).astype(np.float64)
        if weights.sum() < 3:
            return None
    inliers = residual < tolerance
    if inliers.sum() < 3:
        return None
    angles = np.arctan2(*((xy - centre)[inliers]).T[::-1])
    return Axis(fit[:2], inliers, float(inliers.mean()), _arc_span(angles, slices[inliers]),
                float(np.median(rho[inliers])), np.zeros(2) if z is None else fit[2:])


def fit_axis(points: np.ndarray, direction: np.ndarray, tolerance: float, slice_height: float, leans: int = 3) \
        -> Axis | None:
    """An axis of rotational symmetry near the (3,) ``direction`` (no gravity known): in the frame turning the
    direction to Z, the lean :func:`fit_vertical_axis` finds with ``tilt`` is turned out ``leans`` times, then the
    vertical axis of the last frame is fitted (``Axis.frame``; ``slice_height`` in metres). None as
    :func:`fit_vertical_axis`."""
    frame = frame_towards(direction)
    for _ in range(leans):
        axis = fit_vertical_axis(points @ frame.T, tolerance, slice_height, tilt=True)
        if axis is None:
            return None
        frame = frame_towards(frame.T @ np.array([*np.clip(axis.tilt, -0.5, 0.5), 1.0]))
    axis = fit_vertical_axis(points @ frame.T, tolerance, slice_height)
    return None if axis is None else axis._replace(frame=frame)
