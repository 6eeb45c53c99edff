"""One whole Pred-NBV decision: 36 ring candidates scored against a 16 384-point prediction plus their paths,
for the paper preset, the robust default and the tour (``prednbv-tour``: the rings and a lattice, ~110 views) side
by side (the default also scores the map's target frontiers, by lines of sight; the rows after it score them by
hidden-point removal, as before).

The prediction is given (samples of the procedural airplane's surface, as PoinTr outputs; an oracle-style
planner so the completer's time is not counted), the state is an episode's first step (one 640×480 capture
in the OctoMap and the observed cloud). Paths go only to the candidates that can win (``plan_winners``: the views
with at least τ of the best reachable gain): straight segments checked for them at once, RRT-Connect only for
blocked ones, and only while a blocked view's straight-line distance (a lower bound of its path) beats the
cheapest path found. Median of RUNS decisions per setting, in one process (each with an empty step cache), after a
first decision that sets the robust default's trust below 1 (so its decisions score the map's frontiers too, as every
later step does). The map's frontier box is labelled by OctoMap only where a label can have changed since the last
decision (``OccupancyMap.grid_labels``), as in an episode after its first step; the default's first decision on a
new map (every voxel of the box asked, as every decision did before) is its own row.
Side by side: the hulls in one thread (``scorer.HULL_THREADS = 1``, the loop before), and RRT-Connect for every
eligible view (what ``plan_winners`` planned before it skipped runs that cannot win).

Every row also gives its decision over the default's (same hull threads, same process). The tour's rows: its
former defaults (the preset 'shortest'), its ``veto-latency`` preset (hulls on 1500 points, the default's 3000;
the map's veto of predicted points in space seen empty; the latency order) and its defaults (that with the rate
order: a third plan, the cover picked per metre of each leg).

Run: OMP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_decision.py [--tour-only] [--rounds N]
(``--tour-only``: the default's and the tour's rows only, N rounds of them one after another)
"""

import argparse
import copy
import time
from dataclasses import replace

import numpy as np

from prednbv.objects import generate
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
from prednbv.planning.mapping.occupancy import OccupancyMap
from prednbv.planning.prednbv import MapGainOptions, PredNBVOptions
from prednbv.planning.prednbv.cache import StepCache
from prednbv.planning.prednbv.oracle import FixedCompleter, OraclePlanner
from prednbv.planning.prednbv.tour import TourPlanner
from prednbv.planning.prednbv.tour_options import TourOptions
from prednbv.planning.views import scorer
from prednbv.planning.views.selection import eligible
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera

N_PRED, RUNS = 16384, 5
DEFAULT = "default (robust: hybrid gain, the map's frontiers by lines of sight)"
TOURS = (("prednbv-tour, preset shortest (rings + lattice, set cover of predicted and frontier targets, shortest "
          "tour)", TourOptions()),
         ("prednbv-tour, preset veto-latency (veto, latency order, hulls on 1500 points)", TourOptions.veto_latency()),
         ("prednbv-tour (defaults: veto, rate order, hulls on 1500 points)", TourOptions.veto_rate()))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tour-only", action="store_true", help="the default's and the tour's rows only")
    parser.add_argument("--rounds", type=int, default=1, help="with --tour-only: rounds of those rows")
    args = parser.parse_args()
    scene = Scene(generate("airplane", seed=0), name="airplane")
    prediction = scene.surface_samples(N_PRED, seed=3)
    t0 = time.perf_counter()
    runner = EpisodeRunner(scene, OraclePlanner(prediction), DepthCamera(640, 480), EpisodeConfig(seed=0))
    state = runner.reset()
    print(f"episode reset (first capture + map insert): {time.perf_counter() - t0:.2f} s; "
          f"{len(state.observed)} observed points\n")
    print("| planner | hull threads | decision median (s) | / default's | scoring (s) | paths (s) | "
          "paths found / candidates | RRT runs |")
    print("|---|---|---|---|---|---|---|---|")
    if args.tour_only:
        for _ in range(args.rounds):
            reference = decide(DEFAULT, PredNBVOptions(), state, prediction)[1]
            for name, options in TOURS:
                decide(name, options, state, prediction, reference=reference)
        return
    settings = (("paper preset (exact HPR)", PredNBVOptions.paper()),
                (DEFAULT, PredNBVOptions()),
                ("default, the map's frontiers by HPR on 3000 points (option; the default before)",
                 PredNBVOptions(map_gain=MapGainOptions(visibility="hpr"))),
                ("default, the map's frontiers by exact HPR (option)",
                 PredNBVOptions(map_gain=MapGainOptions(visibility="hpr", hpr_points=None))),
                ("paper preset, z-buffer (option)", replace(PredNBVOptions.paper(), visibility="zbuffer"))) + TOURS
    threads, decisions, medians = scorer.HULL_THREADS, {}, {}
    for name, options in settings:
        for scorer.HULL_THREADS in sorted({threads, 1}, reverse=True):
            decisions[name], medians[name, scorer.HULL_THREADS] = decide(
                name, options, state, prediction, reference=medians.get((DEFAULT, scorer.HULL_THREADS)))
    scorer.HULL_THREADS = threads
    decide("default, its first decision on a new map (every voxel of the frontier box asked)", PredNBVOptions(),
           state, prediction, new_map=lambda: replace(state, occupancy=fresh_map(state.occupancy, [runner.frame])))
    episode_decisions(scene, prediction)
    every_candidate(state, prediction, decisions[settings[1][0]])


def fresh_map(occupancy, frames):
    """A new map holding ``frames``, like ``occupancy`` after those captures but with no labels cached."""
    fresh = OccupancyMap(occupancy.resolution, occupancy.max_free_range)
    for frame in frames:
        fresh.insert(frame)
    return fresh


def episode_decisions(scene, prediction, steps=8):
    """The default's decisions along an episode (a 16 384-point prediction, up to ``steps`` views), each timed on
    the episode's map (labels cached by the decisions before) and, by a copy of the planner, on a new map holding
    the same captures (every voxel of the frontier box asked)."""
    runner = EpisodeRunner(scene, OraclePlanner(prediction), DepthCamera(640, 480),
                           EpisodeConfig(seed=0, max_steps=steps))
    planner = OraclePlanner(prediction, PredNBVOptions())
    planner.reset(np.random.default_rng(0))
    runner.reset()
    frames, runs = [runner.frame], {"cached": [], "new map": []}
    while not runner.done:
        fresh = replace(runner.state, occupancy=fresh_map(runner.state.occupancy, frames))
        for name, state, twin in (("new map", fresh, copy.deepcopy(planner)), ("cached", runner.state, planner)):
            t = time.perf_counter()
            decision = twin.select(state)
            runs[name].append(time.perf_counter() - t)
        if runner.step(decision) is not None:
            frames.append(runner.frame)
    print(f"\nthe default's {len(runs['cached'])} decisions of an episode (s, step by step): "
          f"{np.round(runs['cached'], 3).tolist()} on the episode's map, median {np.median(runs['cached']):.3f}; "
          f"{np.round(runs['new map'], 3).tolist()} on a new map of the same captures, "
          f"median {np.median(runs['new map']):.3f}")


def decide(name, options, state, prediction, new_map=None, reference=None):
    """Print one row: RUNS decisions of ``options`` on ``state`` after a first one; return the last decision and
    the median seconds.
    new_map : if given, called (untimed) before each timed decision for the state it decides on.
    reference : the default's median seconds, for the ratio column (None: this row is the default's, or none)."""
    planner = TourPlanner(FixedCompleter(prediction), options) if isinstance(options, TourOptions) else \
        OraclePlanner(prediction, options)
    planner.reset(np.random.default_rng(0))
    planner.select(state)  # the first decision: the robust default's later ones score the map's frontiers too
    runs = []
    for _ in range(RUNS):
        planner.cache = StepCache()  # every timed decision computes its step's values itself
        timed = new_map() if new_map else state
        t = time.perf_counter()
        decision = planner.select(timed)
        runs.append((time.perf_counter() - t, decision.timings["scoring"], decision.timings["path_planning"]))
    total, scoring, paths = np.median(np.array(runs), axis=0)
    rrt = sum(1 for p in decision.paths if p is not None and len(p.waypoints) > 2)
    ratio = f"{total / reference:.2f}" if reference else ("1.00" if name == DEFAULT else "")
    print(f"| {name} | {scorer.HULL_THREADS} | {total:.3f} | {ratio} | {scoring:.3f} | {paths:.3f} | "
          f"{int(decision.reachable.sum())}/{len(decision.reachable)} | {rrt} |", flush=True)
    return decision, total


def every_candidate(state, prediction, decision):
    """Side by side: RRT-Connect for every eligible view of the default's last decision (``plan_winners`` before
    it skipped runs that cannot win), and paths to all 36 candidates (before ``plan_winners``)."""
    obstacles = np.concatenate([state.observed.points, prediction])
    goals = decision.candidates[:, :3, 3]
    for name, chosen in (("every eligible view (tau 0.6)", eligible(decision.gains, np.ones(len(goals), bool),
                                                                    "paper", 0.6)),
                         ("every candidate", np.ones(len(goals), bool))):
        runs = []
        for _ in range(RUNS):
            t = time.perf_counter()
            paths = state.path_planner(obstacles).plan_many(state.position, goals[chosen], state.plan_time)
            runs.append(time.perf_counter() - t)
        found = sum(p is not None for p in paths)
        print(f"\npaths to {name} (median of {RUNS}): {np.median(runs):.3f} s, {found}/{len(paths)} found")


if __name__ == "__main__":
    main()
