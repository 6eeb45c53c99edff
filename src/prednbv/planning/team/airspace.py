"""Where a team's agents are in time, for the asynchronous schedule: each agent either flies a leg begun at a
known moment or holds its place; a new leg is cleared only if it keeps the separation from every teammate's
motion at every moment from now on (:func:`~prednbv.planning.team.separation.track_gap`, exact)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.planning.base import ViewDecision
from prednbv.planning.team.separation import Track, hover, track, track_gap


class Flight(NamedTuple):
    """A leg in the air: the decision it flies and its motion from the moment it began."""

    decision: ViewDecision
    motion: Track

    @property
    def end(self) -> float:
        """When it lands (the clock, metres)."""
        return float(self.motion.times[-1])


class Airspace:
    """Each of A agents' flight (None: it holds its place at ``positions[agent]``)."""

    def __init__(self, positions: np.ndarray):
        self.positions = np.asarray(positions, np.float64).reshape(-1, 3).copy()
        self.flights: list[Flight | None] = [None] * len(self.positions)
        self.flown: list[list[Track]] = [[hover(p)] for p in self.positions]  # every leg begun, in order

    def motion(self, agent: int) -> Track:
        """What ``agent`` does from now on: its flight (then holding its target), or holding its place."""
        flight = self.flights[agent]
        return hover(self.positions[agent]) if flight is None else flight.motion

    def clear(self, agent: int, waypoints: np.ndarray, now: float, separation: float) -> bool:
        """Whether ``agent`` flying ``waypoints`` from ``now`` keeps ``separation`` metres from every teammate at
        every moment (each teammate flying its leg, then holding its target; or holding its place)."""
        leg = track(waypoints, now)
        return all(track_gap(leg, self.motion(other), now) >= separation
                   for other in range(len(self.flights)) if other != agent)

    def fly(self, agent: int, decision: ViewDecision, now: float) -> None:
        self.flights[agent] = Flight(decision, track(decision.path.waypoints, now))
        self.flown[agent].append(self.flights[agent].motion)

    def tracks(self) -> list[Track]:
        """Each agent's whole motion so far: every leg it began (one still in the air included), holding its
        place between them."""
        return [Track(np.maximum.accumulate(np.concatenate([t.times for t in legs])),  # rounding: a leg begins
                      np.concatenate([t.positions for t in legs])) for legs in self.flown]  # when the last ended

    def land(self, agent: int) -> Flight:
        """``agent``'s flight, ended: it holds its target from now on."""
        flight, self.flights[agent] = self.flights[agent], None
        self.positions[agent] = flight.motion.positions[-1]
        return flight

    def next_landing(self) -> int | None:
        """The agent whose flight ends first (the lowest index among equal ends); None when nobody flies."""
        ends = [(f.end, agent) for agent, f in enumerate(self.flights) if f is not None]
        return min(ends)[1] if ends else None

    def claimed(self, agent: int) -> np.ndarray:
        """(C, 4, 4) the target poses of ``agent``'s teammates in flight, in agent order."""
        poses = [f.decision.pose for other, f in enumerate(self.flights) if f is not None and other != agent]
        return np.stack(poses) if poses else np.zeros((0, 4, 4))


def count_track_breaches(tracks: list[Track], separation: float, until: float = np.inf) -> int:
    """Pairs of agents (each pair once) whose ``tracks`` come nearer than ``separation`` at some moment up to
    ``until``."""
    return sum(track_gap(tracks[i], tracks[j], until=until) < separation
               for i, j in zip(*np.triu_indices(len(tracks), 1), strict=True))
