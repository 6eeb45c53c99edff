"""A team episode: N agents on one shared observed cloud, occupancy map and prediction.

Two schedules (``EpisodeConfig.schedule``):

- ``'events'`` (asynchronous, event-driven; the default): an agent plans as soon as its leg ends, on the map
  holding every capture made so far; agents without a leg (at the start, or waiting) plan, in agent order, whenever
  a capture lands (:meth:`TeamRunner.event`). The clock is the moment of each capture: the team flies at one
  constant speed, and the time the team reaches a coverage is the clock of the capture that reaches it;
- ``'rounds'`` (synchronous): each round every agent in turn (agent 0 first) asks the one planner for a view from
  its own pose, the round's legs are flown at once, the next round waits for the longest (:meth:`TeamRunner.round`).

Selection:

- ``selection='joint'``: the views of the agents before it this round (with events: the targets of its teammates
  in flight) are ``claimed`` in the agent's :class:`~prednbv.planning.base.PlannerState`, and every planner leaves
  out of its targets what they will see (Pred-NBV's predicted points, the frontier voxels of ``frontier`` and of
  Pred-NBV's map gain, ``basic_nbv``'s unknown voxels near the target), so an agent does not fly to what a
  teammate will see;
- ``selection='rate'`` (the default): claims as with 'joint', and a decision with claims ranks its views by the
  gain left per metre, the straight distance to the view plus the revisit radius, keeping τ of the best rate
  (:attr:`~prednbv.planning.base.PlannerState.rate`; the Pred-NBV family; the baselines decide as with 'joint');
- ``selection='greedy'`` (MAP-NBV's joint gain and control effort, a greedy over (agent, view) pairs): claims as
  with 'joint', but the agents still to decide (a round's, or with events those without a leg) go in the order
  of their bids, the agent whose best view is worth most first, and the Pred-NBV family takes the view of the
  most gain share (of the best gain with nothing claimed) less ``effort`` × its straight distance over the
  farthest candidate's (:attr:`~prednbv.planning.base.PlannerState.effort`); planners that do not score views
  bid 0 and keep their rule (their greedy team is a joint one);
- ``selection='independent'``: each agent runs the single-agent planner on the shared map, nothing claimed.

With ``hold`` > 0, an agent with teammates' views claimed whose best open view promises under that share of the
best with nothing claimed (:meth:`~prednbv.planning.base.Planner.share_left`) does not fly: with events it waits
for the next capture, with rounds it stays the round.

The planners that score targets honour claims: the Pred-NBV family (``prednbv``, ``prednbv-paper``, ``oracle``,
``observed``: their scores, and the default's map gain), ``frontier`` and ``basic_nbv`` (with its default
``region='target'``; with ``region='all'`` claims are not removed). The others (``random``, ``offline``, the tours)
pick the same views with and without claims: their joint team is an independent one.

Safety between agents (:mod:`prednbv.planning.team.separation`, exact): with rounds, an agent's leg is checked
against the legs its teammates before it took and the places where the others are now; with events, against
every teammate's motion from now on (its leg in flight, then its target; or its place). A leg that would come
nearer than ``separation`` to any of them is not flown: the agent waits (counted in ``waits``; with rounds the
round out, with events until the next capture lands) and claims nothing. Flown legs are checked again (rounds: every
pair of a round's legs; events: every pair of agents' whole motion over the episode); a breach would be counted in
``separation_violations`` like a collision (the rule keeps it at 0). An agent without a view also waits; a round
in which no agent moves (with events: no agent in flight after every one has planned) ends the episode.

The shared map takes every capture, in the order they land (a round's in agent order). The stop rule judges a
round (points seen before it / after it), with events every ``agents`` captures (``team_judge='capture'``: every
capture, as a single agent's: a quiet run counts captures, not rounds, and the team stops once the rule held at
every agent's latest capture, so that no agent stops a teammate still flying to what it has not seen;
``'counted'``: as per round, a quiet judgement counting the captures it judged in the quiet run);
``max_steps`` counts rounds, with events views (``agents`` × ``max_steps`` in all). With events a leg still in
the air when the episode stops is not counted (the record holds the captures taken), unless ``land_legs``: then
the legs in the air when the stop rule fires land and their captures are taken. The planner's per-episode
layers learn from every decision (Pred-NBV's trust judges an agent's last promise at its next decision). A team of
one is the single-agent episode.
"""

from __future__ import annotations

import numpy as np

from prednbv.errors import ConfigError, PlanningError
from prednbv.planning.base import Planner, PlannerState, ViewDecision
from prednbv.planning.episode.config import EpisodeConfig
from prednbv.planning.episode.loop import EpisodeRunner, decision_to
from prednbv.planning.episode.record import EpisodeRecord, StepRecord
from prednbv.planning.mapping.paths import path_length
from prednbv.planning.team.airspace import Airspace, count_track_breaches
from prednbv.planning.team.assign import assign_views, holds, next_agent, team_state
from prednbv.planning.team.separation import count_breaches


class TeamRunner(EpisodeRunner):
    """The team episode one round or one event at a time: ``reset()`` takes every agent's start view, ``round()``
    plays one round, ``event()`` plans for every agent without a leg and lands the next leg; ``poses`` (A, 4, 4)
    and ``distances`` (A,) are each agent's now (with events: at its last capture), ``clock`` the clock (metres).
    Each of ``observers`` is called ``observer(runner, frame, decision)`` after every capture (``decision`` None
    for a start view)."""

    def __init__(self, scene, planner, sensor, config: EpisodeConfig | None = None, pose_error=None,
                 observers=()):
        super().__init__(scene, planner, sensor, config, pose_error)
        self.observers = tuple(observers)

    def _start_views(self, first: np.ndarray) -> None:
        c = self.config
        self.poses = self._team_starts(first)
        self.distances, self.clock, self.rounds = np.zeros(c.agents), 0.0, 0
        self.record_.agents = c.agents
        for agent, start in enumerate(self.poses):
            self._take(agent, start, np.stack([start[:3, 3]] * 2), None)
        self._totals()
        self.airspace, self.asked = Airspace(self.poses[:, :3, 3]), np.zeros(c.agents, dtype=bool)
        self._judged, self._unjudged, self._quiet = len(self.state.observed), 0, np.zeros(c.agents, dtype=bool)

    def _take(self, agent: int, pose: np.ndarray, waypoints: np.ndarray, decision: ViewDecision | None) -> StepRecord:
        """Agent ``agent`` flies ``waypoints`` and captures at ``pose``; the step is recorded as its view at the
        round clock and the observers hear of it."""
        timings = {} if decision is None else dict(decision.timings)
        record = self._capture_and_record(pose, waypoints, decision, timings, judge=False)
        record.agent, record.time = agent, self.clock
        self.poses[agent] = pose
        self.distances[agent] += record.path_length
        for observer in self.observers:
            if decision is None and agent == 0 and hasattr(observer, "start"):
                observer.start(self)
            observer(self, self.frame, decision)
        return record

    def _team_starts(self, first: np.ndarray) -> np.ndarray:
        """(A, 4, 4) the configured starts, or the single agent's start and the others beside it on the start ring
        (``team_start``: spread evenly in azimuth, or 2 × separation apart); PlanningError if two are nearer than
        the separation."""
        c = self.config
        if c.start_poses is not None:
            poses = np.asarray(c.start_poses, np.float64)
        else:
            offset = first[:3, 3] - self.scene.target_center
            azimuth = np.arctan2(offset[1], offset[0])
            step = 2 * np.pi / c.agents if c.team_start == "spread" else 2 * c.separation / np.hypot(*offset[:2])
            poses = np.stack([first] + [self._ring_start(azimuth + step * i) for i in range(1, c.agents)])
        gaps = np.linalg.norm(poses[:, None, :3, 3] - poses[None, :, :3, 3], axis=-1)
        if (gaps[np.triu_indices(len(poses), 1)] < c.separation).any():
            raise PlanningError(f"two of the {c.agents} start poses are nearer than the separation "
                                f"({c.separation:.2f} m); spread start_poses or lower separation")
        return poses

    # ----------------------------------------------------------------- a round
    def round(self, planner: Planner | None = None) -> list[StepRecord]:
        """Every agent's view, leg and capture of one round (module docstring); [] when no agent moves.
        ``planner``: who picks the round's views (None: the episode's planner)."""
        c = self.config
        before = len(self.state.observed)
        views = assign_views(planner or self.planner, self.state, self.poses, c.separation, c.selection, c.effort,
                             c.hold)
        self.record_.waits += views.waits
        plans = views.flying
        if not plans:
            waited = self.record_.waits
            self._stop(views.reasons[0] if views.reasons else
                       f"every agent's leg would break the separation ({waited} waits)")
            return []
        self.rounds += 1
        self.clock += max(path_length(d.path.waypoints) for _, d in plans)
        self.record_.separation_violations += count_breaches(views.legs, c.separation)
        records = [self._take(agent, d.pose, d.path.waypoints, d) for agent, d in plans]
        self._decision = plans[-1][1]
        self._totals()
        self.state.captures_judged = len(plans) if c.team_judge == "counted" else 1
        reason = self.session.judge(before)
        if reason:
            self._stop(reason)
        elif self.rounds >= c.max_steps:
            self._stop(f"max_steps ({c.max_steps} rounds) reached")
        return records

    # ----------------------------------------------------------------- an event
    def event(self, planner: Planner | None = None) -> StepRecord | None:
        """Every agent without a leg that has not planned since the last capture plans now (:meth:`deciding`),
        then the leg that ends first lands and its capture is taken (module docstring); None when nobody is in the
        air. ``planner``: who picks the views (None: the episode's planner)."""
        self._plan_idle(planner or self.planner)
        agent = self.airspace.next_landing()
        if agent is None:
            self._stop(self._idle_reason or f"every agent's leg would break the separation ({self.record_.waits} "
                       "waits)")
            return None
        flight = self.airspace.land(agent)
        self.clock = flight.end
        d = flight.decision
        record = self._take(agent, d.pose, d.path.waypoints, d)
        self.asked[:] = False
        self._totals()
        self._judge_events(agent)
        return record

    def deciding(self) -> np.ndarray:
        """(A,) bool the agents that plan at the next event: without a leg and not asked since the last capture
        (with rounds: every agent)."""
        if self.config.schedule == "rounds":
            return np.ones(self.config.agents, dtype=bool)
        return ~self.asked & np.array([f is None for f in self.airspace.flights])

    def _plan_idle(self, planner: Planner) -> None:
        """Each agent :meth:`deciding` asks ``planner`` for a view from its pose, its teammates' targets in flight
        claimed (joint, greedy; greedy: in the order of the bids); it flies if the leg keeps the separation."""
        c = self.config
        self._idle_reason = ""
        idle = np.flatnonzero(self.deciding()).tolist()
        while idle:
            states = {a: team_state(self.state, self.poses[a], a, self.airspace.claimed(a), c.selection, c.effort)
                      for a in idle}
            agent = next_agent(planner, states, c.selection)
            idle.remove(agent)
            self.asked[agent] = True
            if holds(planner, states[agent], c.hold):
                continue  # until the next capture
            decision = planner.select(states[agent])
            if decision.index is None:
                self._idle_reason = self._idle_reason or decision.reason or "no reachable candidate"
            elif self.airspace.clear(agent, decision.path.waypoints, self.clock, c.separation):
                self.airspace.fly(agent, decision, self.clock)
                self._decision = decision
            else:
                self.record_.waits += 1

    def _judge_events(self, agent: int) -> None:
        """The stop rule on every ``agents`` captures since the last judgement (``team_judge='capture'``: on the
        capture ``agent`` just took; the team stops once the rule held at every agent's latest capture), and the
        view budget."""
        c = self.config
        self._unjudged += 1
        if self._unjudged == (1 if c.team_judge == "capture" else c.agents):
            self.state.captures_judged = c.agents if c.team_judge == "counted" else 1
            reason, self._judged, self._unjudged = self.session.judge(self._judged), len(self.state.observed), 0
            self._quiet[agent] = bool(reason)
            if reason and (c.team_judge != "capture" or self._quiet.all()):
                self._stop(reason + ("" if c.team_judge != "capture" else ", at every agent's latest capture"))
                return self._land_legs() if c.land_legs else None
        if len(self.record_.steps) - c.agents >= c.agents * c.max_steps:
            self._stop(f"max_steps ({c.max_steps} views per agent, {c.agents * c.max_steps} in all) reached")

    def _land_legs(self) -> None:
        """Every leg still in the air lands, in the order they end, and its capture is taken (``land_legs``)."""
        while (agent := self.airspace.next_landing()) is not None:
            flight = self.airspace.land(agent)
            self.clock = flight.end
            self._take(agent, flight.decision.pose, flight.decision.path.waypoints, flight.decision)
            self._totals()

    def step_to(self, indices) -> list[StepRecord]:
        """Agent a flies to ``candidates()[indices[a]]`` (the Gymnasium team's action), the separation kept as
        in a planned step; unreachable candidates leave their agents where they are. With rounds one round (every
        agent's index counts); with events one event: the agents :meth:`deciding` fly (the others' indices are
        not used) and the next leg lands ([] when nobody is in the air)."""
        poses = self.candidates()
        indices = np.asarray(indices).reshape(-1)
        if len(indices) != self.config.agents or not np.all((indices >= 0) & (indices < len(poses))):
            raise ConfigError(f"need one candidate index in [0, {len(poses)}) per agent ({self.config.agents}), "
                              f"got {indices.tolist()}")
        chosen = ChosenViews(self.planner, indices.astype(int))
        if self.config.schedule == "rounds":
            return self.round(chosen)
        record = self.event(chosen)
        return [] if record is None else [record]

    def record(self) -> EpisodeRecord:
        """The record so far; with events its ``separation_violations`` are counted again over every pair of
        agents' whole motion until now (:meth:`~prednbv.planning.team.airspace.Airspace.tracks`: legs still in
        the air included, which the record's steps leave out)."""
        record, c = super().record(), self.config
        if c.schedule == "events":
            record.separation_violations = count_track_breaches(self.airspace.tracks(), c.separation, self.clock)
        return record

    def _totals(self) -> None:
        r = self.record_
        r.agent_distances, r.makespan = self.distances.tolist(), float(self.distances.max())


class ChosenViews(Planner):
    """The views someone else chose, one candidate index per agent (``state.agent``) among ``planner``'s
    candidates, each flown along a planned path."""

    def __init__(self, planner: Planner, indices: np.ndarray):
        self.planner, self.indices, self.name = planner, indices, planner.name

    def candidates(self, state: PlannerState) -> np.ndarray:
        return self.planner.candidates(state)

    def select(self, state: PlannerState) -> ViewDecision:
        return decision_to(state, self.candidates(state), int(self.indices[state.agent]))


def run_team_episode(scene, planner, sensor, config: EpisodeConfig, pose_error=None, observers=()) -> EpisodeRecord:
    """Run a team episode (module docstring); arguments as :func:`~prednbv.planning.episode.run_episode`'s, each
    observer called after every capture."""
    runner = TeamRunner(scene, planner, sensor, config, pose_error, observers)
    runner.reset()
    if runner.config.max_steps == 0:
        runner._stop("max_steps (0) reached")
    play = runner.event if runner.config.schedule == "events" else runner.round
    while not runner.done:
        play()
    return runner.record()
