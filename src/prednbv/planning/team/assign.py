"""A team's views for one round: sequential greedy assignment, MAP-NBV's greedy over (agent, view) pairs (or
independent agents), each leg kept apart from the teammates' at every moment (module docstring of
:mod:`prednbv.planning.team.runner`)."""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.team.separation import breaches


class TeamViews(NamedTuple):
    """What each of A agents does this round."""

    decisions: list
    """A entries: the agent's :class:`~prednbv.planning.base.ViewDecision` where it flies, None where it stays
    (no view, or a leg that would break the separation)."""
    legs: list
    """A (W, 3) world-frame legs flown at once: the decision's path, or the agent's position where it stays."""
    waits: int
    """Agents that stay because their leg would break the separation."""
    reasons: list
    """Why each agent without a view has none, in the order they decided."""

    @property
    def flying(self) -> list[tuple[int, ViewDecision]]:
        """(agent, decision) of every agent that flies, in agent order."""
        return [(agent, d) for agent, d in enumerate(self.decisions) if d is not None]


def assign_views(planner: Planner, state: PlannerState, poses: np.ndarray, separation: float,
                 selection: str = "rate", effort: float = 1.0, hold: float = 0.0) -> TeamViews:
    """Each agent's view for one round from its (A, 4, 4) T_world_sensor ``poses`` on the shared ``state``, in
    the order :func:`next_agent` gives: with ``selection`` 'rate', 'joint' or 'greedy' each agent's state claims the
    views of the agents before it that fly (:attr:`PlannerState.claimed`; 'greedy' weighs ``effort``, 'rate' ranks
    by gain per metre); a leg that would
    come nearer than ``separation`` metres to a teammate's leg (those before it) or place (those after it) is not
    flown, nor is a view of an agent that :func:`holds`."""
    legs = [np.asarray(pose, np.float64)[None, :3, 3].copy() for pose in poses]
    decisions, reasons, waits = [None] * len(poses), [], 0
    waiting = list(range(len(poses)))
    while waiting:
        claimed = [d.pose for d in decisions if d is not None]
        states = {a: team_state(state, poses[a], a, claimed, selection, effort) for a in waiting}
        agent = next_agent(planner, states, selection)
        waiting.remove(agent)
        if holds(planner, states[agent], hold):
            reasons.append("its teammates' views claim what is left")
            continue
        decision = planner.select(states[agent])
        if decision.index is None:
            reasons.append(decision.reason or "no reachable candidate")
            continue
        trial = legs[:agent] + [np.asarray(decision.path.waypoints, np.float64)] + legs[agent + 1:]
        if breaches(trial, separation)[agent].any():
            waits += 1
            continue
        legs[agent], decisions[agent] = trial[agent], decision
    return TeamViews(decisions, legs, waits, reasons)


def holds(planner: Planner, state: PlannerState, hold: float) -> bool:
    """Whether the agent deciding in ``state`` stays: teammates' views are claimed and its best open view
    promises under ``hold`` of the best with nothing claimed (:meth:`~prednbv.planning.base.Planner.share_left`;
    ``EpisodeConfig.hold``, 0: never)."""
    return hold > 0 and len(state.claimed) > 0 and planner.share_left(state) < hold


def team_state(state: PlannerState, pose: np.ndarray, agent: int, claimed, selection: str,
               effort: float) -> PlannerState:
    """The shared ``state`` as ``agent`` at ``pose`` (4, 4) decides: the ``claimed`` views (a list or (C, 4, 4))
    unless ``selection='independent'``, the ``effort`` weight with ``selection='greedy'``, the gain per metre
    with ``selection='rate'``."""
    claimed = np.stack(claimed) if len(claimed) and selection != "independent" else np.zeros((0, 4, 4))
    return replace(state, pose=np.array(pose, np.float64), claimed=claimed, agent=int(agent),
                   effort=effort if selection == "greedy" else None, rate=selection == "rate")


def next_agent(planner: Planner, states: dict, selection: str) -> int:
    """Which of the agents still to decide (``states``: agent -> its :class:`PlannerState`) decides next: the
    lowest index, or with ``selection='greedy'`` the highest :meth:`~prednbv.planning.base.Planner.bid` (MAP-NBV's
    greedy over (agent, view) pairs; ties: the lowest index)."""
    if selection != "greedy":
        return min(states)
    return max(states, key=lambda agent: (planner.bid(states[agent]), -agent))
