"""Which views can win a decision, and paths only to those: the threshold rule (:func:`eligible`) and
:func:`plan_winners`, which plans the fewest paths that still find the cheapest eligible view."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.planning.mapping.paths import Path, PathPlanner


def eligible(gains: np.ndarray, considered: np.ndarray, rule: str, fraction: float) -> np.ndarray:
    """(K,) bool views among the ``considered`` ones that keep enough of their best gain: ``gains >= fraction ·
    best`` (rule 'paper') or ``gains > fraction · (best + 1)`` (rule 'release', the authors' code)."""
    if not considered.any():
        return considered
    best = gains[considered].max()
    keep = gains >= fraction * best if rule == "paper" else gains > fraction * (best + 1)
    return keep & considered


class Winners(NamedTuple):
    """What :func:`plan_winners` found.

    paths : K paths, None where unreachable or not planned (a candidate that cannot win is not planned).
    keep : (K,) bool the reachable open candidates with enough of the best reachable gain that were planned (the
        cheapest of them is the cheapest of all such candidates).
    best : the best gain among the open candidates not found unreachable (when ``keep`` is not empty, the best
        reachable gain), or None when every open candidate is unreachable.
    """

    paths: list
    keep: np.ndarray
    best: float | None


def plan_winners(path_planner: PathPlanner, start: np.ndarray, goals: np.ndarray, gains: np.ndarray,
                 open_: np.ndarray, rule: str = "paper", fraction: float = 1.0, time_limit: float = 0.6,
                 costs: np.ndarray | None = None) -> Winners:
    """Paths only to the candidates that can win "the cheapest of the reachable ``open_`` goals with enough of
    the best reachable gain" (:func:`eligible`; cost: path length, or the given (K,) ``costs``), and the same winner
    as planning every goal, for a fraction of the planning.

    Rounds plan the eligible goals not planned yet, with the best lowered while the best ones turn out
    unreachable; straight segments are checked at once. RRT-Connect runs only where its answer matters: for a
    blocked goal above every other possible gain (it decides the best), and, once the eligible set is settled, for
    blocked goals in order of their straight-line distance (a lower bound of their path) while that bound is below
    the cheapest path found. Each run keeps the seed it would have had if every blocked goal were planned in
    round order, so skipping runs never changes the others. ``fraction`` 1 keeps only the ties of the best gain.
    """
    lazy = _LazyPaths(path_planner, start, goals, time_limit)
    while True:
        pending = lazy.pending
        settled = open_ & (lazy.found | ~lazy.planned) & ~pending
        top = gains[settled].max() if settled.any() else -np.inf
        if (pending & (gains > top)).any():  # a blocked goal may be the best: its answer decides the eligible set
            lazy.run(int(np.flatnonzero(pending)[np.argmax(gains[pending])]))
            continue
        possible = settled | pending
        keep = eligible(gains, possible, rule, fraction)
        todo = keep & ~lazy.planned
        if not todo.any():
            break
        lazy.plan(todo)
    lazy.run_while_cheaper(keep, costs)
    return Winners(lazy.paths, keep & lazy.found, float(gains[possible].max()) if possible.any() else None)


class _LazyPaths:
    """Paths to goals, planned when asked: straight segments at once, RRT-Connect runs reserved in round order and
    run only when :func:`plan_winners` needs their answer (each with its reserved seed)."""

    def __init__(self, path_planner: PathPlanner, start: np.ndarray, goals: np.ndarray, time_limit: float):
        self.planner, self.start, self.goals, self.time_limit = path_planner, start, np.asarray(goals), time_limit
        self.paths: list = [None] * len(goals)
        self.planned = np.zeros(len(goals), dtype=bool)
        self.calls = np.zeros(len(goals), dtype=np.int64)  # the reserved RRT run of a blocked goal; 0: none due

    @property
    def found(self) -> np.ndarray:
        return np.array([p is not None for p in self.paths], dtype=bool)

    @property
    def pending(self) -> np.ndarray:
        return self.calls > 0

    def plan(self, todo: np.ndarray) -> None:
        """Straight paths to the ``todo`` goals; RRT runs reserved for the blocked ones."""
        straight, blocked = self.planner.straight_paths(self.start, self.goals[todo])
        for i, path in zip(np.flatnonzero(todo), straight, strict=True):
            self.paths[i] = path
        self.calls[np.flatnonzero(todo)[blocked]] = self.planner.reserve_rrt(int(blocked.sum()))
        self.planned |= todo

    def run(self, i: int) -> Path | None:
        self.paths[i] = self.planner.rrt_connect(self.start, self.goals[i], int(self.calls[i]), self.time_limit)
        self.calls[i] = 0
        return self.paths[i]

    def run_while_cheaper(self, keep: np.ndarray, costs: np.ndarray | None) -> None:
        """Run the pending ``keep`` goals in order of their lower bound (the straight-line distance, or the given
        fixed ``costs``) while it beats the cheapest kept path found (ties: the lower index, as ``choose``)."""
        bounds = np.linalg.norm(self.goals - self.start, axis=1) if costs is None else np.asarray(costs, np.float64)

        def cost(i: int) -> tuple[float, int]:
            return (self.paths[i].length if costs is None else bounds[i], i)

        cheapest = min((cost(i) for i in np.flatnonzero(keep & self.found)), default=(np.inf, len(self.goals)))
        for i in sorted(np.flatnonzero(keep & self.pending).tolist(), key=lambda i: (bounds[i], i)):
            if (bounds[i], i) > cheapest:
                break
            if self.run(i) is not None:
                cheapest = min(cheapest, cost(i))
