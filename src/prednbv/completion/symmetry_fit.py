"""Finding symmetry in an observed cloud: a rotation axis from circles fitted per slice across it, mirror planes
scored point to plane; the geometry SymmetryCompleter stands on.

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
from prednbv.observation import voxel_keys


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


# --------------------------------------------------------------------------------------------- reflection
class Verdict(NamedTuple):
    """What the evidence says of Q predicted points, (Q,) bool each, exclusive: ``on`` observed surface,
    ``against`` it, or ``new`` (in space not yet seen: the prediction proper)."""

    on: np.ndarray
    against: np.ndarray
    new: np.ndarray


def verdict(queries: np.ndarray, surf: Surface, tolerance: float, free_space=None) -> Verdict:
    """:class:`Verdict` of (Q, 3) points: ``on`` where they agree with the observed surface (:meth:`Surface.agree`);
    ``against`` where ``free_space`` (anything with ``is_free((Q, 3)) -> (Q,) bool``: a map, a view) says a sensor
    saw the space empty, or, without one, where they lie near observed surface but off it (a point behind a
    surface is not against it: a sensor cannot see there)."""
    near, on = surf.agree(queries, tolerance)
    if free_space is None:
        return Verdict(on, near & ~on, ~near)
    against = ~on & np.asarray(free_space.is_free(queries), dtype=bool)
    return Verdict(on, against, ~on & ~against)


def _plane_scores(sample: np.ndarray, surf: Surface, normals: np.ndarray, offsets: np.ndarray,
                  tolerance: float, free_space=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(score, support, new) (H,) of H hypotheses, normals (H, 3) and offsets (H,), on a (S, 3) sample.

    score: share of the mirrored points with evidence (on observed surface or against it) that lie on it; support:
    share of all mirrored points that lie on it; new: share that land in space not yet seen (:func:`verdict`).
    """
    signed = sample @ normals.T - offsets  # (S, H)
    mirrored = sample[:, None, :] - 2.0 * signed[..., None] * normals[None]
    on, against, new = (m.reshape(signed.shape).sum(axis=0)
                        for m in verdict(mirrored.reshape(-1, 3), surf, tolerance, free_space))
    return on / np.maximum(on + against, 1), on / len(sample), new / len(sample)


def _normal_of(params: np.ndarray, base: np.ndarray | None) -> np.ndarray:
    """The unit normal of a plane's parameters: ``(θ, offset)`` of a vertical plane, ``n = (cos θ, sin θ, 0)``
    (``base`` None); else ``(a, b, offset)``, the exponential map about ``base`` (3, 3) (rows: the first normal and
    two directions across it), ``n = cos|w| n₀ + sin|w| ŵ``, ``w = a u + b v``."""
    if base is None:
        return np.array([np.cos(params[0]), np.sin(params[0]), 0.0])
    w = params[0] * base[1] + params[1] * base[2]
    size = float(np.linalg.norm(w))
    return base[0] if size == 0 else np.cos(size) * base[0] + np.sin(size) / size * w


def _plane_residuals(points: np.ndarray, surf: Surface, params: np.ndarray, tolerance: float,
                     base: np.ndarray | None = None) -> np.ndarray:
    """(N,) signed distance of each mirrored point to the tangent plane of its nearest observed point; 0 where
    the mirrored point is not near observed surface or lies more than 3 ``tolerance`` off it (robust)."""
    mirrored = reflect(points, _normal_of(params, base), params[-1])
    dist, idx = surf.tree.query(mirrored, distance_upper_bound=surf.near)
    idx = np.where(np.isfinite(dist), idx, 0)
    off = np.einsum("ij,ij->i", mirrored - surf.points[idx], surf.normals[idx])
    return np.where(np.isfinite(dist) & (np.abs(off) < 3 * tolerance), off, 0.0)


def _refine(points: np.ndarray, surf: Surface, normal: np.ndarray, offset: float, tolerance: float,
            tilt: bool = False, iterations: int = 4) -> tuple[np.ndarray, float]:
    """(normal, offset) refined by Gauss-Newton on the point-to-plane distances of the mirrored points (symmetric
    point-to-plane ICP: the correspondences are re-found every iteration, the Jacobian by finite differences); a
    vertical plane stays vertical unless ``tilt``."""
    if tilt:
        across = np.linalg.svd(normal[None])[2][1:]  # two unit directions across the normal
        base, params = np.vstack([normal, across]), np.array([0.0, 0.0, offset])
    else:
        base, params = None, np.array([np.arctan2(normal[1], normal[0]), offset], dtype=np.float64)
    steps = np.array([*[1e-4] * (len(params) - 1), 1e-4 * max(surf.near, 1e-9)])
    bounds = np.array([*[0.05] * (len(params) - 1), surf.near])
    for _ in range(iterations):
        r = _plane_residuals(points, surf, params, tolerance, base)
        active = r != 0
        if active.sum() < 10:
            break
        J = np.stack([(_plane_residuals(points, surf, params + np.eye(len(params))[i] * steps[i], tolerance, base)
                       - r) / steps[i] for i in range(len(params))], axis=1)
        delta = np.linalg.lstsq(J[active], -r[active], rcond=None)[0]
        params += np.clip(delta, -bounds, bounds)
    return _normal_of(params, base), float(params[-1])


def great_circles(poles: np.ndarray, angles: int) -> np.ndarray:
    """(K · angles, 3) unit normals every ``180 / angles`` degrees around the great circle of each (K, 3) unit pole
    (for the pole +Z: ``(cos θ, sin θ, 0)``, the vertical planes)."""
    theta = np.arange(angles) * np.pi / angles
    flat = np.stack([np.cos(theta), np.sin(theta), np.zeros(angles)], axis=1)
    return np.concatenate([flat if np.allclose(pole, [0.0, 0.0, 1.0]) else flat @ frame_towards(pole)
                           for pole in np.atleast_2d(poles)])


def find_planes(surf: Surface, sample: np.ndarray, tolerance: float, angles: int = 36,
                offsets: tuple[float, ...] = (0.0,), keep: int = 4, free_space=None,
                poles: np.ndarray | None = None, min_angle_deg: float = 20.0, coarse: float = 4.0) -> list[Plane]:
    """Symmetry planes of a cloud, best first (see the module notes): vertical ones, or around given poles.

    Parameters
    ----------
    surf : Surface of the observed cloud (world frame, Z up)
    sample : (S, 3) float64, the points mirrored to score and refine a hypothesis
    tolerance : float
        A mirrored point lies on observed surface within this distance of its tangent plane (metres).
    angles : int
        Normal directions tried over 180 degrees around each great circle (the refinement then leaves the grid).
    offsets : sequence of float
        Plane offsets tried, as fractions of the extent along the normal about its middle (default: the middle;
        without ``free_space`` a face's own plane also mirrors it onto itself, so offsets away from the middle find
        false planes).
    keep : int
        Hypotheses refined and returned.
    free_space : object with ``is_free((Q, 3)) -> (Q,) bool``, optional
        Space a sensor saw empty: a mirrored point there is evidence against the plane (:func:`verdict`).
    poles : (K, 3) float64, optional
        Gravity unknown: the normals tried are the poles (:func:`principal_directions`: a box's face normals are
        among them) and those around each pole's great circle (:func:`great_circles`), and the refinement tilts
        them freely; the hypotheses refined are the
        best ``keep`` whose normals lie ``min_angle_deg`` apart, ranked with ``coarse`` times the tolerance (a
        normal a few degrees off its plane mirrors far points farther off than the tolerance). Default: vertical
        planes only (the best ``keep``, ranked at the tolerance).

    Returns
    -------
    list of Plane, at most ``keep``, sorted by score, scored on ``sample`` after refinement. Hypotheses are
    ranked for refinement by their net evidence, the share of mirrored points on observed surface less the share
    against it (``support · (2 - 1 / score)``), which is ``score · support`` where nothing is against.
    """
    normals = great_circles(np.array([0.0, 0.0, 1.0]), angles) if poles is None \
        else np.concatenate([poles, great_circles(poles, angles)])  # a face's normal is a pole, exactly
    low, high = np.percentile(surf.points @ normals.T, [1, 99], axis=0)
    grid = (((low + high) / 2)[:, None] + np.outer(high - low, np.asarray(offsets))).ravel()
    rough = tolerance if poles is None else coarse * tolerance  # a grid of tilted normals 10° apart scores rough
    score, support, _ = _plane_scores(sample, surf, np.repeat(normals, len(offsets), axis=0), grid, rough,
                                      free_space)
    rank = score * support if free_space is None else support * (2 - 1 / np.maximum(score, 1e-9))
    order = np.argsort(-rank, kind="stable")
    if poles is not None:  # the circles cross: refine distinct normals, not one plane found from several poles
        order = order[_distinct(normals[order // len(offsets)], min_angle_deg)]
    planes = []
    for h in order[:keep]:
        n, d = _refine(sample, surf, normals[h // len(offsets)], grid[h], tolerance, tilt=poles is not None)
        s, u, new = (float(v[0]) for v in _plane_scores(sample, surf, n[None], np.array([d]), tolerance, free_space))
        planes.append(Plane(n, d, s, u, new))
    return sorted(planes, key=lambda p: -p.score)


def _distinct(normals: np.ndarray, min_angle_deg: float) -> np.ndarray:
    """Indices of the (H, 3) unit normals, best first, that lie at least ``min_angle_deg`` from every one before."""
    out: list[int] = []
    for i, n in enumerate(normals):
        if all(abs(n @ normals[j]) <= np.cos(np.radians(min_angle_deg)) for j in out):
            out.append(i)
    return np.array(out, dtype=np.int64)


def distinct_planes(planes: list[Plane], min_angle_deg: float = 20.0) -> list[Plane]:
    """Planes whose normals differ by at least ``min_angle_deg`` from every better one."""
    return [planes[i] for i in _distinct(np.array([p.normal for p in planes]).reshape(-1, 3), min_angle_deg)]


# --------------------------------------------------------------------------------------------- sampling
def linearity(points: np.ndarray, neighbours: int = 8) -> float:
    """Median over (N, 3) points of ``1 - σ₂ / σ₁``, σ₁ >= σ₂ the two largest standard deviations of each point's
    ``neighbours`` nearest (itself included): near 1 where a cloud is made of scan lines (a LiDAR's channels, each
    sampled far more finely than the lines are apart), near 0.2 for a camera's grid of pixels."""
    if len(points) < 3:
        return 0.0
    idx = cKDTree(points).query(points, k=min(neighbours, len(points)))[1]
    local = points[idx] - points[idx].mean(axis=1, keepdims=True)
    sigma = np.sqrt(np.clip(np.linalg.eigvalsh(np.einsum("nki,nkj->nij", local, local)), 0, None))
    return float(np.median(1 - sigma[:, 1] / np.maximum(sigma[:, 2], 1e-300)))


def fill_gaps(points: np.ndarray, step: float, max_gap: float, neighbours: int) -> np.ndarray:
    """(F, 3) points on the segments between each of (N, 3) points and its ``neighbours`` nearest, for the pairs
    farther apart than ``step`` and nearer than ``max_gap`` (metres): ``floor(d / step)`` points evenly spaced
    between the two, so a sparse scan's gaps (a camera's pixels at 1-3 % of the radius apart, a LiDAR's channels
    at 5-10 %) are sampled every ``step``. On a smooth surface of curvature radius ρ a chord of length d lies
    within d² / 8ρ of it; a chord across a silhouette lies in space the sensor saw empty, which a judge removes."""
    if len(points) < 2:
        return np.zeros((0, 3))
    dist, idx = cKDTree(points).query(points, k=min(neighbours, len(points) - 1) + 1, distance_upper_bound=max_gap)
    first = np.repeat(np.arange(len(points)), idx.shape[1] - 1)
    second, dist = idx[:, 1:].ravel(), dist[:, 1:].ravel()
    keep = np.isfinite(dist) & (second > first) & (dist > step)
    first, second, dist = first[keep], second[keep], dist[keep]
    inserts = np.floor(dist / step).astype(np.int64)
    pair = np.repeat(np.arange(len(first)), inserts)
    rank = np.arange(len(pair)) - np.repeat(np.cumsum(inserts) - inserts, inserts) + 1
    fraction = (rank / (inserts[pair] + 1))[:, None]
    return points[first[pair]] * (1 - fraction) + points[second[pair]] * fraction


def cell_ids(points: np.ndarray, size: float) -> np.ndarray:
    """(N,) int64 id of each (N, 3) point's cell in a voxel grid of ``size`` metres (one id per occupied cell)."""
    keys = voxel_keys(points, size)
    keys -= keys.min(axis=0)
    span = keys.max(axis=0) + 1
    return keys[:, 0] + span[0] * (keys[:, 1] + span[1] * keys[:, 2])


def spread_sample(points: np.ndarray, count: int, rng: np.random.Generator, iterations: int = 6) -> np.ndarray:
    """(count,) sorted indices of (N, 3) points, N > count, spread over the space they cover: one random point
    from each cell of a voxel grid with at least ``count`` occupied cells, then ``count`` of those at random. The
    cell size is searched in ``iterations`` tries, each guessed from the last as a surface's count would follow
    (``cells ∝ size⁻²``, aiming 20 % above ``count``) and kept inside the bracket the tries so far set (else
    their geometric mean); the coarsest try with enough cells is kept (all points when none has). A dense copy and
    a sparse one then share the budget by the area they cover, not by their number of points."""
    order = rng.permutation(len(points))
    shuffled = points[order]
    fine, coarse = 0.0, np.inf  # the coarsest size with enough cells, the finest without
    size = float(np.ptp(points, axis=0).max()) / np.sqrt(count) or 1.0
    best = np.arange(len(points))
    for _ in range(iterations):
        first = np.unique(cell_ids(shuffled, size), return_index=True)[1]
        if len(first) >= count:
            fine, best = size, first
        else:
            coarse = size
        guess = size * np.sqrt(len(first) / (1.2 * count))
        if not fine < guess < coarse:
            guess = np.sqrt(fine * coarse) if fine > 0 and np.isfinite(coarse) else guess / 2 if fine == 0 \
                else guess * 2
        size = guess
    return np.sort(order[rng.choice(best, count, replace=False)])
