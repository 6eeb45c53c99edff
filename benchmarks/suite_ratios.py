"""Ratios to the frontier baseline on a benchmark folder, per planner and seed: the figures issue 8's targets name.

The same table as the folder's ``ratios.md`` (:func:`prednbv.analysis.tables.baseline_ratios`), for a folder whose
report predates it or for a few planners: per planner and seed, over the objects both it and frontier flew, the mean
points seen / frontier's, mean and worst coverage / frontier's (and which episode), the episodes under 0.97 x
frontier's coverage, mean distance / frontier's (and the ratio of the summed distances), collisions.

Run (any folder ``prednbv benchmark`` wrote, e.g. a small one made from a fresh clone):
    prednbv benchmark --suite tiny --planners prednbv frontier --out runs/tiny
    .venv/bin/python benchmarks/suite_ratios.py runs/tiny --planners prednbv
"""

import argparse
from pathlib import Path

from prednbv.analysis import tables
from prednbv.planning.episode import EpisodeRecord


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("--planners", nargs="+", default=["prednbv", "prednbv-paper", "basic_nbv", "offline"])
    args = parser.parse_args()
    records = [EpisodeRecord.load(p) for p in sorted(Path(args.folder, "episodes").glob("*/*.json"))]
    keep = [r for r in records if r.planner in (*args.planners, "frontier")]
    print(tables.ratios_markdown(tables.baseline_ratios(tables.summarize(keep), "frontier")))


if __name__ == "__main__":
    main()
