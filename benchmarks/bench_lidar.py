"""Planners with a LiDAR, and the default Pred-NBV with and without sensor noise, on a few paper20 objects (issue 29).

Settings (each a paper20 suite of :data:`prednbv.experiments.SUITES`, seed 0 by default):
- ``lidar`` (``paper20-lidar``, a level VLP-16): prednbv, frontier, oracle, basic_nbv, prednbv-paper;
- ``camera``, ``camera-noisy``, ``lidar-noisy`` (``paper20``, ``paper20-noisy``, ``paper20-lidar-noisy``: 1 % range
  noise, 5 % dropout, 0.1 m and 1° pose error): prednbv;
- ``real-dev``, ``real-dev-noisy``, ``real-dev-lidar``, ``real-dev-lidar-noisy``: the same on real-dev (prednbv;
  frontier too with the LiDAR).
``--planners`` replaces a setting's planners, ``--option KEY=VALUE`` goes to those that take it (as in ``prednbv
benchmark``).
Episodes are saved under OUT/<setting> (a rerun resumes). Prints per setting and planner the means of points seen,
coverage, metres flown, views and collisions, the worst coverage as a ratio to frontier's on the same object, and
for the planners that record a prediction, realised / promised gain (benchmark.md's calibration).

Run: OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_lidar.py --objects rocket-0 tower-0 --jobs 2
"""

import argparse
from pathlib import Path

import numpy as np

from prednbv.analysis.reports import calibration
from prednbv.experiments import SUITES, run_experiments
from prednbv.experiments.arguments import parse_planner_options

SETTINGS = {"lidar": ("paper20-lidar", ("prednbv", "frontier", "oracle", "basic_nbv", "prednbv-paper")),
            "camera": ("paper20", ("prednbv",)),
            "camera-noisy": ("paper20-noisy", ("prednbv",)),
            "lidar-noisy": ("paper20-lidar-noisy", ("prednbv",)),
            "real-dev": ("real-dev", ("prednbv",)),
            "real-dev-noisy": ("real-dev-noisy", ("prednbv",)),
            "real-dev-lidar": ("real-dev-lidar", ("prednbv", "frontier")),
            "real-dev-lidar-noisy": ("real-dev-lidar-noisy", ("prednbv",))}


def experiments(setting: str, objects, seeds, planners=None, options=()):
    suite, default = SETTINGS[setting]
    return [e for e in SUITES[suite].experiments(planners or default, seeds, options) if e.scene.label in objects]


def rows(setting: str, records) -> list[str]:
    frontier = {(r.object_name, r.seed): r.coverage for r in records if r.planner == "frontier"}
    pooled, out = calibration(records), []
    sensor = SUITES[SETTINGS[setting][0]].sensor.label
    for planner in dict.fromkeys(r.planner for r in records):
        mine = [r for r in records if r.planner == planner]
        ratios = [r.coverage / frontier[r.object_name, r.seed] for r in mine if (r.object_name, r.seed) in frontier]
        promised, realised = pooled.get(planner, (np.zeros(0), np.zeros(0)))
        calib = f"{realised.sum() / promised.sum():.2f}" if promised.sum() > 0 else "-"
        mean = {k: np.mean([getattr(r, k) for r in mine]) for k in ("points_seen", "coverage", "distance", "views")}
        out.append(f"| {setting} | {sensor} | {planner} | {len(mine)} | {mean['points_seen']:.0f} | "
                   f"{mean['coverage']:.3f} | {mean['distance']:.1f} | {mean['views']:.1f} | "
                   f"{sum(r.collisions for r in mine)} | {min(ratios) if ratios else float('nan'):.3f} | {calib} |")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", nargs="+", default=["rocket-0", "tower-0", "watercraft-0"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="the seeds (default 0)")
    parser.add_argument("--planners", nargs="+", help="instead of each setting's planners")
    parser.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                        help="a field of the planners' options, as in prednbv benchmark (repeatable)")
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", type=Path, default=Path("runs/bench_lidar"))
    args = parser.parse_args()
    lines = ["| setting | sensor | planner | episodes | points seen | coverage | distance [m] | views | collisions | "
             "worst coverage / frontier's | realised / promised |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for setting in args.settings:
        chosen = experiments(setting, args.objects, args.seeds, args.planners, parse_planner_options(args.option))
        outcome = run_experiments(chosen, args.out / setting, jobs=args.jobs,
                                  title=f"bench_lidar: {setting}")
        lines += rows(setting, outcome.records)
        for error in outcome.errors:
            print(f"error ({setting}): {error}")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
