"""``prednbv evaluate --checkpoint A [--checkpoint B ...] [--completer NAME ...]``: Table I (F-score@1 %, CD-ℓ1,
CD-ℓ2) on held-out objects."""

from __future__ import annotations

import argparse

HELP = ("reproduce Table I: each checkpoint and named completer on the test objects without and with perturbation, "
        "per class and mean")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from prednbv.completion.registry import COMPLETERS

    parser.add_argument("--checkpoint", action="append", default=[],
                        help="a PoinTr checkpoint (repeat: list PoinTr first, then PoinTr-C)")
    parser.add_argument("--completer", action="append", default=[], choices=sorted(COMPLETERS),
                        help="a completer by name, tabulated before the checkpoints (repeat; 'identity' is the "
                             "partial itself)")
    parser.add_argument("--label", action="append", help="label per checkpoint (default PoinTr / PoinTr-C from its "
                                                         "training config)")
    parser.add_argument("--data", default="data/procedural", help="PCN-layout dataset root")
    parser.add_argument("--split", default="test", help="split to evaluate (default test)")
    parser.add_argument("--sensors", nargs="+", default=["camera", "lidar"], choices=["camera", "lidar"])
    parser.add_argument("--max-per-class", type=int, default=0, help="objects per class (0 = all)")
    parser.add_argument("--frame", action="append", choices=["canonical", "partial", "model"],
                        help="input frame: once for every model, or once per --checkpoint; 'model' keeps the "
                             "checkpoint's own (default)")
    parser.add_argument("--examples", type=int, default=1, help="objects per class kept for the figure")
    parser.add_argument("--seed", type=int, default=0, help="seed of the input sampling and perturbations")
    parser.add_argument("--threads", type=int, default=0, help="torch threads per process (0 = default)")
    parser.add_argument("--processes", type=int, default=1, help="worker processes (one sensor each)")
    parser.add_argument("-o", "--out", default="runs/evaluation", help="output folder")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from prednbv.errors import ConfigError
    from prednbv.limits import check_seed
    from prednbv.outputs import claim, output_folder
    from prednbv.training.evaluate import check_counts, evaluate_checkpoints, load_model, write_report

    check_counts(**{"--max-per-class": args.max_per_class, "--examples": args.examples, "--threads": args.threads})
    if args.processes < 1:
        raise ConfigError(f"--processes must be at least 1, got {args.processes}")
    check_seed("--seed", args.seed)
    if not args.checkpoint and not args.completer:
        raise ConfigError("give at least one --checkpoint or --completer (e.g. --completer symmetry)")
    claim(args.out, "evaluate", what="-o")
    labels = args.label or [None] * len(args.checkpoint)
    if len(labels) != len(args.checkpoint):
        raise ConfigError(f"give one --label per --checkpoint ({len(args.checkpoint)}), got {len(labels)}")
    frames = args.frame or ["model"]
    frames = frames * len(args.checkpoint) if len(frames) == 1 else frames
    if len(frames) != len(args.checkpoint):
        raise ConfigError(f"give --frame once or once per --checkpoint ({len(args.checkpoint)}), got {len(frames)}")
    frames = [None if f == "model" else f for f in frames]
    labels = [lab or load_model(path).label for lab, path in zip(labels, args.checkpoint, strict=True)]
    names = [*args.completer, *labels]
    if len(set(names)) != len(names):
        raise ConfigError(f"model labels must differ, got {names}; pass --label for each checkpoint")
    rows, examples, taxonomy = evaluate_checkpoints(args.checkpoint, labels, frames, args.data, args.split,
                                                    args.sensors, args.max_per_class, args.seed, args.examples,
                                                    args.processes, args.threads, args.completer)
    with output_folder(args.out, "evaluate", what="-o") as staging:
        paths = write_report(staging, rows, examples, taxonomy, names)
        table = paths["markdown"].read_text()
    print(table)
    print("wrote " + ", ".join(str(Path(args.out) / p.name) for p in paths.values()))
    return 0
