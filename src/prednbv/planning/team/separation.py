"""Safety between agents: every agent flies its legs at one constant speed, holding its last waypoint once it has
arrived; a pair of agents breaks the separation when, at any moment, their centres come nearer than the separation
radius.

Time is measured in metres flown (unit speed). An agent's motion is piecewise linear in time (a :class:`Track`:
its knots, the times it passes its waypoints), so the distance between two agents is exact: between consecutive
knots of either track both move along straight lines at constant velocity and the closest approach of the pair is
the minimum of a quadratic, solved in closed form on every such interval.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Track(NamedTuple):
    """An agent's motion: at ``times[i]`` it is at ``positions[i]``, in between on the straight line at unit speed;
    before the first knot and after the last it holds there."""

    times: np.ndarray
    """(W,) increasing (non-decreasing where waypoints repeat) knot times, metres flown."""
    positions: np.ndarray
    """(W, 3) world-frame positions at the knots."""


def track(waypoints: np.ndarray, start: float = 0.0) -> Track:
    """The :class:`Track` of flying the (W, 3) ``waypoints`` at unit speed from time ``start``."""
    waypoints = np.asarray(waypoints, np.float64).reshape(-1, 3)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])
    return Track(start + arc, waypoints)


def hover(position: np.ndarray) -> Track:
    """The :class:`Track` of an agent holding ``position`` (3,) at every moment."""
    return Track(np.zeros(1), np.array(position, np.float64).reshape(1, 3))  # a copy: the place may move on


def position_at(motion: Track, times: np.ndarray) -> np.ndarray:
    """(T, 3) where an agent moving along ``motion`` is at each of (T,) ``times``."""
    return np.stack([np.interp(times, motion.times, motion.positions[:, axis]) for axis in range(3)], axis=1)


def track_gap(a: Track, b: Track, since: float = 0.0, until: float = np.inf) -> float:
    """The exact smallest distance (metres) between two agents moving along ``a`` and ``b`` from time ``since``
    to ``until`` (each holds its last knot forever, so the gap after both last knots stays the last one)."""
    knots = np.concatenate([a.times, b.times, [since], [until] if np.isfinite(until) else []])
    knots = np.unique(knots[(knots >= since) & (knots <= until)])
    gap = position_at(a, knots) - position_at(b, knots)  # (T, 3): linear in time between consecutive knots
    start, change = gap[:-1], np.diff(gap, axis=0)
    squared = np.einsum("ij,ij->i", change, change)
    along = np.clip(-np.einsum("ij,ij->i", start, change) / np.where(squared > 0, squared, 1.0), 0.0, 1.0)
    nearest = np.linalg.norm(start + along[:, None] * change, axis=1)
    return float(min(np.linalg.norm(gap[-1]), nearest.min(initial=np.inf)))


def closest_approach(legs: list[np.ndarray]) -> np.ndarray:
    """(A, A) the exact smallest distance (metres) between each pair of agents flying their ``legs`` (A legs,
    each (W, 3) waypoints, world frame) at once from time 0; the diagonal is inf."""
    tracks = [track(leg) for leg in legs]
    gaps = np.full((len(legs), len(legs)), np.inf)
    for i, j in zip(*np.triu_indices(len(legs), 1), strict=True):
        gaps[i, j] = gaps[j, i] = track_gap(tracks[i], tracks[j])
    return gaps


def breaches(legs: list[np.ndarray], separation: float) -> np.ndarray:
    """(A, A) bool the pairs of agents whose simultaneous ``legs`` come nearer than ``separation`` metres
    (:func:`closest_approach`); symmetric, False on the diagonal."""
    return closest_approach(legs) < separation


def count_breaches(legs: list[np.ndarray], separation: float) -> int:
    """Pairs of agents (each pair once) whose simultaneous ``legs`` break the separation."""
    return int(np.triu(breaches(legs, separation), 1).sum())
