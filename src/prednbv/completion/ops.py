"""Point-cloud operators of PoinTr in plain PyTorch (CPU and CUDA).

The official PoinTr needs two CUDA extensions for its forward pass (``furthest_point_sample`` and
``gather_operation`` from pointnet2_ops) and one for its loss (``chamfer``). This module replaces them with
device-agnostic torch code that reproduces their results:

- :func:`furthest_point_sample` follows the pointnet2 kernel exactly: the first pick is index 0, points with
  ``x² + y² + z² <= 1e-3`` are never picked afterwards (this is how zero-padded inputs are handled), distances are
  float32 direct differences ``(x - px)² + (y - py)² + (z - pz)²`` summed in that order, and the next pick is the
  arg-max of the running minimum distance (lowest index on exact ties).
- :func:`square_distance`, :func:`knn_point` and :func:`get_knn_index` are the kNN helpers of the model, ranking
  neighbours by the ``-2·a·bᵀ + |a|² + |b|²`` form the official code uses (on CPU, large problems use k-d trees
  with a rounding-error bound, and the dense computation for the queries where a tie is possible: the same sets).
- :func:`nearest_neighbour` gives the Chamfer op's squared nearest-neighbour distances in both directions (k-d trees
  on CPU, chunked matmul form elsewhere, so memory stays bounded), with gradients flowing through the nearest pairs
  only (the CUDA op's semantics).

All functions take batched tensors; the only Python loop is over the ``m`` picks of FPS.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

#: Squared norm at or below which the pointnet2 FPS kernel never picks a point (after the first pick).
FPS_SKIP_SQ_NORM = 1e-3

#: Number of neighbours of the geometry-aware transformer blocks.
GEOMETRY_K = 8


def _sum3(sq: torch.Tensor) -> torch.Tensor:
    """Sum of the last axis of size 3 as ``(a + b) + c``, the order of the CUDA kernels."""
    return sq[..., 0] + sq[..., 1] + sq[..., 2]


def furthest_point_sample(xyz: torch.Tensor, m: int, backend: str | None = None) -> torch.Tensor:
    """Farthest point sampling with the semantics of the pointnet2 CUDA kernel.

    Parameters
    ----------
    xyz : (B, N, 3) float tensor
        Points; computed in float32 whatever the input dtype, as the kernel does.
    m : int
        Number of points to pick, ``m >= 1``.
    backend : {"numpy", "torch"}, optional
        ``"numpy"`` (CPU tensors only; the default there, about 3x faster than torch eager on CPU because the
        sequential loop is dominated by per-op overhead) or ``"torch"`` (any device; the default off CPU). Both give
        identical indices.

    Returns
    -------
    idx : (B, m) int64 tensor, on the device of ``xyz``
        ``idx[:, 0] == 0``. Points with squared norm ``<= 1e-3`` are never picked after the first; if every point is
        skipped, all picks are 0. On exact distance ties the lowest index wins.
    """
    if xyz.dim() != 3 or xyz.shape[-1] != 3:
        raise ValueError(f"xyz must be (B, N, 3), got {tuple(xyz.shape)}")
    if m < 1:
        raise ValueError(f"m must be >= 1, got {m}")
    backend = backend or ("numpy" if xyz.device.type == "cpu" else "torch")
    if backend == "numpy":
        if xyz.device.type != "cpu":
            raise ValueError("the numpy FPS backend needs a CPU tensor; use backend='torch'")
        return torch.from_numpy(_fps_numpy(xyz.detach().to(torch.float32).numpy(), m))
    if backend == "torch":
        return _fps_torch(xyz, m)
    raise ValueError(f"unknown FPS backend {backend!r}; expected 'numpy' or 'torch'")


def _fps_numpy(pts: np.ndarray, m: int) -> np.ndarray:
    """The FPS loop on a (B, N, 3) float32 array -> (B, m) int64; only the m picks are a Python loop."""
    bsz, n, _ = pts.shape
    planes = np.ascontiguousarray(pts.transpose(2, 0, 1))  # (3, B, N)
    sq = planes * planes
    valid = (sq[0] + sq[1] + sq[2]) > np.float32(FPS_SKIP_SQ_NORM)
    # Skipped points carry -1 forever: min(-1, d >= 0) stays -1, so argmax never picks them unless all are
    # skipped (then argmax is 0, the kernel's besti = 0).
    temp = np.where(valid, np.float32(1e10), np.float32(-1.0))
    flat = pts.reshape(-1, 3)
    base = np.arange(bsz) * n
    out = np.zeros((bsz, m), dtype=np.int64)
    dist = np.empty((bsz, n), dtype=np.float32)
    old = np.zeros(bsz, dtype=np.int64)
    for j in range(1, m):
        p = flat[old + base].T[:, :, None]  # (3, B, 1)
        np.subtract(planes, p, out=sq)
        np.multiply(sq, sq, out=sq)
        np.add(sq[0], sq[1], out=dist)
        np.add(dist, sq[2], out=dist)
        np.minimum(temp, dist, out=temp)
        old = temp.argmax(axis=1)
        out[:, j] = old
    return out


@torch.no_grad()
def _fps_torch(xyz: torch.Tensor, m: int) -> torch.Tensor:
    """The FPS loop in torch on any device; coordinate planes kept (B, N) so small batches stay single-threaded."""
    pts = xyz.detach().to(torch.float32)
    bsz, n, _ = pts.shape
    xs, ys, zs = (c.contiguous() for c in pts.unbind(-1))
    valid = (xs * xs + ys * ys + zs * zs) > FPS_SKIP_SQ_NORM
    temp = torch.where(valid, 1e10, -1.0).to(torch.float32)
    flat = pts.reshape(-1, 3)
    base = torch.arange(bsz, device=pts.device) * n
    old = torch.zeros(bsz, dtype=torch.long, device=pts.device)
    picks = [old]
    for _ in range(1, m):
        p = flat[old + base]
        dx, dy, dz = xs - p[:, 0:1], ys - p[:, 1:2], zs - p[:, 2:3]
        dx.mul_(dx)
        dx += dy.mul_(dy)
        dx += dz.mul_(dz)
        torch.minimum(temp, dx, out=temp)
        old = temp.argmax(dim=1)
        picks.append(old)
    return torch.stack(picks, dim=1)


def gather_points(points: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """Gather rows of a channel-last batch: ``out[b, j] = points[b, idx[b, j]]``.

    Parameters
    ----------
    points : (B, N, C) tensor
    idx : (B, m) integer tensor

    Returns
    -------
    (B, m, C) tensor, differentiable with respect to ``points``.
    """
    return torch.gather(points, 1, idx.long().unsqueeze(-1).expand(-1, -1, points.shape[-1]))


def gather_operation(features: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """Channel-first gather, pointnet2's ``gather_operation``: (B, C, N), (B, m) -> (B, C, m)."""
    return torch.gather(features, 2, idx.long().unsqueeze(1).expand(-1, features.shape[1], -1))


def fps(xyz: torch.Tensor, m: int) -> torch.Tensor:
    """Farthest-point subsample of a point batch, the official ``misc.fps``: (B, N, 3) -> (B, m, 3)."""
    return gather_points(xyz, furthest_point_sample(xyz, m))


def square_distance(src: torch.Tensor, dst: torch.Tensor) -> torch.Tensor:
    """Squared distances in the official matmul form ``-2·src·dstᵀ + |src|² + |dst|²``.

    Parameters
    ----------
    src : (B, N, C) tensor
    dst : (B, M, C) tensor

    Returns
    -------
    (B, N, M) tensor; may be slightly negative for coincident points (float32 cancellation), as in the official code.
    """
    dist = -2 * torch.matmul(src, dst.transpose(1, 2))
    dist += torch.sum(src**2, -1).unsqueeze(-1)  # in place: same rounding as out of place, less memory traffic
    dist += torch.sum(dst**2, -1).unsqueeze(1)
    return dist


#: Above this many query-reference pairs, CPU kNN may use k-d trees (see :func:`knn_point`).
KNN_DENSE_MAX_PAIRS = 2**17

#: torch's CPU ``topk`` returns the k smallest of n in ascending order (``std::partial_sort``) when
#: ``n >= TOPK_PARTIAL_SORT_RATIO * k``, and in ``std::nth_element``'s order otherwise. The k-d tree path is the CPU
#: default only in the first regime, where it can reproduce the dense order too.
TOPK_PARTIAL_SORT_RATIO = 64

#: Bound on ``|float32 official form - exact squared distance|``, in units of ``u · (|q| + max|p|)²`` (u the unit
#: roundoff of the dtype). A rounding-error analysis of ``-2·q·p + |q|² + |p|²`` (any summation order, with or
#: without FMA) gives about 5; 8 leaves room.
KNN_TIE_ULPS = 8


def knn_point(k: int, xyz: torch.Tensor, new_xyz: torch.Tensor, backend: str | None = None) -> torch.Tensor:
    """Indices of the ``k`` nearest points of ``xyz`` to each query (the query itself included if it is in ``xyz``).

    Neighbours are ranked by the official :func:`square_distance` values and chosen by ``topk``. Backends:

    - ``"dense"``: the whole (B, Nq, Nk) matrix, then ``topk`` -- the official computation, any device.
    - ``"kdtree"``: the dense backend's neighbour sets without the dense matrix. scipy k-d trees find each query's
      ``k + 1`` nearest points exactly (float64); where the gap between the k-th and (k+1)-th exceeds twice the
      rounding-error bound of the official float32 form (:data:`KNN_TIE_ULPS`), no other point can rank into the
      dense top-k, so the set is the dense one. Queries where a tie is possible (lattices, equal-distance shells),
      and those whose chosen neighbours tie exactly in the official form, take the dense computation, row by row;
      a sample with duplicated points (a tiled cloud) takes it whole. This holds for any BLAS that computes float32
      products in float32 (torch's default matmul precision). The k come in ascending official-form order, the
      dense backend's order when ``Nk >= TOPK_PARTIAL_SORT_RATIO · k`` on a BLAS that sums the 3 coordinates as
      an FMA chain (MKL, as measured); elsewhere only the order within the k may differ. It is the CPU default for
      float32 above ``KNN_DENSE_MAX_PAIRS`` pairs in that regime (the grouper's 2048 x 2048 self-kNN;
      ``benchmarks/bench_pointr.py --knn`` times it).

    Parameters
    ----------
    k : int
    xyz : (B, Nk, 3) tensor
        Reference points.
    new_xyz : (B, Nq, 3) tensor
        Query points.
    backend : {"dense", "kdtree"}, optional

    Returns
    -------
    (B, Nq, k) int64 tensor. Consumers max-pool over the k, so only the set matters to them, but the order
    changes float sums downstream (GroupNorm statistics) in the last bits.
    """
    backend = backend or _default_knn_backend(k, xyz, new_xyz)
    if backend == "dense":
        return _knn_dense(k, xyz, new_xyz)
    if backend == "kdtree":
        return _knn_kdtree(k, xyz, new_xyz)
    raise ValueError(f"unknown kNN backend {backend!r}; expected 'dense' or 'kdtree'")


def _default_knn_backend(k: int, xyz: torch.Tensor, new_xyz: torch.Tensor) -> str:
    """``"kdtree"`` for large float32 CPU problems in topk's sorted regime, else ``"dense"``."""
    num_k = xyz.shape[1]
    large = num_k * new_xyz.shape[1] > KNN_DENSE_MAX_PAIRS and num_k >= TOPK_PARTIAL_SORT_RATIO * k
    cpu_float32 = xyz.device.type == "cpu" and xyz.dtype == new_xyz.dtype == torch.float32
    return "kdtree" if large and cpu_float32 else "dense"


def _knn_dense(k: int, xyz: torch.Tensor, new_xyz: torch.Tensor) -> torch.Tensor:
    """The official computation: ``topk`` of the whole (B, Nq, Nk) matrix."""
    return torch.topk(square_distance(new_xyz, xyz), k, dim=-1, largest=False, sorted=False).indices


@torch.no_grad()
def _knn_kdtree(k: int, xyz: torch.Tensor, new_xyz: torch.Tensor) -> torch.Tensor:
    """The dense backend's sets via exact k-d tree neighbours, dense rows where a tie is possible (see knn_point)."""
    ref, query = xyz.detach(), new_xyz.detach()
    if k >= ref.shape[1]:  # every point is a neighbour: nothing to gain
        return _knn_dense(k, ref, query)
    return torch.stack([_knn_kdtree_sample(k, r, q) for r, q in zip(ref, query, strict=True)])


def _knn_kdtree_sample(k: int, ref: torch.Tensor, query: torch.Tensor) -> torch.Tensor:
    """One sample: (Nk, 3) references, (Nq, 3) queries -> (Nq, k) int64, the dense sets; needs k < Nk."""
    from scipy.spatial import cKDTree

    ref64, query64 = ref.cpu().double().numpy(), query.cpu().double().numpy()
    if not _tree_pays(ref64, query64):
        return _knn_dense(k, ref[None], query[None])[0]
    dist, cand = cKDTree(ref64).query(query64, k=k + 1, workers=-1)  # (Nq, k + 1), exact, ascending
    gap = np.diff(dist * dist, axis=1)  # (Nq, k) gaps between consecutive exact squared distances
    slack = 2 * _rounding_bound(ref64, query64, ref.dtype)[:, None]  # official values may be this close to swap
    redo = gap[:, -1] <= slack[:, 0]  # the (k+1)-th or a farther point may rank in: the set is not certain
    idx = cand[:, :k]
    unsure = np.flatnonzero((gap[:, :-1] <= slack).any(1) & ~redo)  # set certain, order within it not
    idx[unsure], tied = _official_order(ref, query[torch.from_numpy(unsure)], idx[unsure])
    redo[unsure[tied]] = True
    idx = torch.from_numpy(idx).to(ref.device)
    rows = torch.from_numpy(np.flatnonzero(redo)).to(ref.device)
    if len(rows):
        idx[rows] = _knn_dense_rows(k, ref, query, rows)
    return idx


def _tree_pays(ref64: np.ndarray, query64: np.ndarray) -> bool:
    """Whether the k-d tree path is worth taking: finite points and no duplicated reference points.

    Duplicates (a tiled cloud) tie exactly in the official form, so most queries would need their dense row anyway.
    """
    if not (np.isfinite(ref64).all() and np.isfinite(query64).all()):
        return False
    rows = np.ascontiguousarray(ref64).view(np.dtype((np.void, ref64.itemsize * 3)))  # one item per point
    return len(np.unique(rows)) == len(ref64)


def _rounding_bound(ref64: np.ndarray, query64: np.ndarray, dtype: torch.dtype) -> np.ndarray:
    """(Nq,) bound on the error of the official form for each query against any reference point (see KNN_TIE_ULPS)."""
    unit_roundoff = torch.finfo(dtype).eps / 2
    reach = np.linalg.norm(query64, axis=1) + np.linalg.norm(ref64, axis=1).max()
    return KNN_TIE_ULPS * unit_roundoff * reach * reach


def _official_order(ref: torch.Tensor, query: torch.Tensor, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sort rows of neighbour indices by the official form's float32 values, the order dense ``topk`` returns.

    Parameters
    ----------
    ref : (Nk, 3) float tensor
    query : (R, 3) float tensor
    idx : (R, k) int array
        Neighbours of each query in ``ref``.

    Returns
    -------
    idx : (R, k) int array, sorted
    tied : (R,) bool array
        Rows where two of the k values are equal: their order in ``topk`` is not reproducible. Dtypes other than
        float32 keep the given (exact-distance) order and report no ties.

    Notes
    -----
    The values are computed as MKL's sgemm does for 3 coordinates (an FMA chain, emulated in float64: exact
    products, one rounding per step), then the float32 additions of :func:`square_distance`.
    """
    if ref.dtype != torch.float32 or not len(idx):
        return idx, np.zeros(len(idx), dtype=bool)
    ref32, query32 = ref.cpu().numpy(), query.cpu().numpy()
    prod = query32[:, None, :].astype(np.float64) * ref32[idx]  # (R, k, 3), exact
    dot = prod[..., 0].astype(np.float32)
    # float64 sum then float32 rounding: a true FMA except when the sum rounds onto a float32 midpoint (about 1 in
    # 5e8 steps), which could only swap two neighbours within the k, never change the set.
    for axis in (1, 2):
        dot = (prod[..., axis] + dot).astype(np.float32)
    value = -2 * torch.from_numpy(dot)
    value += torch.sum(query.cpu() ** 2, -1).unsqueeze(-1)
    value += torch.sum(ref.cpu() ** 2, -1)[torch.from_numpy(idx)]
    value, order = torch.sort(value, dim=-1, stable=True)
    tied = (value[:, 1:] == value[:, :-1]).any(-1).numpy()
    return np.take_along_axis(idx, order.numpy(), axis=1), tied


def _knn_dense_rows(k: int, ref: torch.Tensor, query: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
    """The dense backend's rows ``rows`` of one sample: (Nk, 3), (Nq, 3), (R,) -> (R, k).

    A one-row matrix product takes BLAS's matrix-vector path, whose rounding differs from the matrix product of the
    full problem, so a single row is computed as two.
    """
    sub = query[rows] if len(rows) > 1 else query[rows].expand(2, -1)
    return _knn_dense(k, ref[None], sub[None])[0, : len(rows)]


def get_knn_index(coor_q: torch.Tensor, coor_k: torch.Tensor | None = None, k: int = GEOMETRY_K) -> torch.Tensor:
    """Flat kNN index of the geometry-aware blocks, the official ``get_knn_index`` layout.

    Parameters
    ----------
    coor_q : (B, 3, Nq) tensor
        Query coordinates, channel first.
    coor_k : (B, 3, Nk) tensor, optional
        Reference coordinates; ``coor_q`` when omitted (self-kNN).
    k : int

    Returns
    -------
    (B * k * Nq,) int64 tensor
        Row indices into a ``(B * Nk, C)`` feature matrix, laid out as ``(B, k, Nq)``.
    """
    coor_k = coor_q if coor_k is None else coor_k
    with torch.no_grad():
        bsz, _, num_k = coor_k.shape
        idx = knn_point(k, coor_k.transpose(1, 2), coor_q.transpose(1, 2)).transpose(-1, -2)  # (B, k, Nq)
        base = torch.arange(bsz, device=coor_q.device).view(-1, 1, 1) * num_k
        return (idx + base).reshape(-1)


class NearestNeighbours(NamedTuple):
    """Squared nearest-neighbour distances between two batched point sets (the Chamfer op's output).

    Attributes
    ----------
    dist1 : (B, N) float tensor
        Squared distance of each point of ``a`` to its nearest point of ``b``.
    dist2 : (B, M) float tensor
        Squared distance of each point of ``b`` to its nearest point of ``a``.
    idx1 : (B, N) int64 tensor
        Index into ``b`` of that nearest point.
    idx2 : (B, M) int64 tensor
        Index into ``a`` of that nearest point.
    """

    dist1: torch.Tensor
    dist2: torch.Tensor
    idx1: torch.Tensor
    idx2: torch.Tensor


def _pair_sq_dist(a: torch.Tensor, b: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
    """Direct-difference squared distance of ``a[b, i]`` to ``b[b, idx[b, i]]``: (B, N) with gradient."""
    diff = a - gather_points(b, idx)
    return _sum3(diff * diff)


@torch.no_grad()
def _nearest_index(a: torch.Tensor, b: torch.Tensor, max_elements: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Nearest-neighbour indices a->b and b->a, computed in row chunks of ``a`` of at most ``max_elements`` pairs."""
    bsz, n, _ = a.shape
    m = b.shape[1]
    chunk = max(1, max_elements // max(1, bsz * m))
    idx1 = torch.empty(bsz, n, dtype=torch.long, device=a.device)
    best2 = torch.full((bsz, m), float("inf"), dtype=a.dtype, device=a.device)
    idx2 = torch.zeros(bsz, m, dtype=torch.long, device=a.device)
    for start in range(0, n, chunk):
        d = square_distance(a[:, start : start + chunk], b)  # (B, c, M)
        idx1[:, start : start + chunk] = d.argmin(dim=2)
        val, arg = d.min(dim=1)
        better = val < best2
        best2 = torch.where(better, val, best2)
        idx2 = torch.where(better, arg + start, idx2)
    return idx1, idx2


@torch.no_grad()
def _nearest_index_kdtree(a: torch.Tensor, b: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Exact nearest-neighbour indices a->b and b->a with scipy k-d trees (float64), per sample."""
    from scipy.spatial import cKDTree

    an, bn = a.double().numpy(), b.double().numpy()
    idx1 = np.stack([cKDTree(y).query(x, k=1, workers=-1)[1] for x, y in zip(an, bn, strict=True)])
    idx2 = np.stack([cKDTree(x).query(y, k=1, workers=-1)[1] for x, y in zip(an, bn, strict=True)])
    return torch.from_numpy(idx1.astype(np.int64)), torch.from_numpy(idx2.astype(np.int64))


def nearest_neighbour(a: torch.Tensor, b: torch.Tensor, max_elements: int = 2**25,
                      backend: str | None = None) -> NearestNeighbours:
    """Squared nearest-neighbour distances in both directions, the official ``chamfer`` op in torch.

    The returned distances are float32 direct differences on the nearest pairs, as the CUDA kernel computes them;
    gradients flow only through those pairs, as the CUDA op's backward does. Finding the pairs:

    - ``"kdtree"`` (the default for CPU tensors): scipy k-d trees in float64, exact and fast on CPU.
    - ``"torch"`` (the default elsewhere): the matmul form in chunks of at most ``max_elements`` point pairs,
      so memory stays bounded at any size.

    The two agree except between neighbours whose distances are equal to float32 rounding, where any choice gives
    the same distance to within that rounding.

    Parameters
    ----------
    a : (B, N, 3) float tensor
    b : (B, M, 3) float tensor
    max_elements : int
        Largest number of pairwise distances held at once (``"torch"`` backend).
    backend : {"kdtree", "torch"}, optional

    Returns
    -------
    NearestNeighbours
    """
    if a.dim() != 3 or b.dim() != 3 or a.shape[-1] != 3 or b.shape[-1] != 3 or a.shape[0] != b.shape[0]:
        raise ValueError(f"need (B, N, 3) and (B, M, 3), got {tuple(a.shape)} and {tuple(b.shape)}")
    backend = backend or ("kdtree" if a.device.type == "cpu" else "torch")
    if backend == "kdtree":
        idx1, idx2 = _nearest_index_kdtree(a.detach(), b.detach())
    elif backend == "torch":
        idx1, idx2 = _nearest_index(a.detach(), b.detach(), max_elements)
    else:
        raise ValueError(f"unknown nearest-neighbour backend {backend!r}; expected 'kdtree' or 'torch'")
    return NearestNeighbours(_pair_sq_dist(a, b, idx1), _pair_sq_dist(b, a, idx2), idx1, idx2)
