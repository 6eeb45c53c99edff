"""DistributedDataParallel on the gloo backend: two CPU processes train two steps; rank 0 alone writes."""

import socket

import pytest
import torch
import torch.multiprocessing as mp

from prednbv.completion.checkpoint import read_checkpoint
from prednbv.training.config import preset


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _worker(rank: int, world: int, port: int, cfg_dict: dict) -> None:
    import os

    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port), RANK=str(rank), WORLD_SIZE=str(world),
                      LOCAL_RANK=str(rank))
    torch.set_num_threads(1)
    from prednbv.training.train import train

    try:
        result = train(preset("tiny", **cfg_dict))
        assert result.step == cfg_dict["steps"]
    finally:
        torch.distributed.destroy_process_group()


@pytest.mark.slow
def test_two_process_gloo_run(tiny_pcn, tmp_path):
    cfg = preset("tiny", data_root=str(tiny_pcn), out_dir=str(tmp_path / "ddp"), steps=2, batch_size=2)
    mp.spawn(_worker, args=(2, _free_port(), cfg.to_dict()), nprocs=2, join=True)
    ckpt = read_checkpoint(tmp_path / "ddp" / "ckpt-last.pth")
    assert ckpt["step"] == 2
    assert not any(k.startswith("module.") for k in ckpt["base_model"])  # DDP saves model.module's keys
    rows = (tmp_path / "ddp" / "train_log.csv").read_text().strip().splitlines()
    assert len(rows) == 3  # header + one row per step, from rank 0 only
