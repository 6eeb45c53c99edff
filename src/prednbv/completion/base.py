"""The completion extension point, importable without torch.

The planner depends only on :class:`Completer`: anything that maps an observed cloud to a predicted cloud in the
same (world) frame. :class:`~prednbv.completion.completer.PoinTrCompleter` is the PoinTr implementation; tests and
baselines can use :class:`IdentityCompleter`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np

from prednbv.io import validate_points

__all__ = ["Completer", "IdentityCompleter", "validate_points"]


class Completer(ABC):
    """Predicts the complete shape of an object from a partial observation."""

    @abstractmethod
    def complete(self, points: np.ndarray) -> np.ndarray:
        """Complete one cloud.

        Parameters
        ----------
        points : (N, 3) float64, world frame
            Observed points of the target, N >= 1, all finite.

        Returns
        -------
        (M, 3) float64, world frame
            Predicted surface points.

        Raises
        ------
        InvalidPointCloud
            Empty input, NaN/inf, or not (N, 3).
        """

    def complete_batch(self, clouds: Sequence[np.ndarray]) -> list[np.ndarray]:
        """Complete several clouds; the default calls :meth:`complete` on each."""
        return [self.complete(c) for c in clouds]


class IdentityCompleter(Completer):
    """Returns the observed cloud itself (the "no prediction" baseline)."""

    def complete(self, points: np.ndarray) -> np.ndarray:
        return validate_points(points, what="observed cloud").copy()
