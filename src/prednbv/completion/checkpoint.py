"""PoinTr checkpoints in the official format: safe loading, strict matching, atomic saving.

The official runner saves ``{'base_model', 'optimizer', 'epoch', 'metrics', 'best_metrics'}``; ``base_model`` keys
carry a leading ``module.`` when the model was wrapped in ``nn.DataParallel``. Ours add one key, ``config`` (the
official ``model:`` section), so a checkpoint can rebuild its own model; the official tools ignore it.

Loading always uses ``torch.load(weights_only=True)``: a file that would need arbitrary code to unpickle is refused
with a :class:`~prednbv.errors.CheckpointError`, never loaded unsafely behind the user's back
(``trust_pickle=True`` is the explicit opt-in for a file whose source you trust).
"""

from __future__ import annotations

import os
import pickle
import re
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from prednbv.completion.pointr import PoinTr, build_pointr, checkpoint_filter_fn
from prednbv.errors import CheckpointError, ConfigError
from prednbv.io import atomic_write, library_warnings_captured

__all__ = ["check_device", "load_pointr", "save_pointr_checkpoint", "read_checkpoint", "match_state_dict",
           "unwrap_model"]

_MAX_LISTED = 12


def _numpy_safe_globals() -> list:
    """Numpy scalar/dtype reconstructors: plain data that older checkpoints carry in their metrics."""
    core = getattr(np, "_core", None) or np.core
    found = [core.multiarray.scalar, np.dtype]
    found += [getattr(np.dtypes, n) for n in ("Float64DType", "Float32DType", "Int64DType") if hasattr(np, "dtypes")]
    return found


def read_checkpoint(path: str | os.PathLike, map_location: Any = "cpu", trust_pickle: bool = False) -> dict:
    """Read a checkpoint file into a dict, safely.

    Parameters
    ----------
    path : path-like
    map_location : torch map_location
    trust_pickle : bool
        Load with ``weights_only=False`` (runs arbitrary code from the file). Only for files whose source you trust.

    Raises
    ------
    CheckpointError
        Missing file, not a torch file, needs arbitrary code (and ``trust_pickle`` is False), not a dict.
    """
    path = Path(path)
    if isinstance(map_location, (str, torch.device)):
        check_device(map_location)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist or is not a file")
    if not _looks_like_torch_file(path):
        raise CheckpointError(f"{str(path)!r} is not a PyTorch checkpoint (neither a torch zip archive nor a "
                              "legacy torch pickle); give the .pth file written by training")
    try:
        with library_warnings_captured():  # torch's notes on legacy or raw pickles: the error below says it
            if trust_pickle:
                obj = torch.load(path, map_location=map_location, weights_only=False)
            else:
                with torch.serialization.safe_globals(_numpy_safe_globals()):
                    obj = torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as exc:
        unsafe = re.search(r"Unsupported global: GLOBAL (\S+)", str(exc))
        if unsafe:
            raise CheckpointError(
                f"checkpoint {str(path)!r} refused: it holds a pickled {unsafe.group(1)} object, which needs "
                "arbitrary code to load (torch.load(weights_only=True) refuses it). A PoinTr checkpoint needs only "
                "tensors, numbers and dicts: re-save it with plain state dicts, or pass trust_pickle=True if you "
                "trust its source") from exc
        raise CheckpointError(f"{str(path)!r} is not a readable PyTorch checkpoint ({_reason(exc)})") from exc
    except (RuntimeError, OSError, EOFError, ValueError, AttributeError, ImportError, KeyError) as exc:
        raise CheckpointError(f"{str(path)!r} is not a readable PyTorch checkpoint ({_reason(exc)})") from exc
    if not isinstance(obj, Mapping):
        raise CheckpointError(f"{str(path)!r} holds a {type(obj).__name__}, not a checkpoint dict")
    return dict(obj)


def _looks_like_torch_file(path: Path) -> bool:
    """A torch zip archive (torch >= 1.6) or a legacy torch pickle (starts with a pickle protocol opcode)."""
    if zipfile.is_zipfile(path):
        return True
    with open(path, "rb") as fh:
        return fh.read(1) == b"\x80"


def _reason(exc: BaseException) -> str:
    """The informative line of a torch.load error."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    for ln in lines:
        if "WeightsUnpickler error" in ln or "Unsupported" in ln:
            return ln
    return lines[0] if lines else type(exc).__name__


def _state_dict_of(ckpt: Mapping[str, Any], path: str) -> dict[str, torch.Tensor]:
    """The model state dict of a checkpoint dict ('base_model', 'model' or a bare state dict), prefix stripped."""
    has_wrapper = any(isinstance(ckpt.get(k), Mapping) for k in ("base_model", "model"))
    bare = bool(ckpt) and all(isinstance(v, torch.Tensor) for v in ckpt.values())
    if not (has_wrapper or bare):
        raise CheckpointError(f"{path!r} is not a PoinTr checkpoint: its top-level keys are {sorted(ckpt)[:10]}, "
                              "expected 'base_model' or 'model' (official format) or a bare state dict")
    return checkpoint_filter_fn(ckpt)


def _listed(names: list[str]) -> str:
    extra = f" ... and {len(names) - _MAX_LISTED} more" if len(names) > _MAX_LISTED else ""
    return ", ".join(names[:_MAX_LISTED]) + extra


def _guess_config(state: Mapping[str, torch.Tensor]) -> str:
    """A hint naming the trans_dim and num_query the checkpoint's shapes imply."""
    try:
        trans_dim = state["reduce_map.weight"].shape[0]
        num_query = state["base_model.coarse_pred.2.weight"].shape[0] // 3
    except (KeyError, IndexError, AttributeError):
        return ""
    return f" The checkpoint's shapes imply trans_dim={trans_dim}, num_query={num_query}."


def match_state_dict(model: nn.Module, state: Mapping[str, torch.Tensor], path: str = "checkpoint") -> None:
    """Strictly check keys and shapes of ``state`` against ``model``; raise CheckpointError listing every difference."""
    own = model.state_dict()
    missing = [k for k in own if k not in state]
    unexpected = [k for k in state if k not in own]
    mismatched = [f"{k} (checkpoint {list(state[k].shape)}, model {list(own[k].shape)})"
                  for k in own if k in state and tuple(state[k].shape) != tuple(own[k].shape)]
    if not (missing or unexpected or mismatched):
        return
    parts = []
    if missing:
        parts.append(f"{len(missing)} missing keys: {_listed(missing)}")
    if unexpected:
        parts.append(f"{len(unexpected)} unexpected keys: {_listed(unexpected)}")
    if mismatched:
        parts.append(f"{len(mismatched)} shape mismatches: {_listed(mismatched)}")
    raise CheckpointError(f"{path!r} does not fit the model config: " + "; ".join(parts) + "."
                          + _guess_config(state) + " Pass the config the checkpoint was trained with.")


def load_pointr(checkpoint: str | os.PathLike | None = None, config: Any = None, map_location: Any = "cpu",
                trust_pickle: bool = False) -> PoinTr:
    """Load a PoinTr from an official (or our own) checkpoint; returns the model in eval mode.

    ``load_pointr()`` is the PoinTr-C shipped with the package (``pointr_c_small.pth`` and its YAML).

    Parameters
    ----------
    checkpoint : path-like, optional
        A file written by the official training code or :func:`save_pointr_checkpoint`: a dict with ``base_model`` or
        ``model`` (keys with or without a leading ``module.``), or a bare state dict. fp16 weights are cast to float32.
        None: :data:`~prednbv.completion.shipped.DEFAULT_CHECKPOINT`, the shipped PoinTr-C.
    config : str, path or mapping, optional
        Registered variant name, official YAML path, or a mapping with the official model keys (see
        :func:`~prednbv.completion.pointr.model_config`). Defaults to the checkpoint's own ``config`` entry, else
        the YAML of the same stem beside the checkpoint (``ckpt.pth`` -> ``ckpt.yaml``).
    map_location : torch map_location
        Device the weights are loaded to (the model is moved there too).
    trust_pickle : bool
        See :func:`read_checkpoint`.

    Returns
    -------
    PoinTr, eval mode, float32, on ``map_location``'s device when that is a device.

    Raises
    ------
    CheckpointError
        Unreadable, unsafe or non-checkpoint file; keys or shapes that do not fit the config (all listed by name).
    ConfigError
        Invalid config, or none given and none stored in the checkpoint.
    """
    if checkpoint is None:
        from prednbv.completion.shipped import DEFAULT_CHECKPOINT as checkpoint
    path = str(checkpoint)
    ckpt = read_checkpoint(checkpoint, map_location=map_location, trust_pickle=trust_pickle)
    state = _state_dict_of(ckpt, path)
    config = _config_of(ckpt, Path(checkpoint)) if config is None else config
    model = build_pointr(config)
    state = {k: (v.float() if torch.is_tensor(v) and v.is_floating_point() else v) for k, v in state.items()}
    match_state_dict(model, state, path)
    model.load_state_dict(state, strict=True)
    if isinstance(map_location, (str, torch.device)):
        model.to(map_location)
    return model.eval()


def _config_of(ckpt: dict, path: Path):
    """The model config a checkpoint stores, else the path of the YAML of the same stem beside it."""
    if ckpt.get("config") is not None:
        return ckpt["config"]
    if path.with_suffix(".yaml").is_file():
        return str(path.with_suffix(".yaml"))
    raise ConfigError(f"{str(path)!r} stores no model config (an official checkpoint) and has no "
                      f"{path.with_suffix('.yaml').name} beside it: pass config=, e.g. 'pointr_pcn', "
                      "'pointr_shapenet55' or the official YAML file")


def check_device(device: str | torch.device) -> torch.device:
    """``device`` as a torch.device, or ConfigError if it is malformed or this machine lacks it (``cuda`` without
    a CUDA GPU, ``cuda:3`` on a machine with two)."""
    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError) as exc:
        raise ConfigError(f"device {device!r} is not a torch device ({exc}); use cpu, cuda or cuda:N") from None
    if dev.type == "cuda":
        count = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if count == 0:
            raise ConfigError(f"device {device!r}: torch sees no CUDA device on this machine (no GPU, no driver, "
                              "or a CPU-only torch build); use cpu")
        if dev.index is not None and dev.index >= count:
            raise ConfigError(f"device {device!r}: this machine has {count} CUDA device(s), cuda:0 to "
                              f"cuda:{count - 1}")
    elif dev.type == "mps" and not torch.backends.mps.is_available():
        raise ConfigError(f"device {device!r}: the MPS backend is not available here; use cpu")
    return dev


def unwrap_model(model: nn.Module) -> nn.Module:
    """The module inside DataParallel/DistributedDataParallel wrappers."""
    while isinstance(model, (nn.DataParallel, nn.parallel.DistributedDataParallel)):
        model = model.module
    return model


def save_pointr_checkpoint(path: str | os.PathLike, model: nn.Module, optimizer: torch.optim.Optimizer | None = None,
                           epoch: int = 0, metrics: Mapping[str, float] | None = None,
                           best_metrics: Mapping[str, float] | None = None,
                           config: Mapping[str, Any] | None = None, fp16: bool = False,
                           extra: Mapping[str, Any] | None = None) -> Path:
    """Write a checkpoint in the official format, atomically.

    Parameters
    ----------
    path : path-like
        Destination; written to a temporary file in the same folder, flushed, then renamed over ``path``, so the file
        is always either the old one or complete.
    model : PoinTr (possibly wrapped in DataParallel/DDP)
        Saved without the ``module.`` prefix (as DDP saves; the official loader strips it anyway).
    optimizer : torch optimizer, optional
        Its ``state_dict()``; ``{}`` when absent.
    epoch : int
    metrics, best_metrics : mapping of metric name -> float, optional
        As the official ``Metrics.state_dict()``; ``{}`` when absent.
    config : mapping, optional
        The official ``model:`` section; defaults to ``model.config``. Stored under our extra key ``config``.
    fp16 : bool
        Store floating-point weights as float16 (half the size, for shipping); :func:`load_pointr` casts them back.
    extra : mapping, optional
        More top-level entries (e.g. ``scheduler``, ``step``, RNG state for exact resume); they must be loadable
        with ``weights_only=True`` (tensors, numbers, strings, containers) and may not replace the keys above.

    Returns
    -------
    Path of the written file.
    """
    net = unwrap_model(model)
    state = net.state_dict()
    if fp16:
        state = {k: (v.half() if v.is_floating_point() else v) for k, v in state.items()}
    if config is None:
        config = getattr(net, "config", None)
    payload = {
        "base_model": state,
        "optimizer": optimizer.state_dict() if optimizer is not None else {},
        "epoch": int(epoch),
        "metrics": {k: float(v) for k, v in (metrics or {}).items()},
        "best_metrics": {k: float(v) for k, v in (best_metrics or {}).items()},
        "config": dict(config) if config is not None else None,
    }
    clash = sorted(set(extra or {}) & set(payload))
    if clash:
        raise ValueError(f"extra checkpoint entries may not replace {clash}")
    payload.update(extra or {})
    return atomic_write(path, lambda tmp: torch.save(payload, tmp))
