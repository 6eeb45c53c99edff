"""View scoring and one whole Pred-NBV decision, measured side by side.

Scoring: 36 paper-ring candidates against a 16 384-point prediction of a procedural airplane (what PoinTr
outputs), one view already observed. Compared in one process:
- a plain Python loop of Open3D ``PointCloud.hidden_point_removal`` per candidate (as the authors' release does),
  then the unobserved and in-image tests per candidate;
- prednbv's ViewScorer, exact (hull on all points, the default) and with 3000 points drawn per hull.
Then one whole decision (prediction given, scoring + RRT-Connect paths to all 36 candidates) on the same scene.

Run: OMP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_scorer.py
"""

import time

import numpy as np
import open3d as o3d

from prednbv.objects import generate
from prednbv.planning.candidates import ring_candidates
from prednbv.planning.episode import EpisodeConfig, EpisodeRunner
from prednbv.planning.oracle import OraclePlanner
from prednbv.planning.scorer import ViewScorer, in_image, to_camera, unobserved_mask
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera

N_PRED, REPEAT = 16384, 3


def open3d_loop(prediction, observed, poses, camera, radius):
    """The release's way: one Open3D HPR call per candidate, then per-candidate tests."""
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(prediction))
    unobserved = unobserved_mask(prediction, observed, radius)
    gains = []
    diameter = np.linalg.norm(np.ptp(prediction, axis=0))
    for pose in poses:
        _, visible = cloud.hidden_point_removal(pose[:3, 3], 100 * diameter)
        visible = np.asarray(visible)
        cam = to_camera(prediction[visible], pose[None])[0]
        gains.append(int((in_image(camera, cam) & unobserved[visible]).sum()))
    return np.array(gains, dtype=float)


def best(fn, repeat=REPEAT):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main():
    mesh = generate("airplane", seed=0)
    scene = Scene(mesh, name="airplane")
    camera = DepthCamera(640, 480)
    config = EpisodeConfig(seed=0)
    prediction = scene.surface_samples(N_PRED, seed=3)
    runner = EpisodeRunner(scene, OraclePlanner(prediction), camera, config)
    state = runner.reset()
    observed = state.observed.points
    poses = ring_candidates(prediction).poses
    radius = state.observed.voxel_size

    t_o3d, g_o3d = best(lambda: open3d_loop(prediction, observed, poses, camera, radius))
    exact = ViewScorer(camera, unobserved_radius=radius, hpr_radius="release")
    t_exact, s_exact = best(lambda: exact.score(prediction, observed, poses))
    fast = ViewScorer(camera, unobserved_radius=radius, hpr_radius="release", hpr_points=3000)
    t_fast, s_fast = best(lambda: fast.score(prediction, observed, poses))

    def agreement(g):
        rel = np.abs(g - g_o3d).sum() / g_o3d.sum()
        keep = g >= 0.95 * g.max()
        return rel, int(np.argmax(g) == np.argmax(g_o3d)), keep.sum()

    print(f"{len(poses)} candidates, {N_PRED}-point prediction, {len(observed)} observed points\n")
    print("| scorer | time (s) | speed-up vs Open3D loop | sum abs gain error / sum gain | same best view |")
    print("|---|---|---|---|---|")
    print(f"| Open3D hidden_point_removal loop | {t_o3d:.3f} | 1.0x | 0 | 1 |")
    for name, t, s in (("ViewScorer exact (hull on all points, default)", t_exact, s_exact),
                       ("ViewScorer, 3000 points drawn per hull", t_fast, s_fast)):
        rel, same, _ = agreement(s.gains)
        print(f"| {name} | {t:.3f} | {t_o3d / t:.1f}x | {rel:.3f} | {same} |")

    planner = OraclePlanner(prediction)
    planner.reset(np.random.default_rng(0))
    times = []
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        decision = planner.select(state)
        times.append((time.perf_counter() - t0, decision.timings))
    total, timings = min(times, key=lambda x: x[0])
    print(f"\nWhole decision (36 candidates, {N_PRED}-point prediction, paths to all): {total:.3f} s "
          f"(scoring {timings['scoring']:.3f} s, path planning {timings['path_planning']:.3f} s); "
          f"{int(decision.reachable.sum())}/36 reachable, "
          f"{sum(1 for p in decision.paths if p is not None and len(p.waypoints) > 2)} needed RRT-Connect")


if __name__ == "__main__":
    main()
