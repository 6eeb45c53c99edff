"""Completion metrics as the official ``utils/metrics.py`` defines them.

- ``F-Score``: threshold 0.01 on (non-squared) nearest-neighbour distances; precision = fraction of predicted points
  within the threshold of the ground truth, recall = fraction of ground-truth points within the threshold of the
  prediction, ``F = 2PR / (P + R)`` (0 when P + R = 0); mean over the batch. No ``ignore_zeros`` here.
- ``CDL1``, ``CDL2``: Chamfer ℓ1/ℓ2 with ``ignore_zeros=True`` (active at batch size 1 only), ×1000.
- ``EMDistance``: mean matched distance ×1000, only when ``require_emd`` (exact assignment here).

The official code takes the pred->gt and gt->pred distances from Open3D; here they come from the same
nearest-neighbour search as the Chamfer distance (float32), which gives the same F-score up to points lying within
float32 rounding of the threshold.
"""

from __future__ import annotations

import torch

from prednbv.completion.losses import chamfer_l1, chamfer_l2, emd_exact
from prednbv.completion.ops import nearest_neighbour

__all__ = ["fscore", "compute_metrics", "METRIC_NAMES", "FSCORE_THRESHOLD"]

#: Distance threshold of the F-score, on the normalised (unit-sphere / PCN) scale.
FSCORE_THRESHOLD = 0.01

METRIC_NAMES = ("F-Score", "CDL1", "CDL2")


def fscore(pred: torch.Tensor, gt: torch.Tensor, threshold: float = FSCORE_THRESHOLD) -> torch.Tensor:
    """Per-sample F-score at ``threshold``.

    Parameters
    ----------
    pred : (B, N, 3) tensor
    gt : (B, M, 3) tensor
    threshold : float
        Absolute Euclidean distance.

    Returns
    -------
    (B,) float tensor in [0, 1].
    """
    with torch.no_grad():
        nn_ = nearest_neighbour(pred, gt)
        precision = (nn_.dist1.sqrt() < threshold).float().mean(dim=1)
        recall = (nn_.dist2.sqrt() < threshold).float().mean(dim=1)
        total = precision + recall
        return torch.where(total > 0, 2 * precision * recall / total.clamp_min(1e-12), torch.zeros_like(total))


def compute_metrics(pred: torch.Tensor, gt: torch.Tensor, require_emd: bool = False) -> dict[str, float]:
    """The official ``Metrics.get(pred, gt)``: {'F-Score', 'CDL1', 'CDL2'} (+ 'EMDistance' when asked).

    Parameters
    ----------
    pred : (B, N, 3) tensor
        Usually the fine output of the model.
    gt : (B, M, 3) tensor
    require_emd : bool
        Also compute the EMD (needs N == M; exact, so keep N at a few thousand).

    Returns
    -------
    dict
        F-Score in [0, 1] (batch mean); CDL1, CDL2 and EMDistance ×1000, as papers print them.
    """
    with torch.no_grad():
        out = {
            "F-Score": float(fscore(pred, gt).mean()),
            "CDL1": float(chamfer_l1(pred, gt, ignore_zeros=True)) * 1000.0,
            "CDL2": float(chamfer_l2(pred, gt, ignore_zeros=True)) * 1000.0,
        }
        if require_emd:
            out["EMDistance"] = float(emd_exact(pred, gt).mean()) * 1000.0
        return out
