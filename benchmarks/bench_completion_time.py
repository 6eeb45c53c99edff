"""One completion's wall time, every registered completer side by side in one process, on the real-dev views.

The views are the real-partial table's (one camera and one LiDAR view per real-dev mesh, seed 0). Each completer
completes every view ``--repeats`` times after one warm-up run, the completers taking turns view by view; the table
gives the median and the worst view (each view's median) and the ratio of medians to PoinTr-C's. ``symmetry`` and
``symmetry_pointr`` are timed as the planner and ``--veto`` call them: ``complete_many(points, free_space=the view's)``;
the others with ``complete(points)``.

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
    parser.add_argument("--completers", nargs="*", default=None, choices=sorted(COMPLETERS),
                        help="completers timed (default: all; the ratio is to PoinTr-C's when it is among them, "
                             "else to the first named)")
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


def complete(name: str, completer, view):
    """One completion of ``view`` as the planner calls ``name``: the symmetry completers judged by its free space."""
    if name.startswith("symmetry"):
        return completer.complete_many(view.points, free_space=view.free_space)
    return completer.complete(view.points)


def time_completers(names: list[str], sensor_views: list, repeats: int) -> dict[str, np.ndarray]:
    """name -> (V,) median seconds of one completion per view; the completers take turns on each view, so a change
    of the machine's load falls on all of them alike."""
    completers = {name: make_completer(name).completer for name in names}
    table: dict[str, list[float]] = {name: [] for name in names}
    for v in sensor_views:
        for name, completer in completers.items():
            table[name].append(seconds(lambda c=completer, v=v, n=name: complete(n, c, v), repeats))
    return {name: np.array(t) for name, t in table.items()}


def main(argv=None) -> int:
    args = parse(argv)
    torch.set_num_threads(args.threads)
    sensor_views = views(args.meshes)
    names = args.completers or sorted(COMPLETERS)
    table = time_completers(names, sensor_views, args.repeats)
    reference = float(np.median(table["pointr_c" if "pointr_c" in table else names[0]]))
    print(f"{len(sensor_views)} views, torch threads {args.threads}, median of {args.repeats} runs per view")
    print(f"| completer | median s | worst view s | median / {'PoinTr-C' if 'pointr_c' in table else names[0]} |")
    print("|---|---:|---:|---:|")
    for name, t in table.items():
        print(f"| {name} | {np.median(t):.3f} | {t.max():.3f} | {np.median(t) / reference:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
