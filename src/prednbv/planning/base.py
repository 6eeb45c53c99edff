"""The planner extension point: ``Planner.select(state) -> ViewDecision``.

Every planner (Pred-NBV, the frontier baseline, the oracle, random views, Pred-NBV on the observed cloud) sees
the same :class:`PlannerState` and answers with a :class:`ViewDecision`, so the episode loop and the comparison
are like for like.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from prednbv.observation import ObservedCloud
from prednbv.planning.mapping.occupancy import OccupancyMap
from prednbv.planning.mapping.paths import Path, PathPlanner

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
    claimed : (C, 4, 4) T_world_sensor views teammates took this round before this agent decides (a team's joint
        selection, :mod:`prednbv.planning.team`): what they will see is no longer a target of this decision, so
        each planner leaves it out of its targets (predicted points, frontier voxels, unknown voxels). Empty for
        a single agent and for independent agents.
    agent : this agent's index in its team (0: the first, or a single agent).
    effort : in a team's joint greedy (``selection='greedy'``), the weight of control effort: a planner that
        scores its views (the Pred-NBV family) takes the view of the most gain share (of its best gain with
        nothing claimed) less ``effort`` × its straight distance over the farthest candidate's (MAP-NBV's gain and
        effort); None (a single agent, any other selection): the planner's own rule.
    captures_judged : captures the next stop judgement covers (1; a team's with ``team_judge='counted'``: the
        captures of the round or of the ``agents`` events it judges), so a quiet run counts captures.
    rate : in a team's ``selection='rate'``, a decision with claims ranks its views by gain per metre (the
        Pred-NBV family: the gain left over the straight distance plus the revisit radius, keeping τ of the best
        rate); False (a single agent, any other selection): the planner's own rule.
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
    claimed: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 4)))
    agent: int = 0
    effort: float | None = None
    rate: bool = False
    captures_judged: int = 1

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
    path : the :class:`~prednbv.planning.mapping.paths.Path` to fly there, or None.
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

    def bid(self, state: PlannerState) -> float:
        """What the best view of ``state``'s agent is worth in a team's joint greedy (``state.effort`` set): the
        agent of the highest bid takes its view first. Without side effects; a planner that does not score its
        views bids 0 (its agents go in order)."""
        return 0.0

    def share_left(self, state: PlannerState) -> float:
        """What the best open view of ``state``'s agent still promises after the teammates' claims, as a share of
        the best view's gain with nothing claimed (a team's ``hold``). Without side effects; a planner that does
        not score its views says 1 (its agents always fly)."""
        return 1.0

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
        from prednbv.planning.views.candidates import ring_candidates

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
