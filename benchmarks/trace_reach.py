"""A Pred-NBV episode decision by decision: why candidates are unreachable, and what the reachable ones would add.

Reruns the experiment a saved episode holds and, before every decision, plans a path to every one of the
candidates (the planner itself plans only those that can win, so its record's ``reachable`` is a lower bound), and
sorts each unreachable one by the first check it fails: outside the flight box; within the safety radius of an
occupied voxel; within it of the target's observed or predicted points (the path planner's obstacles); in the
inspection box (grown by the safety radius) but not observed free; or valid but with no path found. It prints the
prediction's rings (centre, d_max, z-range, radii, heights) against the target's true box, and per decision the
counts and the chosen view; with ``--added`` also the new-surface points a capture at each candidate would add
(true meshes, the episode's sensor), reachable or not.

Run: OMP_NUM_THREADS=1 PYTHONPATH=src .venv/bin/python benchmarks/trace_reach.py EPISODE.json [--added]
     [--option KEY=VALUE ...]   (planner options replaced before the rerun)
"""

import argparse
import json
from dataclasses import replace

import numpy as np
import yaml

from prednbv.experiments.config import Experiment
from prednbv.experiments.runner import build, fly
from prednbv.observation import new_surface
from prednbv.planning.mapping.paths import PathPlanner

CHECKS = ("box", "occupied", "points", "unknown", "no path")


def planner_for(planner, state) -> PathPlanner:
    """The decision's path planner (its obstacles and boxes) with a fixed seed, so the episode's stream is left
    alone."""
    prediction = planner.predict(state).points
    obstacles = np.concatenate([state.observed.points, prediction]) if planner.options.prediction_obstacles \
        else state.observed.points
    box = None if state.inspection_box is None else state.inspection_box + [[-state.safety_radius],
                                                                             [state.safety_radius]]
    return PathPlanner(state.occupancy, obstacles, state.bounds, state.safety_radius, state.unknown_traversable,
                       seed=0, keep_free=state.position, known_only_box=box)


def failures(paths: PathPlanner, start: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """(K,) the first check each goal fails (an index into CHECKS, len(CHECKS): reachable)."""
    first = np.full(len(goals), len(CHECKS))
    inside = np.all((goals >= paths.bounds[0]) & (goals <= paths.bounds[1]), axis=1)
    first[~inside] = 0
    for code, check in ((1, paths._checks[0]), (2, paths._checks[1])):
        open_ = first == len(CHECKS)
        first[open_ & ~check.clear(goals)] = code
    open_ = first == len(CHECKS)
    first[open_ & ~paths.valid(goals)] = 3
    for k, path in enumerate(paths.plan_many(start, goals, 0.6)):
        if first[k] == len(CHECKS) and path is None:
            first[k] = 4
    return first


def rings(planner, state, scene) -> str:
    points = planner.predict(state).points
    c = points.mean(axis=0)
    d_max = np.linalg.norm(points - c, axis=1).max()
    z = np.ptp(points[:, 2])
    lo, hi = scene.target.bounds
    return (f"prediction: centre {c.round(1).tolist()}, d_max {d_max:.1f}, z-range {z:.1f} -> rings r "
            f"{1.5 * d_max:.1f} at z {c[2]:.1f}, r {1.2 * d_max:.1f} at z {c[2] + 0.25 * z:.1f} / "
            f"{max(c[2] - 0.25 * z, state.bounds[0, 2]):.1f}; true box {lo.round(1).tolist()} - "
            f"{hi.round(1).tolist()}; flight floor {state.bounds[0, 2]:.1f}, safety {state.safety_radius:.2f}")


def traced(setup, added: bool, log: list) -> None:
    planner, select = setup.planner, setup.planner.select

    def logged(state):
        poses = planner.candidates(state)
        first = failures(planner_for(planner, state), state.position, poses[:, :3, 3])
        decision = select(state)
        counts = ", ".join(f"{name} {int((first == i).sum())}" for i, name in enumerate(CHECKS))
        line = (f"decision {state.step + 1}: reachable {int((first == len(CHECKS)).sum())}/{len(poses)} "
                f"(record {int(decision.reachable.sum())}); unreachable by: {counts}; chose {decision.index}")
        if state.step == 0:
            log.append(rings(planner, state, setup.scene))
        if added:
            line += "\n    " + added_by_ring(np.array([new_surface_at(setup, state, pose) for pose in poses]),
                                         first == len(CHECKS))
        log.append(line)
        return decision

    planner.select = logged


def added_by_ring(gain: np.ndarray, reachable: np.ndarray) -> str:
    """The new surface each (K,) candidate's capture would add, best first, reachable and not, and each ring's
    best (K = 3 rings of 12)."""
    rings = " ".join(f"{gain[r:r + 12][reachable[r:r + 12]].max(initial=0)}/"
                     f"{gain[r:r + 12][~reachable[r:r + 12]].max(initial=0)}" for r in (0, 12, 24))
    return (f"new surface per view, reachable: {np.sort(gain[reachable])[::-1][:8].tolist()}; unreachable: "
            f"{np.sort(gain[~reachable])[::-1][:8].tolist()}; per ring (centre, upper, lower) best reachable / "
            f"unreachable: {rings}")


def new_surface_at(setup, state, pose) -> int:
    """New-surface points a noise-free capture at ``pose`` would add to ``state``'s observed cloud."""
    frame = setup.sensor.capture(setup.scene, pose, np.random.default_rng(0))
    observed = state.observed.copy()
    before = len(observed)
    observed.add(frame.target_points)
    return int(new_surface(observed, before, 2 * state.observed.voxel_size))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("episode", help="a saved episode (its experiment is rerun)")
    parser.add_argument("--added", action="store_true", help="also what a capture at each candidate would add")
    parser.add_argument("--option", action="append", default=[], help="KEY=VALUE planner option")
    args = parser.parse_args()
    experiment = Experiment.from_json(json.loads(open(args.episode).read())["experiment"])
    if args.option:
        changed = tuple((k, yaml.safe_load(v)) for k, v in (o.split("=", 1) for o in args.option))
        experiment = replace(experiment, planner=replace(experiment.planner,
                                                         options=tuple(experiment.planner.options) + changed))
    setup = build(experiment)
    log: list = []
    traced(setup, args.added, log)
    record = fly(experiment, setup)
    print("\n".join(log))
    for s in record.steps:
        print(f"  view {s.step}: at {s.pose[:3, 3].round(1).tolist()}, {s.path_length:.1f} m, new surface "
              f"{s.new_surface}, coverage {s.coverage:.3f}")
    print(f"stop: {record.stop_reason}\ncoverage {record.coverage:.4f}, points {record.points_seen}, "
          f"{record.distance:.1f} m, {record.views} views")


if __name__ == "__main__":
    main()
