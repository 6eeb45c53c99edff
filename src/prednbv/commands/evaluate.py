"""``prednbv evaluate --checkpoint A [--checkpoint B ...]``: Table I (F-score@1 %, CD-ℓ1, CD-ℓ2) on held-out objects."""

from __future__ import annotations

import argparse

HELP = "reproduce Table I: each checkpoint on the test objects without and with perturbation, per class and mean"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--checkpoint", action="append", required=True,
                        help="a PoinTr checkpoint (repeat: list PoinTr first, then PoinTr-C)")
    parser.add_argument("--label", action="append", help="label per checkpoint (default PoinTr / PoinTr-C from its "
                                                         "training config)")
    parser.add_argument("--data", default="data/procedural", help="PCN-layout dataset root")
    parser.add_argument("--split", default="test", help="split to evaluate (default test)")
    parser.add_argument("--sensors", nargs="+", default=["camera", "lidar"], choices=["camera", "lidar"])
    parser.add_argument("--max-per-class", type=int, default=0, help="objects per class (0 = all)")
    parser.add_argument("--frame", choices=["canonical", "partial"], help="force one input frame for every model")
    parser.add_argument("--examples", type=int, default=1, help="objects per class kept for the figure")
    parser.add_argument("--seed", type=int, default=0, help="seed of the input sampling and perturbations")
    parser.add_argument("--threads", type=int, default=0, help="torch threads (0 = default)")
    parser.add_argument("-o", "--out", default="runs/evaluation", help="output folder")


def run(args: argparse.Namespace) -> int:
    import torch

    from prednbv.errors import ConfigError
    from prednbv.training.evaluate import evaluate, load_model, write_report

    if args.threads:
        torch.set_num_threads(args.threads)
    labels = args.label or []
    if labels and len(labels) != len(args.checkpoint):
        raise ConfigError(f"give one --label per --checkpoint ({len(args.checkpoint)}), got {len(labels)}")
    models = [load_model(path, labels[i] if labels else None, args.frame) for i, path in enumerate(args.checkpoint)]
    names = [m.label for m in models]
    if len(set(names)) != len(names):
        raise ConfigError(f"model labels must differ, got {names}; pass --label for each checkpoint")
    rows, examples, taxonomy = evaluate(models, args.data, args.split, args.sensors, args.max_per_class, args.seed,
                                        keep_predictions=args.examples)
    paths = write_report(args.out, rows, examples, taxonomy, names)
    print(paths["markdown"].read_text())
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0
