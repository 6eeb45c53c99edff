"""Can the learning pipeline learn at all? Overfit PoinTr on 8 procedural objects and compare with the Chamfer floor.

    OMP_NUM_THREADS=1 nice -n 5 .venv/bin/python benchmarks/bench_overfit.py --steps 150 --out runs/overfit

The project's own data generation (:func:`prednbv.training.jobs.make_dataset`) renders 8 procedural objects (one of
each of 8 classes: the train split of 3 objects per class) and the project's own :func:`prednbv.training.train.train`
fits PoinTr to them in the frame PoinTr-C is deployed in (``input_frame='partial'``, no mirroring, no curriculum,
a constant learning rate). Its validation runs on the same 8 training objects, so the curve is the training fit.

Two references:

- the Chamfer floor: CD-ℓ1 (×1000) between two independent samplings of the same surface, as many points as the
  network outputs against the rest of the complete cloud: what a perfect completion scores;
- the completer's CD: the trained model behind :class:`~prednbv.completion.completer.PoinTrCompleter`, fed each
  object's first camera view as the planner feeds it. Far above the validation curve means training and inference
  disagree (normalisation, resampling, BatchNorm statistics).

Prints a Markdown table of the curve and writes ``overfit.md`` and ``overfit.png`` into ``--out``.
"""

import argparse
import csv
import dataclasses
import shlex
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from prednbv.completion.losses import chamfer_l1
from prednbv.training.config import preset
from prednbv.training.data import CAMERA_DIR, DataSpec, complete_path, partial_path
from prednbv.training.datasets import PCNDataset, read_cloud
from prednbv.training.jobs import make_dataset

CLASSES = ("airplane", "rocket", "tower", "train", "watercraft", "bridge", "building", "storage_tank")


def parse(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=150, help="training steps (default 150)")
    parser.add_argument("--val-every", type=int, default=10, help="steps between evaluations (default 10)")
    parser.add_argument("--batch-size", type=int, default=4, help="batch size (default 4)")
    parser.add_argument("--lr", type=float, default=5e-4, help="constant learning rate (default 5e-4)")
    parser.add_argument("--model", default="pointr_c_small", help="PoinTr variant (default pointr_c_small)")
    parser.add_argument("--data", default=None, help="dataset folder (default: a fresh one in a temp folder)")
    parser.add_argument("--out", default="runs/overfit", help="run folder (default runs/overfit)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    return parser.parse_args(argv)


def make_data(root: Path) -> Path:
    """8 training objects (3 per class: one train, one val, one test) with 4 camera views each."""
    if not (root / "PCN.json").is_file():
        spec = DataSpec(classes=CLASSES, objects_per_class=3, camera_views=4, lidar_views=0)
        make_dataset(root, spec, progress=False)
    return root


def chamfer_x1000(a: np.ndarray, b: np.ndarray) -> float:
    """CD-ℓ1 ×1000 of two (N, 3) clouds (the official symmetric mean of nearest distances)."""
    return float(chamfer_l1(torch.as_tensor(a[None], dtype=torch.float32),
                            torch.as_tensor(b[None], dtype=torch.float32))) * 1000.0


def floor(gt: np.ndarray, count: int, seed: int = 0) -> float:
    """CD-ℓ1 ×1000 of ``count`` of the complete cloud's samples against the others (two independent samplings)."""
    order = np.random.default_rng(seed).permutation(len(gt))
    return chamfer_x1000(gt[order[:count]], gt[order[count:]])


def completer_cd(root: Path, items, checkpoint: Path) -> list[float]:
    """CD-ℓ1 ×1000 of the trained model behind PoinTrCompleter on each item's first camera view."""
    from prednbv.completion import PoinTrCompleter, load_pointr

    completer = PoinTrCompleter(load_pointr(checkpoint))
    out = []
    for tid, mid in items:
        partial = read_cloud(partial_path(root, "train", tid, mid, 0, CAMERA_DIR))[0].astype(np.float64)
        gt = read_cloud(complete_path(root, "train", tid, mid))[0]
        out.append(chamfer_x1000(completer.complete(partial), gt))
    return out


def read_curve(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return [{k: float(v) for k, v in row.items() if v != ""} for row in csv.DictReader(fh)]


def figure(curve: list[dict], losses: dict, floor_cd: float, completer_mean: float, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(list(losses), list(losses.values()), color="0.6", lw=0.8, label="training loss (fine, train mode)")
    ax.plot([r["step"] for r in curve], [r["CDL1"] for r in curve], "o-", label="validation (training objects)")
    ax.axhline(floor_cd, color="k", ls="--", label=f"floor {floor_cd:.1f}")
    ax.axhline(completer_mean, color="tab:red", ls=":", label=f"PoinTrCompleter {completer_mean:.1f}")
    ax.set(xlabel="step", ylabel="CD-ℓ1 ×1000", yscale="log", title="Overfitting 8 procedural objects")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    args = parse(argv)
    start = time.perf_counter()
    out = Path(args.out)
    with tempfile.TemporaryDirectory() as tmp:
        root = make_data(Path(args.data or tmp))
        data_seconds = time.perf_counter() - start
        cfg = dataclasses.replace(
            preset("pointr_c_small_procedural"), model=args.model, init_checkpoint="", data_root=str(root),
            partial_dirs=(CAMERA_DIR,), curriculum=False, mirror_axes=None, val_split="train", steps=args.steps,
            batch_size=args.batch_size, lr=args.lr, lr_decay=1.0, val_every=args.val_every, val_samples=8,
            ckpt_every=args.steps, num_threads=args.threads, out_dir=str(out), progress=False)
        from prednbv.training.train import train

        train(cfg)
        train_set = PCNDataset(root, "train", partial_dirs=(CAMERA_DIR,))
        gts = [read_cloud(complete_path(root, "train", *item))[0] for item in train_set.items]
        floor_cd = float(np.mean([floor(gt, 6144) for gt in gts]))
        inference = completer_cd(root, train_set.items, out / "ckpt-last.pth")
    curve = read_curve(out / "val_log.csv")
    losses = {int(r["step"]): r["loss_fine_x1000"] for r in read_curve(out / "train_log.csv")}
    seconds = time.perf_counter() - start
    lines = ["| step | training loss (fine, train mode) | CD-ℓ1 ×1000 (eval mode) | F@1 % |", "|---|---|---|---|"]
    lines += [f"| {int(r['step'])} | {losses.get(int(r['step']), float('nan')):.2f} | {r['CDL1']:.2f} | "
              f"{r['F-Score']:.3f} |" for r in curve]
    command = "OMP_NUM_THREADS=1 nice -n 5 .venv/bin/python benchmarks/bench_overfit.py " + shlex.join(
        sys.argv[1:] if argv is None else argv)
    lines += ["", f"Chamfer floor (6144 samples vs the other 10240 of the same surface): {floor_cd:.2f}",
              f"PoinTrCompleter on each object's first camera view (world frame in): {np.mean(inference):.2f} "
              f"(per object {', '.join(f'{v:.1f}' for v in inference)})",
              f"{len(train_set)} objects, model {args.model}, batch {args.batch_size}, lr {args.lr:g}; data "
              f"{data_seconds:.0f} s, total {seconds:.0f} s.", "", f"    {command.strip()}"]
    text = "\n".join(lines) + "\n"
    (out / "overfit.md").write_text(text)
    figure(curve, losses, floor_cd, float(np.mean(inference)), out / "overfit.png")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
