"""What a benchmark writes: Table II per Pred-NBV-family planner, every planner side by side, per-episode CSV and
coverage curves, and ``benchmark.md`` holding it all.

Outputs (in ``out``): ``benchmark.md``, ``table2.md/.csv`` (points seen by Pred-NBV and the frontier baseline per
object, improvement, per-class means; ``table2_oracle`` and ``table2_observed`` for those planners),
``planners.md/.csv`` (all planners: coverage, its ratio to the oracle's, AUC of coverage over views and over
distance, views and metres to 80/90/95 %, collisions), ``episodes.csv`` and ``curves/<object>.png`` (coverage vs
distance, every planner, seed 0).
"""

from __future__ import annotations

from pathlib import Path

from prednbv.analysis import tables
from prednbv.analysis.reports import plot_comparison

TABLE2_NAMES = {"prednbv": "Pred-NBV", "oracle": "Pred-NBV with the true surface (oracle)",
                "observed": "Pred-NBV with the observed cloud"}
"""Planners compared with the frontier baseline in a Table II each: ``table2.md`` for prednbv,
``table2_<planner>.md`` for the others (the paper's column is Pred-NBV with PoinTr-C)."""


def table2_files(out: Path, summaries) -> dict[str, str]:
    """Write a Table II (Markdown + CSV) for every Pred-NBV-family planner that ran; returns {planner: markdown}."""
    written = {}
    for ours, label in TABLE2_NAMES.items():
        rows = tables.table2(summaries, ours=ours, baseline="frontier")
        if not rows:
            continue
        means = tables.class_means(rows)
        stem = "table2" if ours == "prednbv" else f"table2_{ours}"
        written[ours] = tables.table2_markdown(rows, means, ours=label.split(" (")[0])
        (out / f"{stem}.md").write_text(written[ours])
        tables.write_csv(out / f"{stem}.csv", rows + means)
    return written


def write_benchmark_outputs(out, records, errors: list[str], title: str) -> str:
    """Write every table, CSV and curve of ``records`` (EpisodeRecords) into ``out``; return the Markdown."""
    out = Path(out)
    summaries = tables.summarize(records)
    planners = tables.planner_table(summaries)
    table2 = table2_files(out, summaries)
    (out / "planners.md").write_text(tables.planner_markdown(planners))
    tables.write_csv(out / "planners.csv", planners)
    tables.write_csv(out / "episodes.csv", summaries)
    for name in dict.fromkeys(r.object_name for r in records):
        first = [r for r in records if r.object_name == name and r.seed == 0]
        if first:
            plot_comparison(out / "curves" / f"{name}.png", first, title=name)
    text = f"# {title}\n\n"
    for ours, table in table2.items():
        text += f"## Table II: points seen, {TABLE2_NAMES[ours]} vs the frontier baseline\n\n{table}\n"
    if not table2:
        text += "(Table II needs frontier episodes and prednbv, oracle or observed ones.)\n\n"
    text += f"## All planners (means over episodes)\n\n{tables.planner_markdown(planners)}"
    if errors:
        text += "\n## Episodes that failed\n\n" + "".join(f"- {e}\n" for e in errors)
    (out / "benchmark.md").write_text(text)
    return text
