"""Which estimate of the map's frontier gain predicts what a capture adds? Measured side by side in one process.

On the first steps of default Pred-NBV episodes (shipped completer; the objects and seeds below include the
collapses of benchmarks/HISTORY.md), each of the 36 candidates of a decision is scored three ways, the frontier
baseline's target-weighted frontier voxels in view:
- hidden-point removal over the observed cloud and the frontier voxels, exact (the frontier baseline's gain);
- the same with 3000 points drawn per hull (``frontier_hpr_points=3000``);
- lines of sight through the map's occupied voxels (``frontier_visibility='rays'``).
The truth is what the view really adds: the sensor captures from every candidate and the new observed points are
counted. Per estimator: Spearman's rank correlation with the truth over the 36 candidates, the truth of the
estimator's best view as a share of the best truth, and the scoring time (the frontier voxels found once, shared).

Run: OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_map_gain.py [--steps 6]
"""

import argparse
import copy
import time

import numpy as np
from scipy.stats import spearmanr

from prednbv.experiments import suite
from prednbv.experiments.runner import build
from prednbv.planning.baselines.frontier import FrontierPlanner
from prednbv.planning.episode import EpisodeRunner

STATES = (("paper20", "rocket-0", 1), ("paper20", "watercraft-0", 1), ("paper20", "airplane-0", 0),
          ("paper20", "tower-3", 0), ("real-dev", "bottle", 1), ("real-dev", "spot", 1), ("real-dev", "panda_arm", 1))
ESTIMATORS = (("exact HPR (frontier baseline)", FrontierPlanner(hpr_points=None)),
              ("HPR on 3000 points", FrontierPlanner(hpr_points=3000)),
              ("lines of sight", FrontierPlanner(visibility="rays")))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6, help="decisions measured per episode")
    args = parser.parse_args()
    rows = {name: [] for name, _ in ESTIMATORS}
    for suite_name, name, seed in STATES:
        for row in episode_rows(suite_name, name, seed, args.steps):
            for estimator, figures in row.items():
                rows[estimator].append(figures)
    print(f"\n{sum(len(r) for r in rows.values()) // len(rows)} decisions of {len(STATES)} episodes\n")
    print("| estimator | rank correlation with the truth (mean; min) | best view's truth / best truth (mean; min) "
          "| scoring (s, mean) |")
    print("|---|---:|---:|---:|")
    for estimator, figures in rows.items():
        rho, top, seconds = np.array(figures).T
        print(f"| {estimator} | {rho.mean():.2f}; {rho.min():.2f} | {top.mean():.2f}; {top.min():.2f} "
              f"| {seconds.mean():.3f} |")


def episode_rows(suite_name, name, seed, steps):
    """Per decision of the default planner's episode: {estimator: (rho, top share, seconds)}."""
    experiment = next(e for e in suite(suite_name).experiments(["prednbv"], seed + 1)
                      if e.scene.label == name and e.seed == seed)
    setup = build(experiment)
    runner = EpisodeRunner(setup.scene, setup.planner, setup.sensor, setup.config)
    runner.reset()
    out = []
    for step in range(steps):
        decision = setup.planner.select(runner.state)
        if decision.index is None:
            break
        poses, state = decision.candidates, runner.state
        voxels, weights = FrontierPlanner().frontiers(state)
        truth = added_points(runner, poses)
        row = {}
        for estimator, planner in ESTIMATORS:
            t0 = time.perf_counter()
            gains = planner.gains(state, poses, voxels, weights)
            seconds = time.perf_counter() - t0
            row[estimator] = (spearmanr(gains, truth)[0], truth[np.argmax(gains)] / max(truth.max(), 1), seconds)
        print(f"{name} s{seed} step {step}: " + ", ".join(f"{e} {r[0]:.2f}" for e, r in row.items()), flush=True)
        out.append(row)
        runner.step(decision)
        if runner.done:
            break
    return out


def added_points(runner, poses):
    """(K,) the observed points a capture from each pose would add (the sensor's noise drawn afresh per pose)."""
    rng = np.random.default_rng(0)
    return np.array([copy.deepcopy(runner.state.observed).add(runner.sensor.capture(runner.scene, pose, rng)
                                                              .target_points) for pose in poses], dtype=float)


if __name__ == "__main__":
    main()
