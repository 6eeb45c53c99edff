"""Pred-NBV: the paper's planner (:class:`PaperPredNBV`, options :class:`PaperOptions`) and the robust default
(:class:`PredNBVPlanner`, options :class:`PredNBVOptions`: the paper's plus one options object per layer)."""

from prednbv.planning.prednbv.options import (
    ConsensusOptions,
    MapGainOptions,
    PaperOptions,
    PredNBVOptions,
    QuietOptions,
    TrustOptions,
)
from prednbv.planning.prednbv.paper import PaperPredNBV
from prednbv.planning.prednbv.robust import PredNBVPlanner

__all__ = ["ConsensusOptions", "MapGainOptions", "PaperOptions", "PredNBVOptions", "QuietOptions", "TrustOptions",
           "PaperPredNBV", "PredNBVPlanner"]
