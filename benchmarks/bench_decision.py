"""One whole Pred-NBV decision: 36 ring candidates scored against a 16 384-point prediction plus their paths,
for the paper preset and the robust default side by side (the default also scores the map's target frontiers).

The prediction is given (samples of the procedural airplane's surface, as PoinTr outputs; an oracle-style
planner so the completer's time is not counted), the state is an episode's first step (one 640×480 capture
in the OctoMap and the observed cloud). Paths go only to the candidates that can win (``plan_winners``: the views
with at least τ of the best reachable gain): straight segments checked for them at once, RRT-Connect only for
blocked ones. Median of RUNS decisions per setting, in one process.

Run: OMP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_decision.py
"""

import time
from dataclasses import replace

import numpy as np

from prednbv.objects import generate
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
from prednbv.planning.oracle import OraclePlanner
from prednbv.planning.prednbv_planner import PredNBVOptions
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera

N_PRED, RUNS = 16384, 5


def main():
    scene = Scene(generate("airplane", seed=0), name="airplane")
    prediction = scene.surface_samples(N_PRED, seed=3)
    t0 = time.perf_counter()
    state = EpisodeRunner(scene, OraclePlanner(prediction), DepthCamera(640, 480), EpisodeConfig(seed=0)).reset()
    print(f"episode reset (first capture + map insert): {time.perf_counter() - t0:.2f} s; "
          f"{len(state.observed)} observed points\n")
    print("| visibility | decision median (s) | scoring (s) | paths (s) | paths found / candidates | RRT paths |")
    print("|---|---|---|---|---|---|")
    for name, options in (("paper preset (exact HPR)", PredNBVOptions.paper()),
                          ("default (robust: hybrid gain, HPR on 3000 points)", PredNBVOptions()),
                          ("paper preset, z-buffer (option)", replace(PredNBVOptions.paper(), visibility="zbuffer"))):
        planner = OraclePlanner(prediction, options)
        planner.reset(np.random.default_rng(0))
        runs = []
        for _ in range(RUNS):
            t = time.perf_counter()
            decision = planner.select(state)
            runs.append((time.perf_counter() - t, decision.timings["scoring"], decision.timings["path_planning"]))
        total, scoring, paths = np.median(np.array(runs), axis=0)
        rrt = sum(1 for p in decision.paths if p is not None and len(p.waypoints) > 2)
        print(f"| {name} | {total:.3f} | {scoring:.3f} | {paths:.3f} | {int(decision.reachable.sum())}/"
              f"{len(decision.reachable)} | {rrt} |")
    every_candidate(state, prediction, decision)


def every_candidate(state, prediction, decision):
    """Side by side: paths to all 36 candidates (what a decision planned before plan_winners)."""
    obstacles = np.concatenate([state.observed.points, prediction])
    runs = []
    for _ in range(RUNS):
        t = time.perf_counter()
        paths = state.path_planner(obstacles).plan_many(state.position, decision.candidates[:, :3, 3],
                                                        state.plan_time)
        runs.append(time.perf_counter() - t)
    found = sum(p is not None for p in paths)
    print(f"\npaths to every candidate instead (median of {RUNS}): {np.median(runs):.3f} s, {found}/{len(paths)} found")


if __name__ == "__main__":
    main()
