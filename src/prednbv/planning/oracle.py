"""The oracle: Pred-NBV handed the true surface as its prediction (the upper bound of prediction-guided NBV)."""

from __future__ import annotations

import numpy as np

from prednbv.completion.base import Completer
from prednbv.planning.candidates import validate_prediction
from prednbv.planning.prednbv_planner import PredNBVOptions, PredNBVPlanner


class FixedCompleter(Completer):
    """Returns the same (S, 3) world-frame cloud whatever it is given."""

    def __init__(self, points: np.ndarray):
        self.points = validate_prediction(points, "oracle surface")

    def complete(self, points: np.ndarray) -> np.ndarray:
        return self.points


class OraclePlanner(PredNBVPlanner):
    """Pred-NBV whose prediction is ``surface`` (S, 3), samples of the true target surface, world frame."""

    def __init__(self, surface: np.ndarray, options: PredNBVOptions | None = None):
        super().__init__(FixedCompleter(surface), options, name="oracle")
