"""Training on several processes (torchrun, DistributedDataParallel, gloo on CPU): the ranks, a loss averaged over
them, rank 0's word on stopping, and SIGTERM/SIGINT as a request to stop at the end of a step."""

from __future__ import annotations

import os
import time
from typing import NamedTuple

import torch


class Dist(NamedTuple):
    rank: int
    world: int
    device: torch.device


def init_distributed() -> Dist:
    world = int(os.environ.get("WORLD_SIZE", "1"))
    device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", "0"))) if torch.cuda.is_available() else \
        torch.device("cpu")
    if world > 1 and not torch.distributed.is_initialized():
        torch.distributed.init_process_group("nccl" if device.type == "cuda" else "gloo")
    rank = torch.distributed.get_rank() if world > 1 else 0
    return Dist(rank, world, device)


def mean_over_ranks(value: torch.Tensor, dist: Dist) -> float:
    value = value.detach()
    if dist.world > 1:
        value = value.clone()
        torch.distributed.all_reduce(value)
        value /= dist.world
    return float(value)


def past_deadline(deadline: float | bool, dist: Dist) -> bool:
    """True once the wall-time limit has passed or a stop was requested (rank 0 decides for all ranks)."""
    flag = torch.tensor([deadline is True or time.monotonic() > deadline], dtype=torch.int32)
    if dist.world > 1:
        torch.distributed.broadcast(flag, 0)
    return bool(flag.item())


class StopRequest:
    """SIGTERM/SIGINT set a flag; the loop finishes its step, validates, checkpoints and returns."""

    def __init__(self):
        import signal
        import threading

        self.requested = False
        self.previous = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, signal.SIGINT):
                self.previous[sig] = signal.signal(sig, self._handle)

    def _handle(self, signum, frame):
        self.requested = True

    def restore(self) -> None:
        import signal

        for sig, handler in self.previous.items():
            signal.signal(sig, handler)
