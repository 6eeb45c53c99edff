"""Episodes grouped and paired: by a field, by object, planner and seed, and two planners' episodes of one object
paired by seed."""

from __future__ import annotations

from collections import defaultdict


def group_by(rows, field: str) -> dict:
    groups = defaultdict(list)
    for row in rows:
        groups[getattr(row, field)].append(row)
    return dict(groups)


def by_object_planner_seed(rows) -> dict:
    """``{object_name: {planner: {seed: row}}}`` for rows with ``object_name``, ``planner`` and ``seed`` (records or
    summaries), objects and planners in first-seen order; a later row of the same triple replaces an earlier one."""
    runs = defaultdict(lambda: defaultdict(dict))
    for r in rows:
        runs[r.object_name][r.planner][r.seed] = r
    return runs


def paired_by_seed(a: dict, b: dict) -> tuple[list, list]:
    """The rows of two ``{seed: row}`` maps on the seeds both have, in seed order: (a's rows, b's rows); one seed
    is one start pose, so the pairs are like for like."""
    seeds = sorted(set(a) & set(b))
    return [a[s] for s in seeds], [b[s] for s in seeds]
