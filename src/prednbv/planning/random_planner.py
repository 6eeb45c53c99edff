"""Random views: a reachable candidate of the paper's rings about the observed cloud, drawn uniformly."""

from __future__ import annotations

import time

import numpy as np

from prednbv.planning.base import Planner, PlannerState, ViewDecision, no_decision
from prednbv.planning.candidates import ring_candidates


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
        reachable = np.array([p is not None for p in paths])
        timings = {"path_planning": time.perf_counter() - t0}
        if not reachable.any():
            return no_decision(f"all {len(poses)} candidates unreachable", poses, timings=timings)
        k = int(self.rng.choice(np.flatnonzero(reachable)))
        costs = np.array([np.inf if p is None else p.length for p in paths])
        return ViewDecision(k, poses[k], 0.0, paths[k], poses, np.zeros(len(poses)), reachable, costs,
                            tuple(paths), None, "", timings)
