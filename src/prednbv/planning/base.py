"""The planner extension point: ``Planner.select(state) -> ViewDecision``.

Every planner (Pred-NBV, the frontier baseline, the oracle, random views, Pred-NBV on the observed cloud) sees
the same :class:`PlannerState` and answers with a :class:`ViewDecision`, so the episode loop and the comparison
are like for like.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from prednbv.observation import ObservedCloud
from prednbv.planning.occupancy import OccupancyMap
from prednbv.planning.paths import Path, PathPlanner

STAGES = ("capture", "map_update", "prediction", "scoring", "path_planning")

@dataclass
class PlannerState:
    """Everything a planner may know when it picks the next view.

    observed : the target cloud seen so far (voxel-filtered), world frame.
    occupancy : every capture so far, obstacles included.
    pose : (4, 4) T_world_sensor of the robot now (an optical frame).
    visited : (V, 3) positions of every capture so far, world frame, the current one last.
    step : number of views taken after the first (0 before the first decision).
    bounds : (2, 3) flight box [min, max], world frame; its lower z is the lowest altitude allowed.
    sensor : the robot's sensor (its camera model scores views).
    rng : this episode's planner generator (random choices, OMPL seeds).
    safety_radius : metres paths keep from occupied voxels and from target points.
    unknown_traversable : whether paths may cross voxels never observed.
    plan_time : seconds of path planning allowed for all candidates of one decision.
    inspection_box : (2, 3) [min, max] world-frame box the target lies in, as an inspection operator would draw
        it (the flight box is grown from it); within it, grown by the safety radius, paths fly observed-free space
        only, since an unseen part of the target can be anywhere there. None: unknown space is flown everywhere
        when ``unknown_traversable``.
    """

    observed: ObservedCloud
    occupancy: OccupancyMap
    pose: np.ndarray
    visited: np.ndarray
    step: int
    bounds: np.ndarray
    sensor: object
    rng: np.random.Generator
    safety_radius: float
    unknown_traversable: bool = True
    plan_time: float = 0.6
    inspection_box: np.ndarray | None = None

    @property
    def position(self) -> np.ndarray:
        """(3,) the robot's position, world frame."""
        return self.pose[:3, 3]

    def path_planner(self, points: np.ndarray) -> PathPlanner:
        """A :class:`PathPlanner` for this decision: occupied voxels plus (P, 3) target ``points`` as obstacles,
        observed-free space only inside the inspection box grown by the safety radius."""
        box = None
        if self.inspection_box is not None:
            box = np.asarray(self.inspection_box, dtype=np.float64) + [[-self.safety_radius], [self.safety_radius]]
        return PathPlanner(self.occupancy, points, self.bounds, self.safety_radius, self.unknown_traversable,
                           seed=int(self.rng.integers(2**31)), keep_free=self.position, known_only_box=box)


class ViewDecision(NamedTuple):
    """A planner's answer for one step.

    index : chosen candidate, or None when no candidate can be flown to (``reason`` says why).
    pose : (4, 4) T_world_sensor of the chosen view, or None.
    gain : the chosen view's information gain (planner-specific units), or None.
    path : the :class:`~prednbv.planning.paths.Path` to fly there, or None.
    candidates : (K, 4, 4) every candidate pose considered.
    gains : (K,) float information gain of each candidate.
    reachable : (K,) bool whether a collision-free path to each candidate was found (planners plan only the
        candidates that can win, :func:`plan_winners`: the others count as not reachable).
    costs : (K,) float path length (or straight distance) per candidate, inf where no path was found.
    paths : K paths (None where no path was found).
    prediction : (P, 3) the cloud the views were scored against (None for planners without one).
    reason : why ``index`` is None ('' otherwise).
    timings : seconds per stage spent in ``select`` ({'prediction', 'scoring', 'path_planning'}).
    diagnostics : planner-specific figures of the decision recorded per step (e.g. Pred-NBV's trust and the
        chosen view's predicted and frontier gains).
    """

    index: int | None
    pose: np.ndarray | None
    gain: float | None
    path: Path | None
    candidates: np.ndarray
    gains: np.ndarray
    reachable: np.ndarray
    costs: np.ndarray | None = None
    paths: tuple = ()
    prediction: np.ndarray | None = None
    reason: str = ""
    timings: dict = {}
    diagnostics: dict = {}

    @classmethod
    def none(cls, reason: str, candidates: np.ndarray, gains=None, prediction=None, timings=None) -> ViewDecision:
        """The one "no view" answer: no candidate can be flown to, and ``reason`` says why."""
        k = len(candidates)
        return cls(None, None, None, None, candidates, np.zeros(k) if gains is None else np.asarray(gains),
                   np.zeros(k, dtype=bool), np.full(k, np.inf), (None,) * k, prediction, reason, timings or {})


class Planner(ABC):
    """A next-best-view planner.

    ``reset(rng)`` starts an episode; ``select(state)`` returns the next view, or :meth:`ViewDecision.none` when
    the planner has nothing left to propose (the episode then stops with its reason); ``stop_reason`` is the stop
    rule the episode asks after every capture. ``name`` labels results.
    """

    name = "planner"

    def reset(self, rng: np.random.Generator) -> None:
        """Forget the last episode; ``rng`` is this episode's generator for the planner's own choices."""
        self.rng = rng

    @abstractmethod
    def select(self, state: PlannerState) -> ViewDecision:
        """The next view for ``state`` (:meth:`ViewDecision.none` when there is none to fly to)."""

    def stop_reason(self, state: PlannerState, before: int, ratio: float) -> str:
        """Why the episode should stop after the capture just taken ('' to go on); ``before``: points seen
        before it. The paper's rule: points seen before / after >= ``ratio``."""
        after = len(state.observed)
        if after > 0 and before / after >= ratio:
            return f"converged: points seen before/after = {before}/{after} >= {ratio}"
        return ""

    def candidates(self, state: PlannerState) -> np.ndarray:
        """(K, 4, 4) candidate poses for ``state`` (the Gymnasium action space): paper rings about the
        observed cloud unless a planner knows better."""
        from prednbv.planning.candidates import ring_candidates

        return ring_candidates(state.observed.points, bounds=state.bounds).poses

    @staticmethod
    def choose(poses: np.ndarray, gains: np.ndarray, paths, keep: np.ndarray, reason: str, *, costs=None,
               prediction=None, timings=None) -> ViewDecision:
        """The common ending of a decision: the cheapest of the ``keep`` views.

        poses : (K, 4, 4) candidates. gains : (K,) their gains. paths : K paths, None where none was found.
        keep : (K,) bool the views allowed to win (only reachable ones count).
        reason : why there is no view, should none be kept.
        costs : (K,) cost per candidate (default: path length); unreachable ones cost inf.
        """
        reachable = np.array([p is not None for p in paths], dtype=bool)
        lengths = np.array([np.inf if p is None else p.length for p in paths])
        costs = np.where(reachable, lengths if costs is None else np.asarray(costs, np.float64), np.inf)
        keep = np.asarray(keep, dtype=bool) & reachable
        if not keep.any():
            return ViewDecision.none(reason, poses, gains, prediction, timings)
        k = int(np.flatnonzero(keep)[np.argmin(costs[keep])])
        return ViewDecision(k, poses[k], float(gains[k]), paths[k], poses, np.asarray(gains, np.float64), reachable,
                            costs, tuple(paths), prediction, "", timings or {})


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
