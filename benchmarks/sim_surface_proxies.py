"""Could one capture tell that the surface is in? Captures replayed exactly, stop rules on surface proxies simulated.

A capture depends only on its pose and the sensor's random stream (``episode_seeds``, from the episode's
seed), so every capture of a recorded episode is rebuilt from the record's poses without the planner; the
rebuilt cloud's size is checked against the record at every step. Per capture it computes proxies of the new
surface: ``near<k>``, the new points farther than k voxels from every point seen before (``near2`` is the record's
``new_surface``), and ``cells<k>``, the new cells of edge k × the coverage radius holding a point. A rule "stop at the
first capture whose proxy is below θ × the points seen" (besides the episode's own stop, so it only truncates) is
then exact on the recorded episodes, and so is an oracle's stop at the first capture within 1 % of frontier's
coverage (or at the episode's own, if lower): the most a stop rule could save. Per suite folder, rule and θ: mean
points seen / frontier's, the worst coverage / frontier's, the episodes below 0.97x, the mean distance /
frontier's.

Run: .venv/bin/python benchmarks/sim_surface_proxies.py runs/s7d_p20 runs/s7d_rd [--planner default]
"""

import argparse
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from prednbv.experiments.config import Experiment
from prednbv.observation import ObservedCloud, pack_voxel_keys, voxel_keys
from prednbv.planning.episode import EpisodeRecord, episode_seeds

NEAR = (1, 2, 3)
CELLS = (1, 2)
SHARES = (0.002, 0.004, 0.01, 0.02)


def replay(record: EpisodeRecord) -> list[dict]:
    """Per capture of ``record``: its coverage and distance, the points seen, and the surface proxies."""
    experiment = Experiment.from_json(record.experiment)
    scene, sensor, c = experiment.scene.build(), experiment.sensor.build(), record.config
    rng = np.random.default_rng(episode_seeds(c["seed"])[0])  # the episode's sensor stream
    cloud, rows = ObservedCloud(c["voxel_size"]), []
    for step in record.steps:
        before = len(cloud)
        cloud.add(sensor.capture(scene, step.pose, rng).target_points)
        if len(cloud) != step.points_seen:
            raise SystemExit(f"{record.object_name} s{record.seed} step {step.step}: replay saw {len(cloud)} points, "
                             f"the record {step.points_seen}; it ran with other code or on another machine")
        old, new = cloud.points[:before], cloud.points[before:]
        far = cKDTree(old).query(new, k=1)[0] if before and len(new) else np.full(len(new), np.inf)
        row = dict(points=len(cloud), coverage=step.coverage, distance=step.distance)
        row |= {f"near{k}": int(np.sum(far > k * c["voxel_size"])) for k in NEAR}
        for k in CELLS:
            edge = k * c["coverage_radius"]
            seen = np.unique(pack_voxel_keys(voxel_keys(old, edge))) if before else np.zeros(0, np.int64)
            added = np.unique(pack_voxel_keys(voxel_keys(new, edge))) if len(new) else np.zeros(0, np.int64)
            row[f"cells{k}"] = int(np.sum(~np.isin(added, seen)))
        rows.append(row)
    return rows


def simulate(episodes, proxy: str | None, share: float) -> str:
    """'points / worst coverage / below 0.97x / distance' (ratios to frontier) when each episode stops at its first
    capture after the start whose ``proxy`` is below ``share`` × the points seen (None: the recorded stops;
    'oracle': the first capture with ``share`` × frontier's coverage, or the episode's last coverage)."""
    ratios = []
    for rows, frontier in episodes:
        if proxy == "oracle":
            goal = min(share * frontier.coverage, rows[-1]["coverage"])
            stop = next(t for t, row in enumerate(rows) if row["coverage"] >= goal)
        else:
            stop = next((t for t in range(1, len(rows)) if proxy and rows[t][proxy] < share * rows[t]["points"]),
                        len(rows) - 1)
        last = rows[stop]
        ratios.append((last["points"] / frontier.points_seen, last["coverage"] / frontier.coverage,
                       last["distance"] / frontier.distance))
    points, coverage, distance = np.array(ratios).T
    return f"{points.mean():.3f} / {coverage.min():.3f} / {int(np.sum(coverage < 0.97))} / {distance.mean():.3f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+")
    parser.add_argument("--planner", default="default", help="the label of the episodes to replay")
    args = parser.parse_args()
    suites = {}
    for folder in args.folders:
        suites[folder] = [(replay(EpisodeRecord.load(path)),
                           EpisodeRecord.load(path.with_name(path.name.replace(args.planner, "frontier", 1))))
                          for path in sorted(Path(folder, "episodes").glob(f"*/{args.planner}-s*.json"))]
    print(f"| rule | {' | '.join(f'{f} ({len(e)})' for f, e in suites.items())} |")
    print(f"|---|{'---|' * len(suites)}")
    print(f"| the recorded stops | {' | '.join(simulate(e, None, 0) for e in suites.values())} |")
    print(f"| an oracle's stop at 0.99x frontier's coverage | "
          f"{' | '.join(simulate(e, 'oracle', 0.99) for e in suites.values())} |")
    for proxy in [f"near{k}" for k in NEAR] + [f"cells{k}" for k in CELLS]:
        for share in SHARES:
            cells = " | ".join(simulate(e, proxy, share) for e in suites.values())
            print(f"| {proxy} < {share:g} x points seen, once | {cells} |")


if __name__ == "__main__":
    main()
