"""Ship a trained checkpoint: fp16 weights in the official format plus a YAML config beside them.

``python -m prednbv.training.export runs/pointr_c_small/ckpt-best.pth src/prednbv/checkpoints/pointr_c_small.pth``
writes the ``.pth`` (official keys, no optimizer) and ``pointr_c_small.yaml`` (the official ``model:`` section plus an
``input:`` section saying how the model expects its input: frame, points, sampling).
"""

from __future__ import annotations

import sys
from pathlib import Path


def export(source, destination, fp16: bool = True) -> tuple[Path, Path]:
    """Write ``destination`` (.pth) and its ``.yaml``; returns both paths."""
    import yaml

    from prednbv.completion import load_pointr, save_pointr_checkpoint
    from prednbv.completion.checkpoint import read_checkpoint

    ckpt = read_checkpoint(source)
    tc = ckpt.get("train_config") or {}
    model = load_pointr(source)
    metrics = ckpt.get("metrics") or {}
    dst = save_pointr_checkpoint(destination, model, epoch=int(ckpt.get("epoch", 0)), metrics=metrics,
                                 best_metrics=ckpt.get("best_metrics") or {}, fp16=fp16)
    config = {"model": dict(model.config),
              "input": {"frame": tc.get("input_frame", "canonical"), "n_points": tc.get("n_points", 2048),
                        "sampling": tc.get("sampling", "zero_pad"),
                        "normalisation": "centroid and max radius of the input cloud (unit sphere)"
                        if tc.get("input_frame") == "partial" else "none (canonical object frame)"},
              "training": {"steps": int(ckpt.get("step", 0)), "curriculum": bool(tc.get("curriculum", False)),
                           "source": str(source),
                           ("val_metrics_perturbed" if tc.get("curriculum") else "val_metrics"):
                               {k: float(v) for k, v in metrics.items()}}}
    yml = dst.with_suffix(".yaml")
    yml.write_text(yaml.safe_dump(config, sort_keys=False, allow_unicode=True))
    return dst, yml


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m prednbv.training.export SOURCE.pth DESTINATION.pth", file=sys.stderr)
        return 2
    for path in export(argv[0], argv[1]):
        print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
