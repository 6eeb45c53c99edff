"""Table I's F@1 % (procedural objects, without and with perturbation) of SymmetryCompleter settings, one line each
and per class: what an option buys on a split, without registering it (choose on ``--split val``, report on test).

    OMP_NUM_THREADS=1 nice -n 15 .venv/bin/python benchmarks/bench_symmetry_table.py --split val --max-per-class 2 \
        "num_points=6144, fill_gap=0.12, line_fill_gap=0.16"
"""

import argparse
import sys

from bench_symmetry_options import options

from prednbv.completion.symmetry import SymmetryCompleter
from prednbv.errors import PredNBVError
from prednbv.training.evaluate import Model, aggregate, evaluate


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("settings", nargs="+", help="keyword arguments of SymmetryCompleter, e.g. 'fill_gap=0.12'")
    parser.add_argument("--data", default="/work/data/procedural_v1")
    parser.add_argument("--split", default="val")
    parser.add_argument("--max-per-class", type=int, default=2)
    parser.add_argument("--sensors", nargs="*", default=["camera", "lidar"])
    parser.add_argument("--per-class", action="store_true", help="print each class's F-score too")
    args = parser.parse_args(argv)
    for setting in args.settings:
        try:
            model = Model(setting or "()", None, "canonical", "zero_pad", 2048, SymmetryCompleter(**options(setting)))
            rows, _, names = evaluate([model], args.data, args.split, args.sensors, args.max_per_class,
                                      progress=False)
        except (PredNBVError, ValueError, SyntaxError, TypeError) as exc:
            print(f"error: {setting}: {exc}", file=sys.stderr)
            return 2
        for (_, sensor, perturbed), table in sorted(aggregate(rows).items()):
            line = f"{setting}: {sensor} {'perturbed' if perturbed else 'upright  '} F {table['mean']['F-Score']:.3f}"
            if args.per_class:
                line += "  " + " ".join(f"{names.get(t, t)[:8]} {v['F-Score']:.3f}" for t, v in sorted(table.items())
                                        if t != "mean")
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
