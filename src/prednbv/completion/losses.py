"""Completion losses with the official PoinTr semantics: Chamfer ℓ1/ℓ2 and Earth Mover's Distance.

- ``chamfer_l1(x, y) = (mean(sqrt(d1)) + mean(sqrt(d2))) / 2`` and ``chamfer_l2(x, y) = mean(d1) + mean(d2)``
  (no /2), where ``d1``/``d2`` are squared nearest-neighbour distances x->y and y->x and the means run over every
  point of the batch (B·N and B·M entries).
- ``ignore_zeros=True`` (the metrics' setting) drops rows whose coordinate **sum** is exactly 0, and only when B == 1,
  as the official code does.
- EMD: :func:`emd_approx` (entropic optimal transport, differentiable, for training) and :func:`emd_exact`
  (Hungarian assignment with scipy, for evaluation up to a few thousand points).

Values are unscaled; papers and the official logs print CD ×1000 (see :mod:`prednbv.completion.metrics`).
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from prednbv.completion.ops import nearest_neighbour

__all__ = ["chamfer_l1", "chamfer_l2", "ChamferDistanceL1", "ChamferDistanceL2", "emd_approx", "emd_exact"]


def _safe_sqrt(d: torch.Tensor) -> torch.Tensor:
    """sqrt with a zero (sub)gradient at 0 instead of NaN; the forward value is exactly ``sqrt(d)``."""
    positive = d > 0
    return torch.where(positive, torch.where(positive, d, torch.ones_like(d)).sqrt(), torch.zeros_like(d))


def _drop_zero_rows(x: torch.Tensor, y: torch.Tensor, ignore_zeros: bool) -> tuple[torch.Tensor, torch.Tensor]:
    """The official ``ignore_zeros``: at B == 1 only, drop rows with x + y + z == 0."""
    if not ignore_zeros or x.shape[0] != 1:
        return x, y
    return x[x.sum(dim=2).ne(0)].unsqueeze(0), y[y.sum(dim=2).ne(0)].unsqueeze(0)


def chamfer_l1(x: torch.Tensor, y: torch.Tensor, ignore_zeros: bool = False) -> torch.Tensor:
    """Chamfer distance ℓ1, the official ``ChamferDistanceL1``.

    Parameters
    ----------
    x : (B, N, 3) float tensor
    y : (B, M, 3) float tensor
    ignore_zeros : bool
        Drop rows whose coordinate sum is 0 (zero padding), only when B == 1.

    Returns
    -------
    scalar tensor ``(mean sqrt(d1) + mean sqrt(d2)) / 2``, differentiable through the nearest pairs. At a zero distance
    the gradient is 0 (the official op gives NaN there).
    """
    x, y = _drop_zero_rows(x, y, ignore_zeros)
    nn_ = nearest_neighbour(x, y)
    return (_safe_sqrt(nn_.dist1).mean() + _safe_sqrt(nn_.dist2).mean()) / 2


def chamfer_l2(x: torch.Tensor, y: torch.Tensor, ignore_zeros: bool = False) -> torch.Tensor:
    """Chamfer distance ℓ2, the official ``ChamferDistanceL2``: ``mean(d1) + mean(d2)`` on squared distances.

    Parameters and returns as :func:`chamfer_l1`.
    """
    x, y = _drop_zero_rows(x, y, ignore_zeros)
    nn_ = nearest_neighbour(x, y)
    return nn_.dist1.mean() + nn_.dist2.mean()


class ChamferDistanceL1(nn.Module):
    """Module form of :func:`chamfer_l1` (the official class name): ``forward(x, y) -> scalar``."""

    distance = staticmethod(chamfer_l1)

    def __init__(self, ignore_zeros: bool = False):
        super().__init__()
        self.ignore_zeros = ignore_zeros

    def forward(self, x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
        return self.distance(x, y, self.ignore_zeros)


class ChamferDistanceL2(ChamferDistanceL1):
    """Module form of :func:`chamfer_l2` (the official class name): ``forward(x, y) -> scalar``."""

    distance = staticmethod(chamfer_l2)


def _pairwise_sq(x: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """(B, N, 3), (B, M, 3) -> (B, N, M) squared distances by direct differences."""
    diff = x.unsqueeze(2) - y.unsqueeze(1)
    return (diff * diff).sum(-1)


def _check_equal_sets(x: torch.Tensor, y: torch.Tensor) -> None:
    if x.dim() != 3 or x.shape != y.shape or x.shape[-1] != 3:
        raise ValueError(f"EMD needs two (B, N, 3) sets of equal size, got {tuple(x.shape)} and {tuple(y.shape)}")


@torch.no_grad()
def _sinkhorn_plan(cost: torch.Tensor, eps: float, iters: int) -> torch.Tensor:
    """Entropic transport plan between uniform marginals, log domain with eps annealing: (B, N, M), rows sum 1/N."""
    bsz, n, m = cost.shape
    log_a, log_b = -np.log(n), -np.log(m)
    f = torch.zeros(bsz, n, 1, dtype=cost.dtype, device=cost.device)
    g = torch.zeros(bsz, 1, m, dtype=cost.dtype, device=cost.device)
    start = max(float(cost.max()), eps)
    for e in np.geomspace(start, eps, iters):
        f = e * log_a - e * torch.logsumexp((g - cost) / e, dim=2, keepdim=True)
        g = e * log_b - e * torch.logsumexp((f - cost) / e, dim=1, keepdim=True)
    return torch.exp((f + g - cost) / eps)


def emd_approx(x: torch.Tensor, y: torch.Tensor, eps: float = 1e-3, iters: int = 100) -> torch.Tensor:
    """Approximate Earth Mover's Distance for training (entropic OT / Sinkhorn).

    The transport plan is computed without gradient on squared distances; the returned value is the plan-weighted mean
    Euclidean distance, so its gradient is that of the transport cost at the fixed plan (the envelope theorem).
    Memory is O(B·N·M).

    Parameters
    ----------
    x, y : (B, N, 3) float tensors
        Equal-size sets.
    eps : float
        Final entropic regularisation, in squared-distance units (annealed from the largest cost).
    iters : int
        Sinkhorn iterations.

    Returns
    -------
    (B,) tensor: approximate mean matched distance per sample (exact EMD as eps -> 0).
    """
    _check_equal_sets(x, y)
    plan = _sinkhorn_plan(_pairwise_sq(x.detach(), y.detach()), eps, iters)
    dist = _safe_sqrt(_pairwise_sq(x, y))
    return (plan * dist).sum(dim=(1, 2))


def emd_exact(x: torch.Tensor, y: torch.Tensor, match_on: str = "squared") -> torch.Tensor:
    """Exact Earth Mover's Distance on equal-size sets by optimal assignment (scipy ``linear_sum_assignment``).

    The official metric is ``mean(sqrt(d))`` over the matched pairs of a (near-)optimal bijection found on squared
    distances (auction algorithm, eps 0.005, 100 iterations); here the bijection is optimal.

    Parameters
    ----------
    x, y : (B, N, 3) tensors
        Equal-size sets; a few thousand points at most (O(N³) time, O(N²) memory).
    match_on : {"squared", "euclidean"}
        Cost minimised by the bijection: squared distances (as the official auction) or distances (true EMD/W1).

    Returns
    -------
    (B,) float64 tensor: mean Euclidean distance of the matched pairs, per sample.
    """
    from scipy.optimize import linear_sum_assignment

    _check_equal_sets(x, y)
    if match_on not in ("squared", "euclidean"):
        raise ValueError(f"match_on must be 'squared' or 'euclidean', got {match_on!r}")
    out = []
    for xb, yb in zip(x.detach().cpu().double().numpy(), y.detach().cpu().double().numpy(), strict=True):
        sq = ((xb[:, None, :] - yb[None, :, :]) ** 2).sum(-1)
        rows, cols = linear_sum_assignment(sq if match_on == "squared" else np.sqrt(sq))
        out.append(np.sqrt(sq[rows, cols]).mean())
    return torch.tensor(out, dtype=torch.float64)
