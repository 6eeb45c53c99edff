"""One completion's wall time, every registered completer side by side in one process, on the real-dev views.

The views are the real-partial table's (one camera and one LiDAR view per real-dev mesh, seed 0). Each completer
completes every view ``--repeats`` times after one warm-up run; the table gives the median and the worst view (each
view's median) and the ratio of medians to PoinTr-C's. ``symmetry`` and ``symmetry_pointr`` are timed as the
planner and ``--veto`` call them: ``complete_many(points, free_space=the view's)``; the others with
``complete(points)``.

    OMP_NUM_THREADS=2 nice -n 15 .venv/bin/python benchmarks/bench_completion_time.py --threads 2
"""

import argparse
import statistics
import sys
import time

import numpy as np
import torch

from prednbv.completion.registry import COMPLETERS, make_completer
from prednbv.scene import real_dev
from prednbv.training import real_partial as rp
from prednbv.training.data import DataSpec


def parse(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=2, help="torch threads (default 2: the issue's 2 cores)")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per view after one warm-up")
    parser.add_argument("--meshes", nargs="*", default=None, help="real-dev meshes (default: all 20)")
    return parser.parse_args(argv)


def views(meshes) -> list:
    """The real-partial table's sensor views (points, free space) of ``meshes`` (None: all of real-dev)."""
    names = meshes or [m.name for m in real_dev.REAL_DEV]
    out = []
    for name in names:
        mesh = real_dev.load(name, progress=False)
        out += rp.render_mesh(name, mesh, rp.SENSORS, DataSpec(), 0).views
    return out


def seconds(run, repeats: int) -> float:
    """Median wall time of ``repeats`` calls of ``run()`` after one warm-up call."""
    run()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def time_completer(name: str, sensor_views: list, repeats: int) -> np.ndarray:
    """(V,) median seconds of one completion per view."""
    completer = make_completer(name).completer
    if name.startswith("symmetry"):
        return np.array([seconds(lambda v=v: completer.complete_many(v.points, free_space=v.free_space), repeats)
                         for v in sensor_views])
    return np.array([seconds(lambda v=v: completer.complete(v.points), repeats) for v in sensor_views])


def main(argv=None) -> int:
    args = parse(argv)
    torch.set_num_threads(args.threads)
    sensor_views = views(args.meshes)
    table = {name: time_completer(name, sensor_views, args.repeats) for name in sorted(COMPLETERS)}
    reference = float(np.median(table["pointr_c"]))
    print(f"{len(sensor_views)} views, torch threads {args.threads}, median of {args.repeats} runs per view")
    print("| completer | median s | worst view s | median / PoinTr-C |")
    print("|---|---:|---:|---:|")
    for name, t in table.items():
        print(f"| {name} | {np.median(t):.3f} | {t.max():.3f} | {np.median(t) / reference:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
