"""The tour planner (issue 24) beside the default, frontier, the oracle tour and the offline limit: coverage,
distance, views and collisions per episode, and each planner's coverage and distance over frontier's on the same
object and seed.

One seed on the ``tiny`` suite and a few paper20 objects (the issue's must-holds ask five seeds on all of paper20
and real-dev: ``prednbv benchmark --suite paper20 --seeds 5 --planners prednbv-tour tour-noprediction oracle-tour
prednbv frontier offline``).

Run: OMP_NUM_THREADS=1 PYTHONPATH=src .venv/bin/python benchmarks/bench_tour.py --out runs/bench_tour
     [--suite tiny] [--objects airplane-0 rocket-0 tower-0] [--planners ...] [--seeds 1]
"""

import argparse
from dataclasses import replace

import numpy as np

from prednbv.experiments import SUITES, run_suite

PLANNERS = ("prednbv-tour", "tour-noprediction", "oracle-tour", "prednbv", "frontier", "offline")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/bench_tour")
    parser.add_argument("--suite", default="tiny")
    parser.add_argument("--objects", nargs="*", help="scene labels of the suite to keep (default: every one)")
    parser.add_argument("--planners", nargs="*", default=list(PLANNERS))
    parser.add_argument("--seeds", type=int, default=1)
    args = parser.parse_args()
    chosen = SUITES[args.suite]
    if args.objects:
        scenes = tuple(s for s in chosen.scenes() if s.label in args.objects)
        chosen = replace(chosen, scenes=lambda: scenes)
    outcome = run_suite(chosen, f"{args.out}/{args.suite}", planners=args.planners, seeds=args.seeds)
    for error in outcome.errors:
        print("error:", error)
    table(outcome.records, args.planners)


def table(records, planners):
    """Print one markdown row per planner: means over episodes, and over frontier's on the same episode."""
    by = {(r.planner, r.scene, r.seed): r for r in records}
    print("| planner | episodes | coverage | distance (m) | views | collisions | coverage / frontier's "
          "| distance / frontier's |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for planner in planners:
        mine = [r for r in records if r.planner == planner]
        if not mine:
            continue
        ref = [by.get(("frontier", r.scene, r.seed)) for r in mine]
        cov = [r.coverage / f.coverage for r, f in zip(mine, ref, strict=True) if f is not None and f.coverage > 0]
        dist = [r.distance / f.distance for r, f in zip(mine, ref, strict=True) if f is not None and f.distance > 0]
        print(f"| `{planner}` | {len(mine)} | {np.mean([r.coverage for r in mine]):.3f} | "
              f"{np.mean([r.distance for r in mine]):.1f} | {np.mean([r.views for r in mine]):.1f} | "
              f"{sum(r.collisions for r in mine)} | {np.mean(cov) if cov else np.nan:.3f} | "
              f"{np.mean(dist) if dist else np.nan:.3f} |")
    for r in sorted(records, key=lambda r: (r.scene, r.seed, r.planner)):
        print(f"  {r.scene} s{r.seed} {r.planner}: coverage {r.coverage:.3f}, distance {r.distance:.1f}, "
              f"views {r.views}, stop: {r.stop_reason}")


if __name__ == "__main__":
    main()
