"""Aggregating NBV episodes into the paper's Table II and the usual NBV-comparison figures.

Every function here is pure: it takes typed :class:`~prednbv.planning.episode.EpisodeRecord` objects (read back
from the files ``prednbv run`` / ``prednbv benchmark`` write with ``EpisodeRecord.load``) and returns numbers or
rows.

- **Table II** (paper §V): points seen by Pred-NBV and by a baseline per object, the improvement
  ``100 · (ours − baseline) / baseline`` per object, per-class means and the mean over objects (the paper's
  "+25.46 %" is the mean of the per-object improvements).
- **Coverage curves**: coverage after each capture, against the number of views and against the distance
  flown; coverage only changes when a view is captured, so the curve is a step function and its area is exact.
  The area under the curve is normalised by the range of the axis, so it is the mean coverage over that range
  (1 is "everything seen from the very start"). Curves of one object are compared over a common range: the
  longest episode of any planner on that object, each shorter curve holding its final value.
- **Thresholds**: views and distance needed to first reach 80 / 90 / 95 % coverage (NaN if never reached).
- **Ratios to a baseline**: each episode's points seen, coverage and distance divided by the baseline's on the
  same object and seed, averaged per seed and over every seed (mean of the ratios), with the worst coverage ratio
  and how many episodes fall under ``COLLAPSE`` × the baseline's coverage.
"""

from __future__ import annotations

import csv
import math
from collections import defaultdict
from pathlib import Path
from typing import NamedTuple

import numpy as np

LEVELS = (0.80, 0.90, 0.95)
"""Coverage levels for the views/distance-to-reach columns."""
COLLAPSE = 0.97
"""A planner's coverage under this × the baseline's on the same episode counts as a collapse."""


class Curves(NamedTuple):
    """Per-capture curves of one episode, K = number of captures (the start view included).

    views : (K,) float64, 1..K.
    distance : (K,) float64, metres flown before each capture (0 at the start view).
    coverage : (K,) float64 in [0, 1]. points_seen : (K,) float64, observed target voxels after each capture.
    """

    views: np.ndarray
    distance: np.ndarray
    coverage: np.ndarray
    points_seen: np.ndarray


class EpisodeSummary(NamedTuple):
    """The figures of one episode a comparison needs.

    auc_views / auc_distance : normalised area under coverage vs views / vs distance (module docstring).
    views_to / distance_to : {level: views or metres to first reach that coverage, NaN if never}.
    """

    object_name: str
    object_class: str
    planner: str
    seed: int
    points_seen: float
    coverage: float
    distance: float
    views: float
    collisions: float
    auc_views: float
    auc_distance: float
    views_to: dict
    distance_to: dict


class Table2Row(NamedTuple):
    """One row of Table II: points seen by ``ours`` and by ``baseline`` on one object (mean over seeds)."""

    object_class: str
    object_name: str
    ours: float
    baseline: float
    improvement: float


def episode_curves(record) -> Curves:
    """The per-capture curves of one :class:`~prednbv.planning.episode.EpisodeRecord` (the start view first)."""
    steps = record.steps
    coverage = np.array([s.coverage for s in steps], dtype=np.float64)
    seen = np.array([s.points_seen for s in steps], dtype=np.float64)
    distance = np.array([s.distance for s in steps], dtype=np.float64)
    return Curves(np.arange(1, len(steps) + 1, dtype=np.float64), distance, coverage, seen)


def step_auc(x, y, x_max: float | None = None) -> float:
    """Mean over ``[0, x_max]`` of a step curve that is 0 before ``x[0]`` and ``y[i]`` from ``x[i]`` on.

    x : (K,) non-decreasing, >= 0 (metres flown at each capture; ``x[0] = 0`` for the start view). y : (K,).
    x_max : end of the range (default ``x[-1]``); the last value is held up to it.
    Example: x = [0, 10], y = [0.5, 1.0], x_max = 20 gives (0.5·10 + 1.0·10) / 20 = 0.75.
    Returns ``y[-1]`` when the range is empty (nothing flown).
    """
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if len(x) == 0:
        return math.nan
    end = float(x[-1] if x_max is None else max(x_max, x[-1]))
    if end <= 0:
        return float(y[-1])
    widths = np.diff(np.append(x, end))
    return float(np.sum(y * widths) / end)


def views_auc(coverage, max_views: int | None = None) -> float:
    """Mean coverage over views 1..max_views, holding the final value after the episode ends.

    coverage : (K,) coverage after each view. The area of coverage vs views with one unit per view, divided by
    ``max_views`` (default K): ``[0.5, 1.0]`` gives 0.75, and with ``max_views=4`` gives 0.875.
    """
    coverage = np.asarray(coverage, np.float64)
    n = len(coverage) if max_views is None else max(int(max_views), len(coverage))
    padded = np.concatenate([coverage, np.full(n - len(coverage), coverage[-1] if len(coverage) else 0.0)])
    return float(padded.mean()) if n else math.nan


def first_reach(x, y, level: float) -> float:
    """The first ``x[i]`` at which ``y[i] >= level``; NaN if the curve never gets there."""
    hit = np.flatnonzero(np.asarray(y, np.float64) >= level)
    return float(np.asarray(x, np.float64)[hit[0]]) if len(hit) else math.nan


def improvement_pct(ours: float, baseline: float) -> float:
    """``100 · (ours − baseline) / baseline``; NaN when the baseline saw nothing."""
    return 100.0 * (ours - baseline) / baseline if baseline else math.nan


def summarize(records, levels=LEVELS) -> list[EpisodeSummary]:
    """One :class:`EpisodeSummary` per record; AUCs span the longest episode on the same object instance."""
    curves = [episode_curves(r) for r in records]
    span = defaultdict(lambda: (0.0, 0))
    for r, c in zip(records, curves, strict=True):
        d, v = span[r.object_name]
        span[r.object_name] = (max(d, float(c.distance[-1])), max(v, len(c.views)))
    return [_summary(r, c, *span[r.object_name], levels) for r, c in zip(records, curves, strict=True)]


def _summary(record, c: Curves, max_distance: float, max_views: int, levels) -> EpisodeSummary:
    return EpisodeSummary(
        object_name=record.object_name, object_class=record.object_class, planner=record.planner, seed=record.seed,
        points_seen=float(record.points_seen), coverage=float(record.coverage), distance=float(record.distance),
        views=float(record.views), collisions=float(record.collisions), auc_views=views_auc(c.coverage, max_views),
        auc_distance=step_auc(c.distance, c.coverage, max_distance),
        views_to={lv: first_reach(c.views, c.coverage, lv) for lv in levels},
        distance_to={lv: first_reach(c.distance, c.coverage, lv) for lv in levels})


def table2(summaries, ours: str = "prednbv", baseline: str = "frontier") -> list[Table2Row]:
    """Table II rows, one per object both planners ran on, in first-seen order; means over seeds."""
    seen = defaultdict(lambda: defaultdict(list))
    classes = {}
    for s in summaries:
        seen[s.object_name][s.planner].append(s.points_seen)
        classes.setdefault(s.object_name, s.object_class)
    rows = []
    for name, by_planner in seen.items():
        if ours in by_planner and baseline in by_planner:
            a, b = float(np.mean(by_planner[ours])), float(np.mean(by_planner[baseline]))
            rows.append(Table2Row(classes[name], name, a, b, improvement_pct(a, b)))
    return rows


def class_means(rows) -> list[Table2Row]:
    """Per-class means of each Table II column (of the per-object improvements, too), then 'all'."""
    groups = defaultdict(list)
    for row in rows:
        groups[row.object_class].append(row)
    out = [_mean_row(cls, group) for cls, group in groups.items()]
    return out + ([_mean_row("all", list(rows))] if rows else [])


def _mean_row(name: str, rows) -> Table2Row:
    mean = [float(np.mean([getattr(r, f) for r in rows])) for f in ("ours", "baseline", "improvement")]
    return Table2Row(name, f"mean of {len(rows)}", *mean)


class PlannerRow(NamedTuple):
    """Means over all episodes of one planner.

    oracle_coverage : mean over objects of this planner's coverage / the oracle's (NaN without an oracle).
    views_to / distance_to : means over the episodes that reached each level; ``reached`` counts them.
    """

    planner: str
    episodes: int
    points_seen: float
    coverage: float
    oracle_coverage: float
    distance: float
    views: float
    collisions: float
    auc_views: float
    auc_distance: float
    views_to: dict
    distance_to: dict
    reached: dict


def planner_table(summaries, oracle: str = "oracle") -> list[PlannerRow]:
    """One :class:`PlannerRow` per planner, in first-seen order."""
    by_planner = defaultdict(list)
    for s in summaries:
        by_planner[s.planner].append(s)
    oracle_cov = _per_object(by_planner.get(oracle, []), "coverage")
    return [_planner_row(name, group, oracle_cov) for name, group in by_planner.items()]


def _per_object(group, field: str) -> dict:
    values = defaultdict(list)
    for s in group:
        values[s.object_name].append(getattr(s, field))
    return {m: float(np.mean(v)) for m, v in values.items()}


def _planner_row(name: str, group, oracle_cov: dict) -> PlannerRow:
    fields = ("points_seen", "coverage", "distance", "views", "collisions", "auc_views", "auc_distance")
    mean = {f: float(np.mean([getattr(s, f) for s in group])) for f in fields}
    own = _per_object(group, "coverage")
    ratios = [own[m] / oracle_cov[m] for m in own if oracle_cov.get(m)]
    levels = group[0].views_to.keys()
    return PlannerRow(name, len(group), oracle_coverage=float(np.mean(ratios)) if ratios else math.nan,
                      views_to={lv: nanmean([s.views_to[lv] for s in group]) for lv in levels},
                      distance_to={lv: nanmean([s.distance_to[lv] for s in group]) for lv in levels},
                      reached={lv: sum(not math.isnan(s.views_to[lv]) for s in group) for lv in levels},
                      **mean)


class RatioRow(NamedTuple):
    """One planner against a baseline over the episodes both flew (same object, same seed): means of the
    per-episode ratios, on one seed or on every seed (``seed`` 'all').

    distance_of_means : the planner's total distance / the baseline's (long episodes weigh more).
    worst_episode : the episode of the worst coverage ratio, as 'object sSEED'.
    """

    planner: str
    baseline: str
    seed: str
    pairs: int
    points_seen: float
    coverage: float
    worst_coverage: float
    worst_episode: str
    collapses: int
    distance: float
    distance_of_means: float
    collisions: float


def baseline_ratios(summaries, baseline: str = "frontier") -> list[RatioRow]:
    """Per planner (first-seen order, the baseline left out): one :class:`RatioRow` per seed, then 'all' where
    there are several."""
    theirs = {(s.object_name, s.seed): s for s in summaries if s.planner == baseline}
    pairs = defaultdict(list)
    for s in summaries:
        if s.planner != baseline and (s.object_name, s.seed) in theirs:
            pairs[s.planner].append((s, theirs[s.object_name, s.seed]))
    rows = []
    for planner, group in pairs.items():
        seeds = sorted({a.seed for a, _ in group})
        rows += [_ratio_row(planner, baseline, str(seed), [(a, b) for a, b in group if a.seed == seed])
                 for seed in seeds]
        rows += [_ratio_row(planner, baseline, "all", group)] if len(seeds) > 1 else []
    return rows


def _ratio_row(planner: str, baseline: str, seed: str, pairs) -> RatioRow:
    coverage = [_ratio(a.coverage, b.coverage) for a, b in pairs]
    worst = int(np.nanargmin(coverage)) if not all(map(math.isnan, coverage)) else 0
    return RatioRow(planner, baseline, seed, len(pairs),
                    points_seen=nanmean([_ratio(a.points_seen, b.points_seen) for a, b in pairs]),
                    coverage=nanmean(coverage), worst_coverage=coverage[worst],
                    worst_episode=f"{pairs[worst][0].object_name} s{pairs[worst][0].seed}",
                    collapses=sum(c < COLLAPSE for c in coverage),
                    distance=nanmean([_ratio(a.distance, b.distance) for a, b in pairs]),
                    distance_of_means=_ratio(sum(a.distance for a, _ in pairs), sum(b.distance for _, b in pairs)),
                    collisions=float(sum(a.collisions for a, _ in pairs)))


def _ratio(ours: float, theirs: float) -> float:
    """``ours / theirs``; NaN where the baseline has 0 (it saw or flew nothing)."""
    return ours / theirs if theirs else math.nan


def nanmean(values) -> float:
    """The mean of the values that are not NaN; NaN if none are."""
    values = [v for v in values if not math.isnan(v)]
    return float(np.mean(values)) if values else math.nan


# ----------------------------------------------------------------------------------------------- text output


def fmt(value, digits: int = 0) -> str:
    """``value`` with ``digits`` decimals for a table cell; '—' for None or NaN, strings as they are."""
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    return f"{value:.{digits}f}"


def table2_markdown(rows, means=None, ours: str = "Pred-NBV", baseline: str = "Baseline") -> str:
    """Table II as a Markdown table: class, object, points seen by each planner, improvement %."""
    lines = [f"| Class | Object | Points seen {ours} | Points seen {baseline} | Improvement |",
             "|---|---|---:|---:|---:|"]
    lines += [f"| {r.object_class} | {r.object_name} | {fmt(r.ours)} | {fmt(r.baseline)} | "
              f"{fmt(r.improvement, 2)} % |" for r in rows]
    for r in means or ():
        lines.append(f"| **{r.object_class}** | {r.object_name} | {fmt(r.ours)} | {fmt(r.baseline)} | "
                     f"**{fmt(r.improvement, 2)} %** |")
    return "\n".join(lines) + "\n"


def planner_markdown(rows) -> str:
    """All planners side by side: points seen, coverage, distance, views, collisions, AUCs, thresholds."""
    levels = list(rows[0].views_to) if rows else list(LEVELS)
    head = ["planner", "episodes", "points seen", "coverage", "cov / oracle", "distance [m]", "views",
            "collisions", "AUC views", "AUC distance"]
    head += [f"views to {lv:.0%}" for lv in levels] + [f"metres to {lv:.0%}" for lv in levels]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" + "---:|" * (len(head) - 1)]
    for r in rows:
        cells = [r.planner, str(r.episodes), fmt(r.points_seen), fmt(r.coverage, 3),
                 fmt(r.oracle_coverage, 3), fmt(r.distance, 1), fmt(r.views, 1), fmt(r.collisions, 1),
                 fmt(r.auc_views, 3), fmt(r.auc_distance, 3)]
        cells += [f"{fmt(r.views_to[lv], 1)} ({r.reached[lv]}/{r.episodes})" for lv in levels]
        cells += [fmt(r.distance_to[lv], 1) for lv in levels]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def ratios_markdown(rows) -> str:
    """:func:`baseline_ratios` rows as a Markdown table, one line per planner and seed."""
    base = rows[0].baseline if rows else "baseline"
    lines = [f"| planner | seed | episodes | points seen / {base}'s | coverage / {base}'s | worst coverage / {base}'s "
             f"(episode) | under {COLLAPSE:g} × {base}'s coverage | distance / {base}'s (mean of ratios) "
             f"| total distance / {base}'s | collisions |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        bold = "**" if r.seed == "all" else ""
        lines.append(f"| {r.planner} | {bold}{r.seed}{bold} | {r.pairs} | {bold}{fmt(r.points_seen, 3)}{bold} "
                     f"| {fmt(r.coverage, 3)} | {bold}{fmt(r.worst_coverage, 3)}{bold} ({r.worst_episode}) "
                     f"| {r.collapses} | {bold}{fmt(r.distance, 3)}{bold} | {fmt(r.distance_of_means, 3)} "
                     f"| {fmt(r.collisions)} |")
    return "\n".join(lines) + "\n"


def write_csv(path, rows) -> Path:
    """Write NamedTuple rows as CSV (dict fields become one column per key, e.g. ``views_to_0.9``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    flat = [_flatten(r._asdict()) for r in rows]
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(flat[0]) if flat else [])
        writer.writeheader()
        writer.writerows(flat)
    return path


def _flatten(row: dict) -> dict:
    out = {}
    for key, value in row.items():
        if isinstance(value, dict):
            out.update({f"{key}_{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out
