"""A completer that needs no training: the symmetries of the observed cloud, mirrored into space not yet seen.

The objects a UAV inspects stand upright and are mostly built symmetric: towers, tanks, chimneys and cans turn about
a vertical axis; hulls, fuselages, buildings and boxes mirror about vertical planes. :class:`SymmetryCompleter`
looks for both in the observed cloud (world frame, Z up) and returns the cloud with its turned or mirrored copies,
following Thrun and Wegbreit, "Shape from Symmetry" (ICCV 2005): hypothesise, score by agreement where the copy
meets observed surface, keep what agrees, refine, and copy into the rest.

1. Rotation about a vertical axis (:func:`fit_vertical_axis`): in every horizontal slice a surface of revolution is
   a circle about one common axis. One linear least-squares fit (each slice's own radius eliminated by centring)
   gives the axis; points off their slice's circle are trimmed and the fit repeated. The symmetry holds when most
   points lie within ``tolerance`` of their circle, the arcs span enough angle to pin the centre down, and the
   radii are of the object's size (a flat wall fits an enormous circle).
2. Reflection about vertical planes (:func:`find_planes`): plane normals every ``180 / angles`` degrees, each
   through the middle of the cloud's extent along it. A mirrored point near observed surface agrees when it lies
   on that surface (within ``tolerance`` of the nearest observed point's tangent plane, and within the sampling
   gap of it: a point that continues a seen face past its seen edge would have been seen); mirrored points far
   from every observed point land in space not yet seen and count neither way. A hypothesis scores the share of
   agreeing points among those near observed surface; the best are refined by Gauss-Newton on the point-to-plane
   distances (symmetric ICP).

Observed points are returned unchanged (the same float64 values), so a benchmark can tell prediction from echo.
"""

from __future__ import annotations

import numbers
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from prednbv.completion.base import Completer, Predictions, cloud_radius, rotation_about_z, validate_points
from prednbv.errors import ConfigError

__all__ = ["SymmetryCompleter", "Axis", "Plane", "fit_vertical_axis", "find_planes", "reflect", "turn_about_axis",
           "surface", "Surface"]


class Axis(NamedTuple):
    """A vertical axis of rotational symmetry.

    Attributes
    ----------
    centre : (2,) float64, world x and y of the axis
    inliers : (N,) bool, points within the tolerance of their slice's circle
    score : float in [0, 1], the share of inliers
    span_deg : float, median angle the slices' arcs cover about the axis, degrees
    radius : float, median distance of the inliers to the axis, metres
    """

    centre: np.ndarray
    inliers: np.ndarray
    score: float
    span_deg: float
    radius: float


class Plane(NamedTuple):
    """A vertical plane ``{p : n · p = offset}`` with ``n = (cos θ, sin θ, 0)``, and how well the cloud mirrors in it.

    Attributes
    ----------
    theta : float, radians in [0, π)
    offset : float, metres
    score : float in [0, 1], the share of mirrored points near observed surface that lie on it
    support : float in [0, 1], the share of all mirrored points that lie on observed surface
    new : float in [0, 1], the share of mirrored points that land far from observed surface (the prediction)
    """

    theta: float
    offset: float
    score: float
    support: float
    new: float

    @property
    def normal(self) -> np.ndarray:
        """(3,) float64 unit normal, horizontal."""
        return np.array([np.cos(self.theta), np.sin(self.theta), 0.0])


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


def turn_about_axis(points: np.ndarray, centre: np.ndarray, angle: float) -> np.ndarray:
    """(N, 3) points turned by ``angle`` radians about the vertical axis through ``centre`` (2,)."""
    origin = np.array([centre[0], centre[1], 0.0])
    return (points - origin) @ rotation_about_z(angle).T + origin


# --------------------------------------------------------------------------------------------- rotation
def _slices(z: np.ndarray, height: float) -> np.ndarray:
    """(N,) int slice index of each height."""
    return np.floor((z - z.min()) / height).astype(np.int64)


def _axis_lstsq(xy: np.ndarray, slices: np.ndarray, weights: np.ndarray) -> np.ndarray | None:
    """Common centre (2,) of circles, one per slice: ``|xy|² = 2 c · xy + k_slice``, k eliminated by centring."""
    counts = np.bincount(slices, weights=weights)
    safe = np.where(counts > 0, counts, 1.0)
    q = (xy**2).sum(axis=1)
    mean_xy = np.stack([np.bincount(slices, weights * xy[:, i]) for i in range(2)], axis=1) / safe[:, None]
    mean_q = np.bincount(slices, weights * q) / safe
    A = 2.0 * (xy - mean_xy[slices]) * np.sqrt(weights)[:, None]
    b = (q - mean_q[slices]) * np.sqrt(weights)
    if np.linalg.matrix_rank(A) < 2:
        return None
    return np.linalg.lstsq(A, b, rcond=None)[0]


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


def fit_vertical_axis(points: np.ndarray, tolerance: float, slice_height: float, iterations: int = 3) -> Axis | None:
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

    Returns
    -------
    Axis, or None when the slices cannot pin a centre down (fewer than two distinct directions).
    """
    xy, slices = points[:, :2], _slices(points[:, 2], slice_height)
    weights = np.ones(len(points))
    centre = None
    for _ in range(iterations):
        fit = _axis_lstsq(xy, slices, weights)
        if fit is None:
            return None
        centre = fit
        rho = np.linalg.norm(xy - centre, axis=1)
        residual = np.abs(rho - _slice_medians(rho, slices, weights)[slices])
        weights = (residual < 3 * tolerance).astype(np.float64)
        if weights.sum() < 3:
            return None
    inliers = residual < tolerance
    if inliers.sum() < 3:
        return None
    angles = np.arctan2(*(xy[inliers] - centre).T[::-1])
    return Axis(centre, inliers, float(inliers.mean()), _arc_span(angles, slices[inliers]),
                float(np.median(rho[inliers])))


# --------------------------------------------------------------------------------------------- reflection
def _plane_scores(sample: np.ndarray, surf: Surface, normals: np.ndarray, offsets: np.ndarray,
                  tolerance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(score, support, new) (H,) of H hypotheses, normals (H, 3) and offsets (H,), on a (S, 3) sample.

    score: share of the mirrored points near observed surface that lie on it; support: share of all mirrored points
    that lie on it; new: share that land far from any observed point (in space not yet seen).
    """
    signed = sample @ normals.T - offsets  # (S, H)
    mirrored = sample[:, None, :] - 2.0 * signed[..., None] * normals[None]
    near, on = (m.reshape(signed.shape).sum(axis=0) for m in surf.agree(mirrored.reshape(-1, 3), tolerance))
    return on / np.maximum(near, 1), on / len(sample), 1.0 - near / len(sample)


def _plane_residuals(points: np.ndarray, surf: Surface, params: np.ndarray, tolerance: float) -> np.ndarray:
    """(N,) signed distance of each mirrored point to the tangent plane of its nearest observed point; 0 where
    the mirrored point is not near observed surface or lies more than 3 ``tolerance`` off it (robust)."""
    n = np.array([np.cos(params[0]), np.sin(params[0]), 0.0])
    mirrored = reflect(points, n, params[1])
    dist, idx = surf.tree.query(mirrored, distance_upper_bound=surf.near)
    idx = np.where(np.isfinite(dist), idx, 0)
    off = np.einsum("ij,ij->i", mirrored - surf.points[idx], surf.normals[idx])
    return np.where(np.isfinite(dist) & (np.abs(off) < 3 * tolerance), off, 0.0)


def _refine(points: np.ndarray, surf: Surface, theta: float, offset: float, tolerance: float,
            iterations: int = 4) -> tuple[float, float]:
    """(theta, offset) refined by Gauss-Newton on the point-to-plane distances of the mirrored points (symmetric
    point-to-plane ICP: the correspondences are re-found every iteration, the Jacobian by finite differences)."""
    params = np.array([theta, offset], dtype=np.float64)
    steps = np.array([1e-4, 1e-4 * max(surf.near, 1e-9)])
    for _ in range(iterations):
        r = _plane_residuals(points, surf, params, tolerance)
        active = r != 0
        if active.sum() < 10:
            break
        J = np.stack([(_plane_residuals(points, surf, params + np.eye(2)[i] * steps[i], tolerance) - r) / steps[i]
                      for i in range(2)], axis=1)
        delta = np.linalg.lstsq(J[active], -r[active], rcond=None)[0]
        params += np.clip(delta, [-0.05, -surf.near], [0.05, surf.near])
    return float(params[0] % np.pi), float(params[1] if params[0] % (2 * np.pi) < np.pi else -params[1])


def find_planes(surf: Surface, sample: np.ndarray, tolerance: float, angles: int = 36,
                offsets: tuple[float, ...] = (0.0,), keep: int = 4) -> list[Plane]:
    """Vertical symmetry planes of a cloud, best first (see the module notes).

    Parameters
    ----------
    surf : Surface of the observed cloud (world frame, Z up)
    sample : (S, 3) float64, the points mirrored to score and refine a hypothesis
    tolerance : float
        A mirrored point lies on observed surface within this distance of its tangent plane (metres).
    angles : int
        Normal directions tried over 180 degrees (the refinement then leaves the grid).
    offsets : sequence of float
        Plane offsets tried, as fractions of the extent along the normal about its middle (default: the middle;
        a face's own plane also mirrors it onto itself, so offsets away from the middle find false planes).
    keep : int
        Hypotheses refined and returned.

    Returns
    -------
    list of Plane, at most ``keep``, sorted by score, scored on ``sample`` after refinement.
    """
    theta = np.arange(angles) * np.pi / angles
    normals = np.stack([np.cos(theta), np.sin(theta), np.zeros(angles)], axis=1)
    low, high = np.percentile(surf.points @ normals.T, [1, 99], axis=0)
    grid = (((low + high) / 2)[:, None] + np.outer(high - low, np.asarray(offsets))).ravel()
    score, support, _ = _plane_scores(sample, surf, np.repeat(normals, len(offsets), axis=0), grid, tolerance)
    planes = []
    for h in np.argsort(-score * support, kind="stable")[:keep]:
        t, d = _refine(sample, surf, theta[h // len(offsets)], grid[h], tolerance)
        n = np.array([[np.cos(t), np.sin(t), 0.0]])
        s, u, new = (float(v[0]) for v in _plane_scores(sample, surf, n, np.array([d]), tolerance))
        planes.append(Plane(t, d, s, u, new))
    return sorted(planes, key=lambda p: -p.score)


def _distinct(planes: list[Plane], min_angle_deg: float = 20.0) -> list[Plane]:
    """Planes whose normals differ by at least ``min_angle_deg`` from every better one."""
    out: list[Plane] = []
    for plane in planes:
        gaps = [abs((plane.theta - p.theta + np.pi / 2) % np.pi - np.pi / 2) for p in out]
        if all(g >= np.radians(min_angle_deg) for g in gaps):
            out.append(plane)
    return out


# --------------------------------------------------------------------------------------------- completer
def _check_fraction(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 <= value <= 1:
        raise ConfigError(f"{name} must be a number in [0, 1], got {value!r}")
    return float(value)


class SymmetryCompleter(Completer):
    """Completes a cloud with its rotational symmetry about a vertical axis or its vertical mirror planes.

    Parameters
    ----------
    num_points : int
        Points returned (the observed cloud and its copies, subsampled; fewer when there are fewer), >= 1.
    turns : int
        Copies of a rotationally symmetric cloud, turned by ``2π k / turns``, >= 2.
    tolerance : float
        Fraction of the cloud's radius a point may lie off its circle and still be on the surface of revolution
        (default 0.5 %: half the F-score threshold, so the copies stay within it).
    min_rotation_score : float
        Share of points that must lie on the surface of revolution, in [0, 1].
    min_span_deg : float
        Median angle the slices' arcs must cover about the axis (a short arc pins no centre down).
    min_plane_score, min_plane_support, min_plane_new : float
        A plane is kept when, of the mirrored points near observed surface, at least ``min_plane_score`` lie on it,
        at least ``min_plane_support`` of all mirrored points do, and at least ``min_plane_new`` land in space not
        yet seen (a plane that maps the view onto itself predicts nothing); in [0, 1].
    sample_points : int
        Observed points mirrored to score each plane hypothesis.
    seed : int
        Seed of the subsampling: one cloud and one seed give one completion.

    Notes
    -----
    :meth:`complete_many` returns one prediction whose agreement is a confidence: a copied point carries the score of
    the symmetry that made it, an observed point the best symmetry's score (so a cloud with no symmetry comes back
    alone and with low confidence).
    """

    def __init__(self, num_points: int = 4096, turns: int = 24, tolerance: float = 0.005,
                 min_rotation_score: float = 0.6, min_span_deg: float = 60.0, min_plane_score: float = 0.8,
                 min_plane_support: float = 0.2, min_plane_new: float = 0.05, sample_points: int = 300,
                 seed: int = 0):
        if isinstance(num_points, bool) or not isinstance(num_points, (int, np.integer)) or num_points < 1:
            raise ConfigError(f"num_points must be an integer >= 1, got {num_points!r}")
        if isinstance(turns, bool) or not isinstance(turns, (int, np.integer)) or turns < 2:
            raise ConfigError(f"turns must be an integer >= 2 (copies about the axis), got {turns!r}")
        if not (isinstance(tolerance, numbers.Real) and 0 < tolerance < 1):
            raise ConfigError(f"tolerance must be in (0, 1) (a fraction of the cloud's radius), got {tolerance!r}")
        self.num_points, self.turns, self.tolerance = int(num_points), int(turns), float(tolerance)
        self.min_rotation_score = _check_fraction("min_rotation_score", min_rotation_score)
        self.min_plane_score = _check_fraction("min_plane_score", min_plane_score)
        self.min_plane_support = _check_fraction("min_plane_support", min_plane_support)
        self.min_plane_new = _check_fraction("min_plane_new", min_plane_new)
        self.min_span_deg, self.sample_points, self.seed = float(min_span_deg), int(sample_points), int(seed)

    def complete(self, points: np.ndarray) -> np.ndarray:
        """(N, 3) float64 world -> (M, 3) float64 world, M <= num_points: observed points and symmetric copies."""
        return self.complete_many(points).cloud

    def complete_many(self, points: np.ndarray) -> Predictions:
        """One prediction and its per-point confidence in [0, 1] (see the class notes)."""
        pts = validate_points(points, what="observed cloud")
        rng = np.random.default_rng(self.seed)
        copies, scores = self.copies(pts, rng)
        cloud = np.concatenate([pts, *copies])
        confidence = np.concatenate([np.full(len(pts), max(scores, default=0.0))]
                                    + [np.full(len(c), s) for c, s in zip(copies, scores, strict=True)])
        if len(cloud) > self.num_points:
            keep = np.sort(rng.choice(len(cloud), self.num_points, replace=False))
            cloud, confidence = cloud[keep], confidence[keep]
        return Predictions((cloud,), confidence)

    def copies(self, points: np.ndarray, rng: np.random.Generator) -> tuple[list[np.ndarray], list[float]]:
        """The symmetric copies of a (N, 3) cloud and each copy's score: turned copies, else mirrored ones."""
        if len(points) < 8:
            return [], []
        radius = cloud_radius(points)
        if not radius > 0:
            return [], []
        axis = self.rotation(points, radius)
        if axis is not None:
            inliers = points[axis.inliers]
            return [turn_about_axis(inliers, axis.centre, 2 * np.pi * k / self.turns) for k in
                    range(1, self.turns)], [axis.score] * (self.turns - 1)
        return self.mirrors(points, rng)

    def rotation(self, points: np.ndarray, radius: float) -> Axis | None:
        """The vertical axis the cloud turns about, or None when it does not pass the thresholds."""
        height = max(float(np.ptp(points[:, 2])) / 40, 2 * self.tolerance * radius)
        axis = fit_vertical_axis(points, self.tolerance * radius, height)
        if axis is None or axis.score < self.min_rotation_score or axis.span_deg < self.min_span_deg:
            return None
        centroid_gap = np.linalg.norm(points[:, :2].mean(axis=0) - axis.centre)
        return axis if axis.radius < 2 * radius and centroid_gap < 2 * radius else None

    def mirrors(self, points: np.ndarray, rng: np.random.Generator) -> tuple[list[np.ndarray], list[float]]:
        """Copies mirrored in up to two distinct planes that pass the thresholds, and in both together."""
        surf = surface(points)
        sample = points[rng.choice(len(points), min(self.sample_points, len(points)), replace=False)]
        planes = [p for p in _distinct(find_planes(surf, sample, self.tolerance * cloud_radius(points)))
                  if p.score >= self.min_plane_score and p.support >= self.min_plane_support
                  and p.new >= self.min_plane_new][:2]
        copies = [reflect(points, p.normal, p.offset) for p in planes]
        scores = [p.score for p in planes]
        if len(planes) == 2:
            copies.append(reflect(copies[0], planes[1].normal, planes[1].offset))
            scores.append(planes[0].score * planes[1].score)
        return copies, scores
