"""Next-best-view planning, in the order data flows:

- :mod:`.mapping`: the occupancy map (OctoMap), ray casting through it, collision-free paths (OMPL RRT-Connect);
- :mod:`.views`: candidate views, scoring them against a prediction, choosing among them (:func:`plan_winners`);
- :mod:`.prednbv`: Pred-NBV, the paper's planner, the robust default (the paper's plus layers), the default handed
  its prediction (oracle: the true surface; observed: the observed cloud) and the tour over its prediction
  (:mod:`.prednbv.tour`);
- :mod:`.baselines`: frontier, basic_nbv, offline, random;
- :mod:`.episode`: the episode loop and the record it writes.

Every planner implements :class:`~prednbv.planning.base.Planner` and is registered by name in
:mod:`.registry` (:func:`make_planner`, :data:`PLANNERS`). Importing this package loads OctoMap and OMPL but
never torch.
"""

from __future__ import annotations

import prednbv.planning.baselines.basic_nbv  # noqa: F401
import prednbv.planning.baselines.frontier  # noqa: F401
import prednbv.planning.baselines.offline  # noqa: F401
import prednbv.planning.baselines.random_planner  # noqa: F401
import prednbv.planning.prednbv.oracle  # noqa: F401  oracle, observed
import prednbv.planning.prednbv.robust  # noqa: F401  prednbv, prednbv-paper
import prednbv.planning.prednbv.tour  # noqa: F401  prednbv-tour, oracle-tour, tour-noprediction
from prednbv.planning.registry import REGISTRY, PlannerInputs, PlannerSpec, make_planner, planner_spec, register_planner

SUITE_PLANNERS = ("prednbv", "prednbv-paper", "basic_nbv", "frontier", "oracle", "offline", "observed", "random")
"""The planners a suite compares unless told otherwise (the others are opt-in: ``--planners``)."""
_TABLE_ORDER = SUITE_PLANNERS + ("prednbv-tour", "tour-noprediction", "oracle-tour")
PLANNERS = tuple(sorted(REGISTRY, key=lambda n: _TABLE_ORDER.index(n) if n in _TABLE_ORDER else len(_TABLE_ORDER)))
"""Every registered planner by name, in the one order tables, help texts and defaults use (the paper's planner
and its baselines first)."""

__all__ = ["PLANNERS", "SUITE_PLANNERS", "REGISTRY", "PlannerInputs", "PlannerSpec", "make_planner", "planner_spec",
           "register_planner"]
