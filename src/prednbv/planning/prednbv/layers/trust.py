"""Calibration: how far the prediction is trusted, from what captures confirmed of what it promised."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from prednbv.planning.prednbv.options import TrustOptions


class Calibration:
    """The trust in [0, 1] a planner places in its prediction.

    After a view is chosen, :meth:`promise` records the predicted points it promised; after its capture,
    :meth:`update` averages the trust with the share of them the observed cloud now confirms (an observed point
    within ``radius``). A capture that added no point confirms nothing. In a team each agent's promise is its
    own, judged at that agent's next decision (by everything the team has seen by then).
    """

    def __init__(self, options: TrustOptions):
        self.options = options
        self.reset()

    def reset(self) -> None:
        self.trust, self._promised = 1.0, {}

    def promise(self, points: np.ndarray, points_seen: int, confidence: np.ndarray | None = None,
                agent: int = 0) -> None:
        """(N, 3) predicted points the view ``agent`` chose promised, with the number of points seen before its
        capture and the (N,) confidence the prediction placed in each (None: all alike); a capture confirms the
        promise in proportion to the confidence of the points it saw, so a guess the completer was unsure of costs
        less trust when it is not seen."""
        points = np.asarray(points, dtype=np.float64)
        weights = None if confidence is None else np.asarray(confidence, dtype=np.float64).reshape(len(points))
        self._promised[agent] = (points, points_seen, weights)

    def update(self, observed, radius: float, agent: int = 0) -> float:
        """The trust after the capture of ``agent``'s promised view (unchanged if none is pending)."""
        if agent not in self._promised:
            return self.trust
        promised, before, weights = self._promised.pop(agent)
        if len(observed) == before or len(promised) == 0:
            confirmed = 0.0 if len(promised) else 1.0
        else:
            distance, _ = cKDTree(observed.points).query(promised, k=1)
            hit = distance <= radius
            confirmed = float(np.mean(hit) if weights is None or not weights.sum() > 0 else
                              np.average(hit, weights=weights))
        self.trust = self.options.memory * self.trust + (1 - self.options.memory) * confirmed
        return self.trust
