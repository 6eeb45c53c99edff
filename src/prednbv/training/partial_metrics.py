"""How well a completion of one partial view does: precision of its predicted points, recall of the unseen surface,
F-scores of the partial and of partial plus prediction."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.errors import ConfigError

#: F-score threshold in the normalised frame (1 % of the object's radius); equals metrics.FSCORE_THRESHOLD.
THRESHOLD = 0.01


#: An output point this close to an input point (normalised frame) is the input repeated, not a prediction.
ECHO_TOLERANCE = 1e-5


class Scores(NamedTuple):
    """The metrics of one view (see the module docstring); shares and F-scores in [0, 1].

    ``precision_predicted`` is NaN when the completer predicted no point beyond its input; the two hidden-surface
    fields are NaN when the view's visibility is not known.
    """

    n_partial: int
    n_predicted: int
    f_partial: float
    precision_partial: float
    recall_partial: float
    f_union: float
    precision_union: float
    recall_union: float
    precision_predicted: float
    unseen_share: float
    recall_gained: float
    f_completion: float
    hidden_share: float = float("nan")
    recall_gained_hidden: float = float("nan")

    @property
    def delta_f(self) -> float:
        """``f_union - f_partial``: what adding the prediction does to the F-score."""
        return self.f_union - self.f_partial


# ------------------------------------------------------------------------------------------------------- metrics
def nearest_distances(points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Distance of each point to its nearest reference point.

    Parameters
    ----------
    points : (N, 3) float
    reference : (M, 3) float

    Returns
    -------
    (N,) float64; inf everywhere when M = 0.
    """
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    if len(reference) == 0:
        return np.full(len(points), np.inf)
    return cKDTree(np.asarray(reference, dtype=np.float64)).query(points)[0]


def _share(mask: np.ndarray) -> float:
    """Mean of a boolean (N,) mask; NaN when N = 0."""
    return float(mask.mean()) if len(mask) else float("nan")


def fscore(precision: float, recall: float) -> float:
    total = precision + recall
    return 2 * precision * recall / total if total > 0 else 0.0


def precision_recall(pred: np.ndarray, gt: np.ndarray, threshold: float) -> tuple[float, float]:
    """(precision, recall) at ``threshold`` of a (N, 3) prediction against (M, 3) ground truth (0 for N = 0)."""
    if len(pred) == 0:
        return 0.0, 0.0
    return (_share(nearest_distances(pred, gt) < threshold), _share(nearest_distances(gt, pred) < threshold))


def predicted_only(output: np.ndarray, partial: np.ndarray, tolerance: float = ECHO_TOLERANCE) -> np.ndarray:
    """The completer's output less the points that repeat an input point.

    Parameters
    ----------
    output : (M, 3) float, the completer's output
    partial : (P, 3) float, its input, same frame
    tolerance : float
        An output point within this distance of an input point is dropped.

    Returns
    -------
    (K, 3) float64, K <= M.
    """
    output = np.asarray(output, dtype=np.float64).reshape(-1, 3)
    return output[nearest_distances(output, partial) > tolerance]


def score_view(partial: np.ndarray, output: np.ndarray, gt: np.ndarray, threshold: float = THRESHOLD,
               hidden: np.ndarray | None = None) -> Scores:
    """Score one view (see the module docstring), all clouds in one frame.

    Parameters
    ----------
    partial : (P, 3) float, P >= 1
        The observed points.
    output : (M, 3) float
        The completer's output; points that repeat an input point are not counted as predicted.
    gt : (G, 3) float, G >= 1
        Ground-truth surface samples.
    threshold : float
        Distance threshold of the F-score, precision and recall, > 0.
    hidden : (G,) bool, optional
        Ground-truth samples the sensor cannot see at all (:func:`hidden_samples`); None: the hidden-surface
        fields are NaN.

    Returns
    -------
    Scores
    """
    if not threshold > 0:
        raise ConfigError(f"the F-score threshold must be > 0, got {threshold}")
    partial, gt = (np.asarray(a, dtype=np.float64).reshape(-1, 3) for a in (partial, gt))
    predicted = predicted_only(output, partial)
    p_part, r_part = precision_recall(partial, gt, threshold)
    unseen = gt[nearest_distances(gt, partial) >= threshold]
    p_pred = _share(nearest_distances(predicted, gt) < threshold)
    p_union, r_union = precision_recall(np.concatenate([partial, predicted]), gt, threshold)
    f_completion = fscore(*precision_recall(np.asarray(output, dtype=np.float64).reshape(-1, 3), gt, threshold))
    gained = _share(nearest_distances(unseen, predicted) < threshold) if len(unseen) else 0.0
    hidden_share, gained_hidden = float("nan"), float("nan")
    if hidden is not None:
        hidden_share = float(np.mean(hidden))
        gained_hidden = _share(nearest_distances(gt[hidden], predicted) < threshold) if hidden.any() else 0.0
    return Scores(len(partial), len(predicted), fscore(p_part, r_part), p_part, r_part, fscore(p_union, r_union),
                  p_union, r_union, p_pred, len(unseen) / len(gt), gained, f_completion, hidden_share,
                  gained_hidden)
