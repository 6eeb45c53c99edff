"""Training and data-generation throughput on CPU, measured side by side in one process.

    .venv/bin/python benchmarks/bench_training.py [--steps 3] [--objects 8]

Prints two Markdown tables: training samples/s (forward + loss + backward + AdamW step, batch 8, 2048 input points;
fastest of ``--steps`` interleaved steps per row)
for the shipped CPU variant ``pointr_c_small`` and for ``pointr_small``, with the loss on 4096 random ground-truth
points (the shipped recipe) and on all 16384 (official); and data generation objects/s (procedural mesh + 16384
surface samples + 8 depth-camera 160x120 partials, with and without 8 LiDAR partials).
"""

import argparse
import dataclasses
import tempfile
import time

import torch

from prednbv.completion import build_pointr
from prednbv.completion.losses import chamfer_l1
from prednbv.training import config as _config  # noqa: F401  (registers pointr_c_small)
from prednbv.training.batches import subsample
from prednbv.training.data import DataSpec
from prednbv.training.jobs import procedural_jobs, run_job
from prednbv.training.train import param_groups


class _Trainer:
    """One model + optimizer + fixed batch; ``step()`` times one forward/loss/backward/AdamW step."""

    def __init__(self, variant: str, gt_points: int, batch: int = 8):
        self.gen = torch.Generator().manual_seed(0)
        self.model = build_pointr(variant, seed=0).train()
        self.opt = torch.optim.AdamW(param_groups(self.model, 5e-4), lr=5e-4)
        self.partial = torch.rand(batch, 2048, 3, generator=self.gen) - 0.5
        self.gt = torch.rand(batch, 16384, 3, generator=self.gen) - 0.5
        self.gt_points, self.batch = gt_points, batch

    def step(self) -> float:
        tic = time.perf_counter()
        target = subsample(self.gt, self.gt_points, self.gen)
        coarse, fine = self.model(self.partial)
        loss = chamfer_l1(coarse, target) + chamfer_l1(fine, target)
        self.opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.model.parameters(), 10.0)
        self.opt.step()
        return time.perf_counter() - tic


def train_rates(rows, rounds: int) -> dict:
    """samples/s from the fastest of ``rounds`` steps per config, configs interleaved round-robin (the machine is
    shared: the fastest step is the least disturbed one)."""
    trainers = {row: _Trainer(*row) for row in rows}
    for t in trainers.values():
        t.step()  # warm-up
    times = {row: [] for row in rows}
    for _ in range(rounds):
        for row, t in trainers.items():
            times[row].append(t.step())
    return {row: trainers[row].batch / min(ts) for row, ts in times.items()}


def data_rates(objects: int) -> tuple[float, float]:
    """Objects/s without and with the 8 LiDAR views, the same objects alternately, fastest of each pair kept."""
    cam, both = [], []
    for i in range(-1, objects):  # i = -1 warms up (imports, Open3D) and is not counted
        for views, out in ((0, cam), (8, both)):
            spec = DataSpec(classes=(("airplane", "rocket", "tower", "train")[i % 4],), objects_per_class=3,
                            lidar_views=views, seed=max(i, 0))
            jobs, _ = procedural_jobs("unused", spec)
            with tempfile.TemporaryDirectory() as root:
                job = dataclasses.replace(jobs[0], root=root)
                tic = time.perf_counter()
                run_job(job)
                if i >= 0:
                    out.append(time.perf_counter() - tic)
    return len(cam) / sum(cam), len(both) / sum(both)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=3)
    parser.add_argument("--objects", type=int, default=12)
    args = parser.parse_args()
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads\n")
    print("| variant | loss gt points | samples/s | ratio to shipped recipe |\n|---|---|---|---|")
    rows = [("pointr_c_small", 4096), ("pointr_c_small", 16384), ("pointr_small", 4096), ("pointr_small", 16384)]
    rates = train_rates(rows, args.steps)
    for (variant, gt), rate in rates.items():
        print(f"| {variant} | {gt} | {rate:.2f} | {rate / rates[rows[0]]:.2f} |")
    print("\n| data generation | objects/s | ratio |\n|---|---|---|")
    cam, both = data_rates(args.objects)
    print(f"| 8 camera views | {cam:.2f} | 1.00 |\n| 8 camera + 8 LiDAR views | {both:.2f} | {both / cam:.2f} |")


if __name__ == "__main__":
    main()
