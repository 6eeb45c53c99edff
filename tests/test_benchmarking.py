"""Benchmark aggregation on hand-computable records."""

import json
import math

import numpy as np
import pytest

from prednbv import benchmarking as bm

# The paper's Table II (points seen by Pred-NBV, by the baseline); its headline is +25.46 % on average.
PAPER = {
    "airplane": [(11922, 9657), (8603, 5238), (12916, 7277), (9900, 7929), (10192, 9100)],
    "rocket": [(1822, 1722), (2873, 2643), (1111, 807), (1785, 1639), (1264, 1086)],
    "tower": [(4119, 3340), (2965, 2588), (2660, 1947), (3181, 2479), (5674, 3459)],
    "train": [(3421, 3161), (4545, 4222)],
    "watercraft": [(4733, 3522), (3957, 2306), (9499, 6016)],
}


def record(planner, model, coverage, distance, seen=None, cls="airplane", seed=0, collisions=0):
    seen = seen or [100 * (i + 1) for i in range(len(coverage))]
    steps = [dict(coverage=c, distance=d, points_seen=p) for c, d, p in zip(coverage, distance, seen, strict=True)]
    return dict(planner=planner, model=model, object_class=cls, seed=seed, points_seen=seen[-1],
                coverage=coverage[-1], distance=distance[-1], views=len(steps), collisions=collisions, steps=steps)


def test_step_auc_of_a_known_curve():
    assert bm.step_auc([0, 10], [0.5, 1.0]) == pytest.approx(0.5)
    assert bm.step_auc([0, 10], [0.5, 1.0], x_max=20) == pytest.approx(0.75)
    assert bm.step_auc([0, 5, 15], [0.2, 0.6, 1.0], x_max=20) == pytest.approx((0.2 * 5 + 0.6 * 10 + 1.0 * 5) / 20)
    assert bm.step_auc([0], [0.4]) == pytest.approx(0.4)


def test_views_auc_holds_the_last_value():
    assert bm.views_auc([0.5, 1.0]) == pytest.approx(0.75)
    assert bm.views_auc([0.5, 1.0], max_views=4) == pytest.approx(0.875)


def test_first_reach_thresholds():
    x, y = [1, 2, 3, 4], [0.5, 0.85, 0.91, 0.96]
    assert bm.first_reach(x, y, 0.8) == 2
    assert bm.first_reach(x, y, 0.9) == 3
    assert bm.first_reach(x, y, 0.95) == 4
    assert math.isnan(bm.first_reach(x, y, 0.99))


def test_improvement_percent():
    assert bm.improvement_pct(125, 100) == pytest.approx(25.0)
    assert bm.improvement_pct(80, 100) == pytest.approx(-20.0)
    assert math.isnan(bm.improvement_pct(5, 0))


def test_table2_reproduces_the_papers_mean_improvement():
    records = []
    for cls, models in PAPER.items():
        for k, (ours, base) in enumerate(models):
            model = f"{cls}-{k}"
            records.append(record("prednbv", model, [0.9], [0.0], seen=[ours], cls=cls))
            records.append(record("frontier", model, [0.8], [0.0], seen=[base], cls=cls))
    rows = bm.table2(bm.summarize(records))
    assert len(rows) == 20
    assert rows[0].improvement == pytest.approx(100 * (11922 - 9657) / 9657)
    means = bm.class_means(rows)
    assert [m.object_class for m in means] == [*PAPER, "all"]
    assert means[-1].improvement == pytest.approx(25.46, abs=0.01)
    assert means[3].ours == pytest.approx((3421 + 4545) / 2)
    text = bm.table2_markdown(rows, means)
    assert "| airplane | airplane-0 | 11922 | 9657 | 23.45 % |" in text
    assert "**25.46 %**" in text


def test_table2_averages_seeds_and_skips_models_without_both_planners():
    records = [record("prednbv", "a", [1.0], [0.0], seen=[100], seed=0),
               record("prednbv", "a", [1.0], [0.0], seen=[140], seed=1),
               record("frontier", "a", [1.0], [0.0], seen=[100]),
               record("prednbv", "b", [1.0], [0.0], seen=[50])]
    rows = bm.table2(bm.summarize(records))
    assert [(r.model, r.ours, r.baseline, r.improvement) for r in rows] == [("a", 120.0, 100.0, pytest.approx(20.0))]


def test_summaries_share_a_common_range_per_model():
    short = record("prednbv", "a", [0.5, 1.0], [0.0, 10.0])
    long = record("frontier", "a", [0.5, 0.5, 1.0], [0.0, 10.0, 20.0])
    s_short, s_long = bm.summarize([short, long])
    assert s_short.auc_distance == pytest.approx(0.75)
    assert s_long.auc_distance == pytest.approx(0.5)
    assert s_short.auc_views == pytest.approx((0.5 + 1 + 1) / 3)
    assert s_short.views_to[0.9] == 2 and s_long.distance_to[0.9] == 20


def test_planner_table_and_oracle_ratio(tmp_path):
    records = [record("oracle", "a", [0.5, 1.0], [0.0, 10.0]), record("oracle", "b", [0.8], [0.0]),
               record("prednbv", "a", [0.5, 0.9], [0.0, 5.0], collisions=1), record("prednbv", "b", [0.4], [0.0])]
    rows = {r.planner: r for r in bm.planner_table(bm.summarize(records))}
    pred = rows["prednbv"]
    assert pred.oracle_coverage == pytest.approx((0.9 / 1.0 + 0.4 / 0.8) / 2)
    assert pred.collisions == pytest.approx(0.5)
    assert pred.reached[0.9] == 1 and pred.views_to[0.9] == 2 and math.isnan(pred.views_to[0.95])
    assert rows["oracle"].oracle_coverage == pytest.approx(1.0)
    assert "| prednbv | 2 |" in bm.planner_markdown(list(rows.values()))
    path = bm.write_csv(tmp_path / "planners.csv", list(rows.values()))
    header = path.read_text().splitlines()[0].split(",")
    assert "views_to_0.9" in header and "distance_to_0.95" in header


def test_as_dict_reads_json_text_and_files(tmp_path):
    rec = record("random", "a", [0.1], [0.0])
    path = tmp_path / "r.json"
    path.write_text(json.dumps(rec))
    assert bm.as_dict(path) == rec == bm.as_dict(str(path)) == bm.as_dict(json.dumps(rec))
    curves = bm.episode_curves(rec)
    np.testing.assert_array_equal(curves.views, [1.0])
