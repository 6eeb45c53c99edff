"""Ratios to the frontier baseline on a benchmark folder, per planner: the figures issue 8's targets name.

Per planner, over the objects both it and frontier flew (one seed, or every seed paired by seed): mean points seen
/ frontier's, the worst per-object coverage / frontier's (and which object), mean coverage / frontier's, mean
distance / frontier's (and the ratio of the mean distances), mean views, collisions.

Run: .venv/bin/python benchmarks/suite_ratios.py runs/paper20_v7 [--planners prednbv prednbv-paper basic_nbv]
"""

import argparse
from pathlib import Path

import numpy as np

from prednbv.planning.episode import EpisodeRecord


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("--planners", nargs="+", default=["prednbv", "prednbv-paper", "basic_nbv", "offline"])
    args = parser.parse_args()
    records = [EpisodeRecord.load(p) for p in sorted(Path(args.folder, "episodes").glob("*/*.json"))]
    by = {(r.planner, r.object_name, r.experiment["episode"]["seed"]): r for r in records}
    print("| planner | pairs | points / frontier | worst coverage / frontier (object) | coverage / frontier "
          "| distance / frontier (mean of ratios) | mean distance / frontier's | views | collisions |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    below = {}
    for planner in args.planners:
        pairs = [(r, by[("frontier", name, seed)]) for (p, name, seed), r in by.items()
                 if p == planner and ("frontier", name, seed) in by]
        if not pairs:
            continue
        cover = [(a.coverage / b.coverage, f"{a.object_name} s{a.experiment['episode']['seed']}") for a, b in pairs]
        worst = min(cover)
        below[planner] = ", ".join(f"{name} {ratio:.3f}" for ratio, name in sorted(cover) if ratio < 0.97) or "none"
        print(f"| {planner} | {len(pairs)} | {np.mean([a.points_seen / b.points_seen for a, b in pairs]):.3f} "
              f"| {worst[0]:.3f} ({worst[1]}) | {np.mean([c for c, _ in cover]):.3f} "
              f"| {np.mean([a.distance / b.distance for a, b in pairs]):.3f} "
              f"| {sum(a.distance for a, _ in pairs) / sum(b.distance for _, b in pairs):.3f} "
              f"| {np.mean([a.views for a, _ in pairs]):.1f} | {sum(a.collisions for a, _ in pairs)} |")
    print("\nbelow 0.97 x frontier's coverage: " + "; ".join(f"{p}: {names}" for p, names in below.items()))


if __name__ == "__main__":
    main()
