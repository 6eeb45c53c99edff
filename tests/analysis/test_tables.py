"""Benchmark aggregation on hand-computable records."""

import math

import numpy as np
import pytest

from prednbv.analysis import tables
from prednbv.planning.episode import EpisodeRecord, StepRecord

# Points seen (Pred-NBV, baseline) per model; improvements 25, 50 | 0 | -10, 10, 30 %: class means 37.5, 0, 10.
HAND = {
    "airplane": [(125, 100), (300, 200)],
    "rocket": [(80, 80)],
    "tower": [(90, 100), (110, 100), (130, 100)],
}


def step(k, coverage, distance, seen):
    return StepRecord(step=k, pose=np.eye(4), waypoints=np.zeros((2, 3)), path_length=0.0, distance=distance,
                      points_seen=seen, new_points=0, coverage=coverage, index=None, gain=None, max_gain=None,
                      candidates=0, reachable=0, collisions=0, timings={}, wall_s=0.0)


def record(planner, name, coverage, distance, seen=None, cls="airplane", seed=0, collisions=0):
    seen = seen or [100 * (i + 1) for i in range(len(coverage))]
    steps = [step(k, c, d, p) for k, (c, d, p) in enumerate(zip(coverage, distance, seen, strict=True))]
    return EpisodeRecord(planner, name, seed, points_seen=seen[-1], coverage=coverage[-1], distance=distance[-1],
                         views=len(steps), collisions=collisions, steps=steps, object_class=cls)


def test_step_auc_of_a_known_curve():
    assert tables.step_auc([0, 10], [0.5, 1.0]) == pytest.approx(0.5)
    assert tables.step_auc([0, 10], [0.5, 1.0], x_max=20) == pytest.approx(0.75)
    expected = (0.2 * 5 + 0.6 * 10 + 1.0 * 5) / 20
    assert tables.step_auc([0, 5, 15], [0.2, 0.6, 1.0], x_max=20) == pytest.approx(expected)
    assert tables.step_auc([0], [0.4]) == pytest.approx(0.4)


def test_views_auc_holds_the_last_value():
    assert tables.views_auc([0.5, 1.0]) == pytest.approx(0.75)
    assert tables.views_auc([0.5, 1.0], max_views=4) == pytest.approx(0.875)


def test_first_reach_thresholds():
    x, y = [1, 2, 3, 4], [0.5, 0.85, 0.91, 0.96]
    assert tables.first_reach(x, y, 0.8) == 2
    assert tables.first_reach(x, y, 0.9) == 3
    assert tables.first_reach(x, y, 0.95) == 4
    assert math.isnan(tables.first_reach(x, y, 0.99))


def test_improvement_percent():
    assert tables.improvement_pct(125, 100) == pytest.approx(25.0)
    assert tables.improvement_pct(80, 100) == pytest.approx(-20.0)
    assert math.isnan(tables.improvement_pct(5, 0))


def test_table2_per_object_improvement_and_means():
    records = []
    for cls, models in HAND.items():
        for k, (ours, base) in enumerate(models):
            records.append(record("prednbv", f"{cls}-{k}", [0.9], [0.0], seen=[ours], cls=cls))
            records.append(record("frontier", f"{cls}-{k}", [0.8], [0.0], seen=[base], cls=cls))
    rows = tables.table2(tables.summarize(records))
    assert [r.improvement for r in rows] == pytest.approx([25, 50, 0, -10, 10, 30])
    means = tables.class_means(rows)
    assert [m.object_class for m in means] == [*HAND, "all"]
    assert [m.improvement for m in means] == pytest.approx([37.5, 0, 10, 105 / 6])
    assert means[0].ours == pytest.approx(212.5) and means[2].baseline == pytest.approx(100)
    text = tables.table2_markdown(rows, means)
    assert "| airplane | airplane-0 | 125 | 100 | 25.00 % |" in text
    assert "| **all** | mean of 6 | 139 | 113 | **17.50 %** |" in text


def test_table2_averages_seeds_and_skips_objects_without_both_planners():
    records = [record("prednbv", "a", [1.0], [0.0], seen=[100], seed=0),
               record("prednbv", "a", [1.0], [0.0], seen=[140], seed=1),
               record("frontier", "a", [1.0], [0.0], seen=[100]),
               record("prednbv", "b", [1.0], [0.0], seen=[50])]
    rows = tables.table2(tables.summarize(records))
    got = [(r.object_name, r.ours, r.baseline, r.improvement) for r in rows]
    assert got == [("a", 120.0, 100.0, pytest.approx(20.0))]


def test_summaries_share_a_common_range_per_object():
    short = record("prednbv", "a", [0.5, 1.0], [0.0, 10.0])
    long = record("frontier", "a", [0.5, 0.5, 1.0], [0.0, 10.0, 20.0])
    s_short, s_long = tables.summarize([short, long])
    assert s_short.auc_distance == pytest.approx(0.75)
    assert s_long.auc_distance == pytest.approx(0.5)
    assert s_short.auc_views == pytest.approx((0.5 + 1 + 1) / 3)
    assert s_short.views_to[0.9] == 2 and s_long.distance_to[0.9] == 20


def test_planner_table_and_oracle_ratio(tmp_path):
    records = [record("oracle", "a", [0.5, 1.0], [0.0, 10.0]), record("oracle", "b", [0.8], [0.0]),
               record("prednbv", "a", [0.5, 0.9], [0.0, 5.0], collisions=1),
               record("prednbv", "b", [0.4], [0.0])]
    rows = {r.planner: r for r in tables.planner_table(tables.summarize(records))}
    pred = rows["prednbv"]
    assert pred.oracle_coverage == pytest.approx((0.9 / 1.0 + 0.4 / 0.8) / 2)
    assert pred.collisions == pytest.approx(0.5)
    assert pred.reached[0.9] == 1 and pred.views_to[0.9] == 2 and math.isnan(pred.views_to[0.95])
    assert rows["oracle"].oracle_coverage == pytest.approx(1.0)
    assert "| prednbv | 2 |" in tables.planner_markdown(list(rows.values()))
    path = tables.write_csv(tmp_path / "planners.csv", list(rows.values()))
    header = path.read_text().splitlines()[0].split(",")
    assert "views_to_0.9" in header and "distance_to_0.95" in header


def test_ratios_to_a_baseline_per_seed_and_over_all():
    def pair(name, seed, theirs, ours):  # (coverage, distance, points seen) of frontier and of prednbv
        return [record(p, name, [c / 2, c], [0.0, d], seen=[1, n], seed=seed)
                for p, (c, d, n) in (("frontier", theirs), ("prednbv", ours))]
    records = (pair("a", 0, (0.9, 100, 1000), (0.864, 50, 1100)) + pair("b", 0, (0.8, 200, 500), (0.8, 100, 500))
               + pair("a", 1, (0.9, 100, 1000), (0.9, 80, 900)) + [record("prednbv", "c", [0.5], [0.0])])
    rows = tables.baseline_ratios(tables.summarize(records), "frontier")
    assert [(r.planner, r.seed, r.pairs) for r in rows] == [("prednbv", "0", 2), ("prednbv", "1", 1),
                                                            ("prednbv", "all", 3)]
    first, every = rows[0], rows[2]
    assert first.points_seen == pytest.approx(1.05) and first.coverage == pytest.approx(0.98)
    assert (first.worst_coverage, first.worst_episode, first.collapses) == (pytest.approx(0.96), "a s0", 1)
    assert first.distance == pytest.approx(0.5) and first.distance_of_means == pytest.approx(0.5)
    assert rows[1].collapses == 0 and rows[1].distance == pytest.approx(0.8)
    assert every.points_seen == pytest.approx(1.0) and every.distance == pytest.approx(0.6)
    assert every.distance_of_means == pytest.approx(230 / 400) and every.collapses == 1
    text = tables.ratios_markdown(rows)
    assert "| prednbv | **all** | 3 | **1.000** | 0.987 | **0.960** (a s0) | 1 | **0.600** | 0.575 | 0 |" in text
    assert "under 0.97 × frontier's coverage" in text


def test_a_baseline_that_flew_nothing_has_no_distance_ratio():
    records = [record("frontier", "a", [0.5], [0.0]), record("prednbv", "a", [0.5, 0.6], [0.0, 5.0])]
    row = tables.baseline_ratios(tables.summarize(records), "frontier")[-1]
    assert math.isnan(row.distance) and math.isnan(row.distance_of_means) and row.coverage == pytest.approx(1.2)
    assert row.seed == "0" and "| 0 | — | — | 0 |" in tables.ratios_markdown([row])


def test_records_round_trip_through_json(tmp_path):
    rec = record("random", "a", [0.1, 0.3], [0.0, 4.0])
    rec.observed_points = np.arange(6.0).reshape(2, 3)
    rec.save(tmp_path / "r.json", arrays=True)
    back = EpisodeRecord.load(tmp_path / "r.json")
    assert back.to_json(arrays=True) == rec.to_json(arrays=True) and back.object_name == "a"
    np.testing.assert_array_equal(tables.episode_curves(back).distance, [0.0, 4.0])


def test_unreadable_records_are_one_line_errors(tmp_path):
    from prednbv.errors import RecordError

    path = tmp_path / "r.json"
    record("random", "a", [0.1], [0.0]).save(path)
    path.write_text(path.read_text()[:50])
    with pytest.raises(RecordError, match="r.json: unreadable episode record"):
        EpisodeRecord.load(path)
    with pytest.raises(RecordError, match="not an episode record of schema 2"):
        EpisodeRecord.from_json({"planner": "random", "steps": []})
    with pytest.raises(RecordError, match="unknown episode record field"):
        EpisodeRecord.from_json({**record("random", "a", [0.1], [0.0]).to_json(), "scene_name": "x"})
