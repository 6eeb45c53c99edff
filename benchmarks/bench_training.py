"""Training and data-generation throughput on CPU, measured side by side in one process.

    .venv/bin/python benchmarks/bench_training.py [--steps 3] [--objects 8]

Prints two Markdown tables: training samples/s (forward + loss + backward + AdamW step, batch 8, 2048 input points)
for the shipped CPU variant ``pointr_c_small`` and for ``pointr_small``, with the loss on 4096 random ground-truth
points (the shipped recipe) and on all 16384 (official); and data generation objects/s (procedural mesh + 16384
surface samples + 8 depth-camera 160x120 partials, with and without 8 LiDAR partials).
"""

import argparse
import tempfile
import time

import torch

from prednbv.completion import build_pointr
from prednbv.completion.losses import chamfer_l1
from prednbv.training import config as _config  # noqa: F401  (registers pointr_c_small)
from prednbv.training.data import DataSpec, make_dataset
from prednbv.training.train import param_groups, subsample


def train_rate(variant: str, gt_points: int, steps: int, batch: int = 8) -> float:
    gen = torch.Generator().manual_seed(0)
    model = build_pointr(variant, seed=0).train()
    opt = torch.optim.AdamW(param_groups(model, 5e-4), lr=5e-4)
    partial, gt = torch.rand(batch, 2048, 3, generator=gen) - 0.5, torch.rand(batch, 16384, 3, generator=gen) - 0.5
    times = []
    for _ in range(steps + 1):  # the first step warms up
        tic = time.perf_counter()
        target = subsample(gt, gt_points, gen)
        coarse, fine = model(partial)
        loss = chamfer_l1(coarse, target) + chamfer_l1(fine, target)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()
        times.append(time.perf_counter() - tic)
    return batch / (sum(times[1:]) / steps)


def data_rate(objects: int, lidar_views: int) -> float:
    with tempfile.TemporaryDirectory() as root:
        spec = DataSpec(classes=("airplane", "rocket", "tower", "train"), objects_per_class=max(3, objects // 4),
                        lidar_views=lidar_views)
        report = make_dataset(root, spec, progress=False)
        return len(report.records) / report.seconds


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--objects", type=int, default=12)
    args = parser.parse_args()
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads\n")
    print("| variant | loss gt points | samples/s | ratio to shipped recipe |\n|---|---|---|---|")
    rows = [("pointr_c_small", 4096), ("pointr_c_small", 16384), ("pointr_small", 4096), ("pointr_small", 16384)]
    rates = {row: train_rate(*row, steps=args.steps) for row in rows}
    for (variant, gt), rate in rates.items():
        print(f"| {variant} | {gt} | {rate:.2f} | {rate / rates[rows[0]]:.2f} |")
    print("\n| data generation | objects/s | ratio |\n|---|---|---|")
    cam = data_rate(args.objects, 0)
    both = data_rate(args.objects, 8)
    print(f"| 8 camera views | {cam:.2f} | 1.00 |\n| 8 camera + 8 LiDAR views | {both:.2f} | {both / cam:.2f} |")


if __name__ == "__main__":
    main()
