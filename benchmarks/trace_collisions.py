"""Trace an episode's collisions: rerun each record with this checkout's code, replay its captures into a fresh
OccupancyMap leg by leg, and say, for every flown leg, how much of it crossed unknown, free and occupied voxels of
the map it was planned in; for a leg that collides, which mesh it came near, and what the map knew there (the
voxels of the true surface within the safety radius of the closest approach: unknown, free or occupied after each
capture, and which captures hit them).

Run: OMP_NUM_THREADS=1 .venv/bin/python benchmarks/trace_collisions.py RECORD.json [RECORD.json ...] [--all-legs]
"""

import argparse
import json
from pathlib import Path

import numpy as np
import trimesh

from prednbv.experiments.config import Experiment
from prednbv.experiments.runner import build, fly
from prednbv.geometry import sample_segments
from prednbv.planning.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap
from prednbv.planning.session import Capture


def rerun(path: Path):
    """(record, setup, frames): the episode of the record at ``path`` flown again, with every capture it took."""
    experiment = Experiment.from_json(json.loads(path.read_text())["experiment"])
    setup, frames = build(experiment), []
    record = fly(experiment, setup, [lambda runner, frame, decision: frames.append(
        Capture(frame.points, frame.labels, frame.origin, frame.misses))])
    return record, setup, frames


def label_counts(labels: np.ndarray) -> str:
    return "/".join(str(int((labels == k).sum())) for k in (UNKNOWN, FREE, OCCUPIED))


def closest_mesh(scene, points: np.ndarray):
    """(distance (N,), mesh label (N,)) of (N, 3) points to the nearest surface of any mesh."""
    import open3d as o3d

    closest = scene.raycaster.compute_closest_points(o3d.core.Tensor(points.astype(np.float32)))
    return (np.linalg.norm(closest["points"].numpy() - points, axis=1),
            closest["geometry_ids"].numpy().view(np.int32).astype(int))


def trace(path: Path, all_legs: bool) -> None:
    record, setup, frames = rerun(path)
    c, scene = record.config, setup.scene
    print(f"{path}: {record.views} views, {record.collisions} collisions (recorded "
          f"{json.loads(path.read_text())['collisions']}), map voxel {c['map_resolution']:.3f} m, safety radius "
          f"{c['safety_radius']:.3f} m, collision clearance {c['collision_clearance']:.3f} m")
    occupancy = OccupancyMap(c["map_resolution"], c["max_free_range"])
    for leg, step in enumerate(record.steps):
        if leg:
            samples, _ = sample_segments(step.waypoints[:-1], step.waypoints[1:], c["map_resolution"] / 4)
            labels = occupancy.labels(samples)
            if step.collisions or all_legs:
                print(f"  leg {leg}: {step.path_length:.1f} m, {len(step.waypoints) - 1} segment(s), samples "
                      f"unknown/free/occupied {label_counts(labels)}, collisions {step.collisions}")
            if step.collisions:
                explain(scene, c, frames[:leg], samples, labels)
        occupancy.insert(frames[leg])


def explain(scene, config, frames, samples, labels) -> None:
    """What the map held where the leg's samples came within the collision clearance of a mesh."""
    distance, mesh = closest_mesh(scene, samples)
    near = distance < config["collision_clearance"]
    worst = int(np.argmin(distance))
    print(f"    nearest approach {distance[worst]:.3f} m at {samples[worst].round(2).tolist()} to mesh "
          f"{mesh[worst]} ({'target' if mesh[worst] == 0 else 'obstacle'}); {near.sum()} samples within the "
          f"clearance, their labels unknown/free/occupied {label_counts(labels[near])}")
    surface, _ = trimesh.sample.sample_surface(scene.meshes[mesh[worst]], 200_000, seed=0)
    surface = surface[np.linalg.norm(surface - samples[worst], axis=1) < config["safety_radius"]]
    voxels = np.unique(np.floor(surface / config["map_resolution"]).astype(np.int64), axis=0)
    centres = (voxels + 0.5) * config["map_resolution"]
    replay = OccupancyMap(config["map_resolution"], config["max_free_range"])
    for k, frame in enumerate(frames):
        replay.insert(frame)
        hit = np.floor(frame.points / config["map_resolution"]).astype(np.int64)
        hits = np.isin(voxels.view([("", voxels.dtype)] * 3), hit.view([("", hit.dtype)] * 3)).sum()
        print(f"    after capture {k} (from {np.round(frame.origin, 1).tolist()}, "
              f"{np.linalg.norm(samples[worst] - frame.origin):.1f} m away): the {len(voxels)} surface voxels "
              f"within the safety radius unknown/free/occupied {label_counts(replay.labels(centres))}, "
              f"hit by this capture {hits}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("records", nargs="+", type=Path)
    parser.add_argument("--all-legs", action="store_true", help="print every leg, not only the colliding ones")
    args = parser.parse_args()
    for path in args.records:
        trace(path, args.all_legs)


if __name__ == "__main__":
    main()
