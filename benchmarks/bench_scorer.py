"""View scoring, measured side by side in one process.

36 paper-ring candidates against a 16 384-point prediction of a procedural airplane (samples of its surface,
what PoinTr outputs), one 640×480 capture already observed, HPR radius 100 × diameter. Hidden-point removal runs
on the whole prediction (the default) and the unobserved visible points inside the image are counted; every row
uses that same point set:
- a plain Python loop of Open3D ``PointCloud.hidden_point_removal`` per candidate, then the in-image test;
- prednbv's ViewScorer, exact (the default: the same visible sets, checked here);
- ViewScorer with the z-buffer visibility option (approximate) and with 3000 points drawn per hull.
Each is also held against the true gain: the unobserved predicted points within the unobserved radius of what the
camera really captures from the candidate (the prediction being the true surface, that is what the view adds).

Run: OMP_NUM_THREADS=2 .venv/bin/python benchmarks/bench_scorer.py
"""

import time

import numpy as np
import open3d as o3d

from prednbv.geometry import look_at
from prednbv.objects import generate
from prednbv.observation import ObservedCloud
from prednbv.planning.views.candidates import ring_candidates
from prednbv.planning.views.scorer import ViewScorer, to_camera, unobserved_mask
from prednbv.scene.scene import Scene
from prednbv.sensors import DepthCamera

N_PRED, REPEAT = 16384, 3


def open3d_loop(prediction, observed, poses, camera, radius):
    """One Open3D HPR call per candidate on the prediction, then the unobserved and in-image tests."""
    unobserved = unobserved_mask(prediction, observed, radius)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(prediction))
    diameter = np.linalg.norm(np.ptp(prediction, axis=0))
    gains = []
    for pose in poses:
        _, visible = cloud.hidden_point_removal(pose[:3, 3], 100 * diameter)
        visible = np.asarray(visible)
        visible = visible[unobserved[visible]]
        cam = to_camera(prediction[visible], pose[None])[0]
        gains.append(int(camera.in_image(cam).sum()))
    return np.array(gains, dtype=float)


def best(fn, repeat=REPEAT):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def setup(name="airplane"):
    scene = Scene(generate(name, seed=0), name=name)
    camera = DepthCamera(640, 480)
    prediction = scene.surface_samples(N_PRED, seed=3)
    c, r = scene.target_center, scene.target_radius
    voxel = float(np.ptp(scene.target.bounds, axis=0).max()) / 100
    observed = ObservedCloud(voxel)
    observed.add(camera.capture(scene, look_at(c + [1.5 * r, 0, 0], c)).target_points)
    return scene, camera, prediction, observed.points, ring_candidates(prediction).poses, voxel


def true_gains(scene, camera, prediction, observed, poses, radius):
    """(K,) unobserved predicted points that a capture from each candidate really sees (within ``radius``)."""
    unobserved = unobserved_mask(prediction, observed, radius)
    return np.array([((~unobserved_mask(prediction, camera.capture(scene, pose).target_points, radius))
                      & unobserved).sum() for pose in poses], dtype=float)


def against_truth(gains, truth) -> str:
    """Markdown cells: sum |gain - true| / sum true, and the true gain of the view the gains rank best / true max."""
    return f"{np.abs(gains - truth).sum() / truth.sum():.3f} | {truth[np.argmax(gains)] / truth.max():.3f}"


def main():
    scene, camera, prediction, observed, poses, voxel = setup()
    t_o3d, g_o3d = best(lambda: open3d_loop(prediction, observed, poses, camera, voxel))
    truth = true_gains(scene, camera, prediction, observed, poses, voxel)
    rows = [("ViewScorer exact HPR (default)", {}), ("ViewScorer z-buffer (option, approximate)",
                                                  {"visibility": "zbuffer"}),
            ("ViewScorer HPR, 3000 points drawn per hull", {"hpr_points": 3000})]
    unobserved = int(unobserved_mask(prediction, observed, voxel).sum())
    print(f"{len(poses)} candidates, {N_PRED}-point prediction, {len(observed)} observed points, "
          f"{unobserved} unobserved predicted points\n")
    print("| scorer | time (s) | speed-up vs Open3D loop | sum abs gain error / sum gain | best view's exact gain "
          "/ max | views kept at τ=0.95 also kept by exact | error vs true gain | best view's true gain / max |")
    print("|---|---|---|---|---|---|---|---|")
    print(f"| Open3D hidden_point_removal loop | {t_o3d:.3f} | 1.0x | 0 | 1 | - | {against_truth(g_o3d, truth)} |")
    keep_o3d = g_o3d >= 0.95 * g_o3d.max()
    for name, kw in rows:
        scorer = ViewScorer(camera, unobserved_radius=voxel, hpr_radius="release", **kw)
        t, s = best(lambda scorer=scorer: scorer.score(prediction, observed, poses))
        g = s.gains
        keep = g >= 0.95 * g.max()
        print(f"| {name} | {t:.3f} | {t_o3d / t:.1f}x | {np.abs(g - g_o3d).sum() / g_o3d.sum():.3f} | "
              f"{g_o3d[np.argmax(g)] / g_o3d.max():.3f} | {int((keep & keep_o3d).sum())}/{int(keep.sum())} | "
              f"{against_truth(g, truth)} |")


if __name__ == "__main__":
    main()
