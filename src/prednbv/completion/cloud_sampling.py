"""The symmetry completer's cloud work apart from symmetry: how line-like a scan is, the points filling its gaps,
and an output sample spread over space."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from prednbv.observation import voxel_keys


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
