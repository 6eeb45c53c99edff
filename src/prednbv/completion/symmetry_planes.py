"""Mirror planes in an observed cloud, scored point to plane against its surface (and a view's free space), and
the verdict on mirrored points: on the observed surface, against it, or new; the planes SymmetryCompleter mirrors
about (:mod:`~prednbv.completion.symmetry_fit` holds the axes and the shared types)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.completion.symmetry_fit import Plane, Surface, frame_towards, reflect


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
