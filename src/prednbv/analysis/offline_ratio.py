"""Metres to a coverage level against the offline planner's (the limit that knows the mesh), per object and per
planner, and their Markdown."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from prednbv.analysis.pairing import by_object_planner_seed, group_by, paired_by_seed
from prednbv.analysis.tables import fmt, nanmean

RATIO_LEVEL = 0.95
"""The coverage whose metres are compared with the offline planner's."""


RATIO_GOAL = 1.5
"""Pred-NBV's goal: metres to :data:`RATIO_LEVEL` coverage at most this many times the offline planner's."""


class OfflineRatio(NamedTuple):
    """One object and planner: metres to ``level`` coverage against the offline planner's, over the seeds both ran.

    reached : seeds on which the planner reached the level (of ``seeds``); distance : their mean metres.
    offline_distance : the offline planner's mean metres (NaN if it never reached the level).
    ratio : mean over the seeds where both reached it of distance / offline distance (NaN: never).
    """

    object_class: str
    object_name: str
    planner: str
    level: float
    seeds: int
    reached: int
    distance: float
    offline_distance: float
    ratio: float


def offline_ratios(summaries, reference: str = "offline", level: float = RATIO_LEVEL) -> list[OfflineRatio]:
    """An :class:`OfflineRatio` per object and planner (``reference`` itself included, ratio 1), episodes paired
    by seed. summaries : rows with object_name, object_class, planner, seed and ``distance_to[level]``
    (:class:`FlightSummary` or :class:`~prednbv.analysis.tables.EpisodeSummary`)."""
    rows = []
    for by_planner in by_object_planner_seed(summaries).values():
        ref = by_planner.get(reference, {})
        for planner, by_seed in by_planner.items():
            own, refs = paired_by_seed(by_seed, ref)
            if own:
                rows.append(_ratio_row(planner, own, refs, level))
    return rows


def _ratio_row(planner: str, own, ref, level: float) -> OfflineRatio:
    d = np.array([s.distance_to[level] for s in own])
    r = np.array([s.distance_to[level] for s in ref])
    # both at 0 m: the shared start view already covers the level, no flying needed by either (ratio 1)
    ratios = np.where(r > 0, d / np.where(r > 0, r, 1.0), np.where(d == 0, 1.0, math.nan))
    return OfflineRatio(own[0].object_class, own[0].object_name, planner, level, len(own),
                        int(np.isfinite(d).sum()), nanmean(d), nanmean(r), nanmean(ratios))


class RatioSummary(NamedTuple):
    """One planner's :class:`OfflineRatio` rows: ``objects`` it ran on with the reference, ``reached`` the
    objects it reached the level on (some seed), ``comparable`` those with a ratio (the reference reached it too);
    mean and median of the per-object ratios over those."""

    planner: str
    objects: int
    reached: int
    comparable: int
    mean_ratio: float
    median_ratio: float


def ratio_summary(ratios) -> list[RatioSummary]:
    """One :class:`RatioSummary` per planner of ``ratios``, in first-seen order."""
    out = []
    for planner, group in group_by(ratios, "planner").items():
        values = np.array([r.ratio for r in group])
        finite = values[np.isfinite(values)]
        out.append(RatioSummary(planner, len(group), sum(r.reached > 0 for r in group), len(finite),
                                float(finite.mean()) if len(finite) else math.nan,
                                float(np.median(finite)) if len(finite) else math.nan))
    return out


def ratio_verdict(summary: RatioSummary, goal: float = RATIO_GOAL, level: float = RATIO_LEVEL) -> str:
    """One sentence: whether ``summary``'s planner meets the goal (mean ratio <= goal on every object)."""
    if summary.reached == 0:
        return f"{summary.planner}: never reached {level:.0%} coverage; goal not met"
    if summary.comparable == 0:
        return (f"{summary.planner}: reached {level:.0%} on {summary.reached} of {summary.objects} objects, none "
                "that the offline planner reached it on: no ratio, goal not checked")
    met = summary.mean_ratio <= goal and summary.comparable == summary.objects
    missing = summary.objects - summary.comparable
    note = (f", but no ratio on {missing} of {summary.objects} objects (it or the offline planner never reached "
            f"{level:.0%})" if missing else "")
    return (f"{summary.planner}: mean ratio {summary.mean_ratio:.2f} over {summary.comparable} objects (goal "
            f"<= {goal:g}){note}: goal {'met' if met else 'not met'}")


def offline_markdown(ratios, summaries) -> str:
    """Metres to the level against the offline planner: one row per object (the offline metres, then each
    planner's ratio, 'never' where it never reached the level), then each planner's summary."""
    planners = list(dict.fromkeys(r.planner for r in ratios))
    level = ratios[0].level if ratios else RATIO_LEVEL
    lines = [f"| Class | Object | offline metres to {level:.0%} | " + " | ".join(planners) + " |",
             "|---|---|---:|" + "---:|" * len(planners)]
    for name, group in group_by(ratios, "object_name").items():
        by_planner = {r.planner: r for r in group}
        offline = group[0].offline_distance
        cells = [_ratio_cell(by_planner.get(p)) for p in planners]
        shown = "never" if math.isnan(offline) else fmt(offline, 1)
        lines.append(f"| {group[0].object_class} | {name} | {shown} | " + " | ".join(cells) + " |")
    lines += ["", f"| planner | reached {level:.0%} | with a ratio | mean ratio | median ratio |",
              "|---|---:|---:|---:|---:|"]
    lines += [f"| {s.planner} | {s.reached}/{s.objects} | {s.comparable}/{s.objects} | {fmt(s.mean_ratio, 2)} | "
              f"{fmt(s.median_ratio, 2)} |" for s in summaries]
    return "\n".join(lines) + "\n"


def _ratio_cell(row) -> str:
    if row is None:
        return "—"
    if row.reached == 0:
        return "never"
    return "— (offline never)" if math.isnan(row.ratio) else fmt(row.ratio, 2)
