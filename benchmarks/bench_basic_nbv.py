"""One ``basic_nbv`` decision beside one ``frontier`` decision on the same state (an episode's first step).

The state: the procedural airplane (seed 0), one 640×480 capture in the OctoMap (the episode's default map
resolution, extent / 50) and the observed cloud. Each planner decides RUNS times in one process (the first run
warms caches and is dropped); the table gives medians, split into scoring and path planning, and the ratio of
the two planners' decision times. ``basic_nbv`` runs with its defaults (12 views, near-target unknown voxels,
distances scaled to the object) and with the release's settings (144 views, every unknown voxel, 17 m / 10 m /
1 m / 2 m).

Run: OMP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_basic_nbv.py
"""

import time

import numpy as np

from prednbv.objects import generate
from prednbv.planning.baselines.basic_nbv import BasicNBVOptions, BasicNBVPlanner
from prednbv.planning.baselines.frontier import FrontierPlanner
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera

RUNS = 6


def decide(planner, state) -> tuple[np.ndarray, object]:
    """Median (3,) [total, scoring, path planning] seconds of RUNS - 1 decisions, and the last decision."""
    planner.reset(np.random.default_rng(0))
    runs = []
    for _ in range(RUNS):
        t = time.perf_counter()
        decision = planner.select(state)
        timings = decision.timings
        runs.append((time.perf_counter() - t, timings.get("scoring", 0.0), timings.get("path_planning", 0.0)))
    return np.median(np.array(runs[1:]), axis=0), decision


def main():
    scene = Scene(generate("airplane", seed=0), name="airplane")
    state = EpisodeRunner(scene, FrontierPlanner(), DepthCamera(640, 480), EpisodeConfig(seed=0)).reset()
    print(f"airplane: extent {np.ptp(scene.target.bounds, axis=0).max():.1f} m, map voxel "
          f"{state.occupancy.resolution:.3f} m, {len(state.observed)} observed points\n")
    print("| planner | views | decision median (s) | scoring (s) | paths (s) | / frontier |")
    print("|---|---|---|---|---|---|")
    rows = [("frontier", FrontierPlanner()), ("basic_nbv (default)", BasicNBVPlanner()),
            ("basic_nbv (release)", BasicNBVPlanner(BasicNBVOptions.release()))]
    medians = {name: decide(planner, state)[0] for name, planner in rows}
    for name, planner in rows:
        total, scoring, paths = medians[name]
        print(f"| {name} | {len(planner.candidates(state))} | {total:.3f} | {scoring:.3f} | {paths:.3f} | "
              f"{total / medians['frontier'][0]:.2f} |")

if __name__ == "__main__":
    main()
