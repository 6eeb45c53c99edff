import numpy as np
import pytest

from prednbv.planning.base import Planner
from prednbv.planning.mapping.paths import Path
from prednbv.planning.views.selection import eligible, plan_winners


class ScriptedPaths:
    """A path planner whose goals are given: reachable or not, by a straight segment or only round an obstacle
    (then the path length depends on the RRT call's seed, as RRT-Connect's does); records the RRT runs."""

    def __init__(self, reachable, straight=None, detour=None):
        k = len(reachable)
        self.reachable = np.asarray(reachable)
        self.straight = np.ones(k, bool) if straight is None else np.asarray(straight)
        self.detour = np.ones(k) if detour is None else np.asarray(detour)
        self.asked, self.ran, self.rrt_calls = [], [], 0

    def straight_paths(self, start, goals):
        paths, blocked = [], []
        for goal in goals:
            k = int(goal[0])  # goal k lies at x = k
            self.asked.append(k)
            clear = self.reachable[k] and self.straight[k]
            paths.append(Path(np.stack([start, goal]), float(np.linalg.norm(goal - start))) if clear else None)
            blocked.append(self.reachable[k] and not self.straight[k])
        return paths, np.array(blocked, dtype=bool)

    def reserve_rrt(self, count):
        calls = range(self.rrt_calls + 1, self.rrt_calls + 1 + count)
        self.rrt_calls += count
        return calls

    def rrt_connect(self, start, goal, call, time_limit):
        self.ran.append((int(goal[0]), call))
        length = float(np.linalg.norm(goal - start)) + self.detour[int(goal[0])] * (1 + (call % 3))
        return Path(np.stack([start, goal]), length)

    def plan_many(self, start, goals, time_limit):
        paths, blocked = self.straight_paths(start, goals)
        for i, call in zip(np.flatnonzero(blocked), self.reserve_rrt(int(blocked.sum())), strict=True):
            paths[i] = self.rrt_connect(start, goals[i], call, time_limit)
        return paths


POSES = np.repeat(np.eye(4)[None], 12, axis=0)


def _goals(k):
    return np.stack([np.arange(k, dtype=float), np.zeros(k), np.zeros(k)], axis=1)


def _every_round_planned(paths, start, goals, gains, open_, rule, fraction):
    """The reference: plan every eligible goal in rounds (each RRT run in round order), then the cheapest."""
    result, planned = [None] * len(goals), np.zeros(len(goals), dtype=bool)
    while True:
        found = np.array([p is not None for p in result])
        keep = eligible(gains, open_ & (found | ~planned), rule, fraction)
        todo = keep & ~planned
        if not todo.any():
            return keep, result
        for i, path in zip(np.flatnonzero(todo), paths.plan_many(start, goals[todo], 0.6), strict=True):
            result[i] = path
        planned |= todo


@pytest.mark.parametrize("rule,fraction", [("paper", 0.95), ("release", 0.90), ("paper", 1.0), ("paper", 0.5)])
def test_plan_winners_picks_what_planning_every_goal_picks(rule, fraction):
    rng = np.random.default_rng(0)
    start, runs = np.array([3.3, 2.0, 0.0]), np.zeros(2)
    for _ in range(200):
        k = 12
        gains = rng.integers(0, 100, k).astype(float)
        gains[rng.integers(k)] = gains.max()  # ties happen
        reachable, open_, straight = rng.random(k) < 0.6, rng.random(k) < 0.8, rng.random(k) < 0.5
        detour = rng.random(k) * 4
        for costs in (None, np.linalg.norm(_goals(k) - start, axis=1)):
            lazy, full = ScriptedPaths(reachable, straight, detour), ScriptedPaths(reachable, straight, detour)
            winners = plan_winners(lazy, start, _goals(k), gains, open_, rule, fraction, costs=costs)
            keep, paths = _every_round_planned(full, start, _goals(k), gains, open_, rule, fraction)
            ours = Planner.choose(POSES[:k], gains, winners.paths, winners.keep, "none", costs=costs)
            reference = Planner.choose(POSES[:k], gains, paths, keep, "none", costs=costs)
            assert ours.index == reference.index
            if ours.index is not None:
                assert ours.path.length == reference.path.length
                assert winners.best == gains[reachable & open_].max()
            assert set(lazy.ran) <= set(full.ran)  # every RRT run has the seed (call) it has in the reference
            assert winners.keep.sum() <= keep.sum() and not (winners.keep & ~keep).any()
            runs += len(lazy.ran), len(full.ran)
    assert runs[0] < 0.8 * runs[1] or fraction > 0.9, runs  # the skipped runs are many


def test_plan_winners_plans_only_goals_that_can_win():
    gains = np.array([10.0, 99.0, 100.0, 50.0, 97.0])
    scripted = ScriptedPaths([True, True, False, True, True])  # the best (2) is unreachable
    winners = plan_winners(scripted, np.zeros(3), _goals(5), gains, np.ones(5, bool), "paper", 0.95)
    # first round: gains >= 95 -> 1, 2, 4; 2 fails, best becomes 99 -> threshold 94.05 -> 1, 4 (planned already)
    assert sorted(scripted.asked) == [1, 2, 4]
    assert winners.keep.tolist() == [False, True, False, False, True] and winners.best == 99.0


def test_plan_winners_skips_rrt_where_the_straight_line_already_loses():
    # goals 0..3 at x = 0..3, start at x = 0: all eligible (fraction 0.5); goal 1 is straight-reachable at 1 m;
    # goals 2 and 3 are blocked, their paths at least 2 and 3 m long: no RRT run can beat goal 1
    start = np.zeros(3)
    gains = np.array([0.0, 60.0, 100.0, 90.0])
    scripted = ScriptedPaths([False, True, True, True], straight=[True, True, False, False])
    winners = plan_winners(scripted, start, _goals(4), gains, np.ones(4, bool), "paper", 0.5)
    # goal 2 has the best gain: its run decides the eligible set; goal 3's cannot change the winner
    assert [goal for goal, _ in scripted.ran] == [2]
    assert scripted.ran[0][1] == 1 and scripted.rrt_calls == 2  # goal 3 keeps call 2 reserved
    assert winners.keep.tolist() == [False, True, True, False] and winners.best == 100.0
