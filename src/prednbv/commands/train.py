"""``prednbv train``: train PoinTr / PoinTr-C (a preset or YAML config, field overrides, --resume), or make data."""

from __future__ import annotations

import argparse

HELP = "train PoinTr or PoinTr-C (official recipe, curriculum, --resume, torchrun DDP), or generate training data"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="pointr_small_procedural",
                        help="training preset name (see --list) or a YAML file of TrainConfig fields")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="override a config field (YAML value), e.g. --set steps=2000 --set lr=1e-4")
    parser.add_argument("--data", help="dataset root (overrides data_root)")
    parser.add_argument("--out", help="run folder (overrides out_dir)")
    parser.add_argument("--steps", type=int, help="total steps (overrides steps)")
    parser.add_argument("--batch-size", type=int, help="global batch size (overrides batch_size)")
    parser.add_argument("--model", help="PoinTr variant or official YAML (overrides model)")
    parser.add_argument("--init", help="checkpoint to fine-tune from (overrides init_checkpoint)")
    parser.add_argument("--resume", action="store_true", help="continue from <out>/ckpt-last.pth if it exists")
    parser.add_argument("--list", action="store_true", help="list the presets and exit")
    parser.add_argument("--make-data", metavar="ROOT",
                        help="generate a procedural completion dataset in the PCN layout under ROOT instead of "
                             "training (same as `prednbv make-data ROOT`)")
    from prednbv.training.generation import add_generation_arguments

    add_generation_arguments(parser)


def overrides_of(args: argparse.Namespace) -> dict:
    """Config overrides from the named flags and every ``--set FIELD=VALUE``."""
    import yaml

    from prednbv.errors import ConfigError

    named = {"data_root": args.data, "out_dir": args.out, "steps": args.steps, "batch_size": args.batch_size,
             "model": args.model, "init_checkpoint": args.init}
    out = {k: v for k, v in named.items() if v is not None}
    for item in args.set:
        if "=" not in item:
            raise ConfigError(f"--set needs FIELD=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        out[key.strip()] = yaml.safe_load(value)
    return out


def run(args: argparse.Namespace) -> int:
    import os

    if args.make_data:
        from prednbv.training.generation import generate

        return generate(args.make_data, args)
    from prednbv.outputs import claim, output_folder
    from prednbv.training.config import PRESETS, load_config
    from prednbv.training.train import train

    if args.list:
        for name, cfg in PRESETS.items():
            print(f"{name:28s} model={cfg.model} steps={cfg.steps} batch={cfg.batch_size} frame={cfg.input_frame} "
                  f"curriculum={cfg.curriculum}")
        return 0
    cfg = load_config(args.config, overrides_of(args))
    what, settings = "--out" if args.out else "out_dir", {"model": cfg.model}
    claim(cfg.out_dir, "train", settings, what=what)
    if os.environ.get("RANK", "0") != "0":  # rank 0 owns the folder; the others only read its checkpoint
        result = train(cfg, resume=args.resume)
    else:
        with output_folder(cfg.out_dir, "train", settings, mode="resume", what=what, keep="ckpt-*.pth"):
            result = train(cfg, resume=args.resume)
    if os.environ.get("RANK", "0") == "0":
        print(f"step {result.step}: loss {result.last_loss * 1000:.3f} (x1000); checkpoints in {result.out_dir}")
    return 0
