"""PoinTr CPU latency at batch 1: whole forward, its stages, and the share of FPS and kNN in it.

FPS and kNN are timed by replaying, on the same tensors, every call the forward makes to them (recorded during one
warm forward). Figures are medians of REPEATS runs after WARMUP runs, all in this process. The kNN table times the
grouper's 2048-point self-kNN with the dense backend (the official computation) and the k-d tree one (the CPU
default, same neighbours), on a unit sphere and on camera views of an airplane resampled as PoinTrCompleter does.

    .venv/bin/python benchmarks/bench_pointr.py            # everything
    .venv/bin/python benchmarks/bench_pointr.py --knn      # only the kNN backends table
"""

import argparse
import statistics
import time

import numpy as np
import torch

import prednbv.completion.pointr as pointr_mod
from prednbv.completion.completer import normalise, resample
from prednbv.completion.losses import chamfer_l1
from prednbv.completion.ops import furthest_point_sample, knn_point
from prednbv.completion.pointr import build_pointr, count_parameters

WARMUP, REPEATS = 3, 7
THREADS = 1
CONFIGS = ("pointr_shapenet55", "pointr_small")
OPS = {"fps": ("furthest_point_sample", "fps"), "knn": ("knn_point", "get_knn_index")}


def median_time(fn, repeats=REPEATS):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def unit_sphere_cloud(n, seed=0):
    pts = np.random.default_rng(seed).normal(size=(1, n, 3))
    return torch.from_numpy((pts / np.linalg.norm(pts, axis=-1, keepdims=True)).astype(np.float32))


def record_op_calls(model, xyz):
    """Run one forward with the FPS/kNN entry points of the model module wrapped; return {kind: [(fn, args)]}."""
    calls = {kind: [] for kind in OPS}
    originals = {}
    for kind, names in OPS.items():
        for name in names:
            fn = originals[name] = getattr(pointr_mod, name)

            def wrapper(*args, _fn=fn, _kind=kind, **kwargs):
                calls[_kind].append((_fn, args, kwargs))
                return _fn(*args, **kwargs)

            setattr(pointr_mod, name, wrapper)
    try:
        model(xyz)
    finally:
        for name, fn in originals.items():
            setattr(pointr_mod, name, fn)
    return calls


def stage_times(model, xyz):
    """Median time of each named stage, run in sequence on the stage outputs."""
    base = model.base_model
    coor, f, _ = base.forward_grouper(xyz)
    x = base.forward_encoder(coor, f)
    q, coarse = base.forward_query(x)
    q = base.forward_decoder(q, x, coarse, coor)
    return {
        "grouper": median_time(lambda: base.forward_grouper(xyz)),
        "encoder": median_time(lambda: base.forward_encoder(coor, f)),
        "query": median_time(lambda: base.forward_query(x)),
        "decoder": median_time(lambda: base.forward_decoder(q, x, coarse, coor)),
        "fold": median_time(lambda: model.forward_fold(q, coarse)),
    }


def replay(calls):
    start = time.perf_counter()
    for fn, args, kwargs in calls:
        fn(*args, **kwargs)
    return time.perf_counter() - start


def bench_forward(name):
    """Forward and op replays interleaved run by run, so load changes on a shared machine hit both alike."""
    model = build_pointr(name, seed=0).eval()
    xyz = unit_sphere_cloud(2048)
    with torch.inference_mode():
        for _ in range(WARMUP):
            model(xyz)
        calls = record_op_calls(model, xyz)
        runs = {"forward": [], "fps": [], "knn": []}
        for _ in range(REPEATS):
            runs["forward"].append(median_time(lambda: model(xyz), repeats=1))
            for kind in OPS:
                runs[kind].append(replay(calls[kind]))
        stages = stage_times(model, xyz)
    share = statistics.median((f + k) / t for t, f, k in zip(runs["forward"], runs["fps"], runs["knn"], strict=True))
    times = {k: statistics.median(v) for k, v in runs.items()}
    return model, times, share, {k: len(v) for k, v in calls.items()}, stages


def bench_fps_backends():
    xyz = unit_sphere_cloud(2048)
    numpy_s = median_time(lambda: furthest_point_sample(xyz, 512, backend="numpy"))
    torch_s = median_time(lambda: furthest_point_sample(xyz, 512, backend="torch"))
    return numpy_s, torch_s


def partial_view_cloud(num_input=2048, resolution=(320, 240)):
    """A depth-camera view of a procedural airplane, normalised and resampled as PoinTrCompleter does."""
    from prednbv.geometry import look_at
    from prednbv.scene.build import make_scene
    from prednbv.sensors import DepthCamera

    scene = make_scene("airplane", seed=0)
    eye = scene.target_center + 2.0 * scene.target_radius * np.array([1.0, 0.5, 0.4])
    frame = DepthCamera(*resolution, fov_deg=60, max_range=1e4).capture(scene, look_at(eye, scene.target_center))
    points = frame.target_points
    return len(points), torch.from_numpy(resample(normalise(points)[0], num_input))[None]


def bench_knn_backends():
    """Grouper-sized self-kNN (2048 x 2048, k = 16): dense top-k vs the k-d tree path, on three inputs."""
    inputs = {"unit sphere": unit_sphere_cloud(2048)}
    for resolution in ((320, 240), (48, 36)):
        n, cloud = partial_view_cloud(resolution=resolution)
        inputs[f"camera view, {n} points {'FPS' if n > 2048 else 'tiled'} to 2048"] = cloud
    rows = []
    for name, xyz in inputs.items():  # the backends interleaved run by run, so load changes hit both alike
        runs = {b: [] for b in ("dense", "kdtree")}
        for _ in range(WARMUP + REPEATS):
            for b in runs:
                runs[b].append(median_time(lambda b=b, x=xyz: knn_point(16, x, x, backend=b), repeats=1))
        rows.append((name, *(statistics.median(runs[b][WARMUP:]) for b in runs)))
    return rows


def print_knn_table():
    print("| self-kNN 2048 x 2048, k = 16, batch 1 | dense (ms) | kdtree (ms, CPU default) | speed-up |")
    print("|---|---|---|---|")
    for name, dense_s, kd_s in bench_knn_backends():
        print(f"| {name} | {dense_s * 1e3:.1f} | {kd_s * 1e3:.1f} | {dense_s / kd_s:.2f}x |")


def bench_train_step(name, batch=4, gt_points=8192):
    model = build_pointr(name, seed=0).train()
    opt = torch.optim.AdamW(model.parameters(), lr=5e-4, weight_decay=5e-4)
    rng = np.random.default_rng(1)
    xyz = torch.from_numpy(rng.normal(size=(batch, 2048, 3)).astype(np.float32))
    gt = torch.from_numpy(rng.normal(size=(batch, gt_points, 3)).astype(np.float32))

    def step():
        coarse, fine = model(xyz)
        loss = chamfer_l1(coarse, gt) + chamfer_l1(fine, gt)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    step()
    return batch / median_time(step, repeats=3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--knn", action="store_true", help="only the kNN backends table")
    args = parser.parse_args()
    # One intra-op thread: on a shared 2-core machine, a second OpenMP thread mostly waits for a busy core.
    torch.set_num_threads(THREADS)
    if args.knn:
        print_knn_table()
        return
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, batch 1, 2048 input points, float32, "
          f"median of {REPEATS} after {WARMUP} warm-up runs; the share is the median of per-run ratios\n")
    print("| config | params total | params used | forward (ms) | grouper | encoder | query | decoder | fold "
          "| FPS (ms, calls) | kNN (ms, calls) | (FPS+kNN)/forward |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in CONFIGS:
        model, ops, share, ncalls, stages = bench_forward(name)
        total = ops["forward"]
        counts = count_parameters(model)
        st = " | ".join(f"{stages[s] * 1e3:.1f}" for s in ("grouper", "encoder", "query", "decoder", "fold"))
        print(f"| {name} | {counts.total:,} | {counts.used:,} | {total * 1e3:.1f} | {st} "
              f"| {ops['fps'] * 1e3:.1f} ({ncalls['fps']}) | {ops['knn'] * 1e3:.1f} ({ncalls['knn']}) "
              f"| {share:.1%} |")
    numpy_s, torch_s = bench_fps_backends()
    print("\n| FPS 2048 -> 512, batch 1 | ms | ratio torch/numpy |")
    print("|---|---|---|")
    print(f"| numpy backend (CPU default) | {numpy_s * 1e3:.1f} | {torch_s / numpy_s:.2f} |")
    print(f"| torch backend (GPU default) | {torch_s * 1e3:.1f} | 1.00 |\n")
    print_knn_table()
    print("\n| training step (forward, Chamfer-L1 coarse+fine vs 8192 gt points, backward, AdamW) | samples/s |")
    print("|---|---|")
    for threads in (1, 2):
        torch.set_num_threads(threads)
        print(f"| pointr_small, batch 4, {threads} thread(s) | {bench_train_step('pointr_small'):.2f} |")


if __name__ == "__main__":
    main()
