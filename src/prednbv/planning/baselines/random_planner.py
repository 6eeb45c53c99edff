"""Random views: a reachable candidate of the paper's rings about the observed cloud, drawn uniformly."""

from __future__ import annotations

import time

import numpy as np

from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.registry import PlannerInputs, register_planner
from prednbv.planning.views.candidates import ring_candidates


class RandomPlanner(Planner):
    """Pick uniformly among the reachable candidates on rings about the observed cloud (gain is not used)."""

    name = "random"

    def __init__(self, heights: str = "paper"):
        ring_candidates(np.eye(3), heights)  # validates ``heights``
        self.heights = heights
        self.rng = np.random.default_rng(0)

    def candidates(self, state: PlannerState) -> np.ndarray:
        return ring_candidates(state.observed.points, self.heights, bounds=state.bounds).poses

    def select(self, state: PlannerState) -> ViewDecision:
        t0 = time.perf_counter()
        poses = self.candidates(state)
        paths = state.path_planner(state.observed.points).plan_many(state.position, poses[:, :3, 3],
                                                                     state.plan_time)
        reachable = np.flatnonzero([p is not None for p in paths])
        keep = np.zeros(len(poses), dtype=bool)
        if len(reachable):
            keep[self.rng.choice(reachable)] = True
        return self.choose(poses, np.zeros(len(poses)), paths, keep, f"all {len(poses)} candidates unreachable",
                           timings={"path_planning": time.perf_counter() - t0})


@register_planner("random", summary="a reachable ring view drawn uniformly")
def _random(inputs: PlannerInputs) -> RandomPlanner:
    return RandomPlanner()
