import numpy as np
import pytest

from prednbv.planning.base import eligible, plan_winners
from prednbv.planning.paths import Path


class ScriptedPaths:
    """A path planner whose reachable goals are given; records which goals it was asked to plan."""

    def __init__(self, reachable):
        self.reachable, self.asked = np.asarray(reachable), []

    def plan_many(self, start, goals, time_limit):
        out = []
        for goal in goals:
            k = int(goal[0])  # goal k lies at x = k
            self.asked.append(k)
            out.append(Path(np.stack([start, goal]), float(k + 1)) if self.reachable[k] else None)
        return out


def _goals(k):
    return np.stack([np.arange(k, dtype=float), np.zeros(k), np.zeros(k)], axis=1)


@pytest.mark.parametrize("rule,fraction", [("paper", 0.95), ("release", 0.90), ("paper", 1.0)])
def test_plan_winners_keeps_what_planning_every_goal_keeps(rule, fraction):
    rng = np.random.default_rng(0)
    for _ in range(50):
        k = 12
        gains = rng.integers(0, 100, k).astype(float)
        gains[rng.integers(k)] = gains.max()  # ties happen
        reachable, open_ = rng.random(k) < 0.6, rng.random(k) < 0.8
        scripted = ScriptedPaths(reachable)
        winners = plan_winners(scripted, np.zeros(3), _goals(k), gains, open_, rule, fraction)
        full = eligible(gains, reachable & open_, rule, fraction)
        assert np.array_equal(winners.keep, full)
        assert len(set(scripted.asked)) == len(scripted.asked)  # each goal planned once at most
        if full.any():
            assert winners.best == gains[reachable & open_].max()
            assert all(winners.paths[i] is not None for i in np.flatnonzero(full))
        elif not (reachable & open_).any():
            assert winners.best is None or rule == "release"


def test_plan_winners_plans_only_goals_that_can_win():
    gains = np.array([10.0, 99.0, 100.0, 50.0, 97.0])
    scripted = ScriptedPaths([True, True, False, True, True])  # the best (2) is unreachable
    winners = plan_winners(scripted, np.zeros(3), _goals(5), gains, np.ones(5, bool), "paper", 0.95)
    # first round: gains >= 95 -> 1, 2, 4; 2 fails, best becomes 99 -> threshold 94.05 -> 1, 4 (planned already)
    assert sorted(scripted.asked) == [1, 2, 4]
    assert winners.keep.tolist() == [False, True, False, False, True] and winners.best == 99.0
