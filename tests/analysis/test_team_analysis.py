"""Team curves and comparisons on hand-made records: a single agent and a team of two on one object."""

import numpy as np
import pytest

from prednbv.analysis.team import coverage_at, distance_split, mean_coverage, must_holds, reach, saturation, table2
from prednbv.planning.episode import EpisodeRecord, StepRecord


def _step(coverage, length, distance, agent=None, time=None):
    return StepRecord(0, np.eye(4), np.zeros((2, 3)), length, distance, 10, 1, coverage, None, None, None, 0, 0, 0,
                      {}, 0.0, agent=agent, time=time)


def _records():
    # single: 0.5 at the start, 0.7 after 10 m, 0.9 after 30 m
    single = EpisodeRecord("frontier", "box", 0, coverage=0.9, distance=30.0,
                           steps=[_step(0.5, 0, 0), _step(0.7, 10, 10), _step(0.9, 20, 30)])
    # team of two: round 1 legs of 6 m and 8 m (clock 8), round 2 legs of 4 m and 2 m (clock 12)
    team = EpisodeRecord("frontier", "box", 0, coverage=0.95, distance=20.0, agents=2, agent_distances=[10.0, 10.0],
                         makespan=10.0, config={"selection": "joint"},
                         steps=[_step(0.5, 0, 0, 0, 0.0), _step(0.6, 0, 0, 1, 0.0), _step(0.7, 6, 6, 0, 8.0),
                                _step(0.8, 8, 14, 1, 8.0), _step(0.9, 4, 18, 0, 12.0), _step(0.95, 2, 20, 1, 12.0)])
    return single, team


def test_coverage_at_time_and_distance():
    single, team = _records()
    assert coverage_at(single, 9.9) == 0.5 and coverage_at(single, 10) == 0.7  # a single agent's clock: distance
    assert coverage_at(team, 7.9) == 0.6 and coverage_at(team, 8) == 0.8 and coverage_at(team, 100) == 0.95
    assert coverage_at(team, 14, by="distance") == 0.8


def test_reach_the_single_agents_coverage():
    single, team = _records()
    hit = reach(team, single.coverage)  # 0.9 at the second round: clock 12, agents 10 m and 10 m flown
    assert hit == (12.0, 10.0, 20.0) and reach(team, 0.99).time == np.inf
    text = must_holds([single, team])
    assert "| `frontier` | 2 | joint | 1/1 | 0.40, 0.40 | 0.67, 0.67 | 0.67 |" in text  # 12/30, 20/30, 20/30
    assert "| `frontier` | 2 | joint | 1 |" in table2([single, team])


def test_reach_on_a_single_agent_is_its_distance():
    single, _ = _records()
    assert reach(single, 0.7) == pytest.approx((10.0, 10.0, 10.0))


def test_mean_coverage_is_the_area_under_the_step_curve():
    single, team = _records()
    assert mean_coverage(team, 10) == pytest.approx((0.6 * 8 + 0.8 * 2) / 10)  # 0.6 until clock 8, then 0.8
    assert mean_coverage(single, 20) == pytest.approx((0.5 * 10 + 0.7 * 10) / 20)


def test_greedy_and_rate_against_independent_and_joint():
    from dataclasses import replace

    single, team = _records()
    greedy = replace(team, config={"selection": "greedy"}, steps=[replace(s) for s in team.steps])
    greedy.steps[3].coverage = 0.85  # 0.05 more than the others from clock 8 to 12: 0.05 x 4 / 12 on average
    independent = replace(team, config={"selection": "independent"})
    rate = replace(team, config={"selection": "rate"})  # the same steps as the joint team's
    text = must_holds([single, team, greedy, independent, rate])
    same = "| `frontier` | 2 | spread | 1 | +0.000, +0.000 | +0.000, +0.000 | +0.000, +0.000 / +0.000, +0.000 |"
    more = "| `frontier` | 2 | spread | 1 | +0.000, +0.000 | +0.017, +0.017 | +0.000, +0.000 / +0.000, +0.000 |"
    sections = {line.split("coverage ")[1].split(" at")[0]: text.split(line)[1].split("\n")[2]
                for line in text.splitlines() if " at equal time (mean, min)" in line}
    assert sections == {"joint − independent": same, "greedy − independent": more, "greedy − joint": more,
                        "rate − independent": same, "rate − joint": same}


def test_the_distance_before_and_after_the_coverage_saturates():
    single, team = _records()
    assert saturation(single) == (30.0, 0.0, 0)  # 0.9 only at the last view
    team.steps[-1].coverage = 0.902  # within 0.005 of the final from the fifth view on: 2 m and one view after
    team.coverage = 0.902
    assert saturation(team) == (18.0, 2.0, 1)
    assert "| `frontier` | 2 | joint | 1 | 0.60 | 0.07 | 1.0 (0.0) | 0.67 (0.67) |" in distance_split([single, team])
