"""Training configuration: one dataclass with a docstring per field, named presets, overrides from CLI or YAML.

>>> from prednbv.training.config import preset
>>> cfg = preset("tiny", steps=2, data_root="/tmp/pcn")
"""

from __future__ import annotations

import dataclasses
import math
import os
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

from prednbv.errors import ConfigError, check_choice
from prednbv.training.curriculum import FRAMES, PAPER_STAGES


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run needs; a checkpoint stores it so a run can be resumed and reproduced."""

    # --- model ----------------------------------------------------------------------------------------------------
    model: str = "pointr_small"
    """Registered PoinTr variant (``pointr_small``, ``pointr_c_small``, ``pointr_pcn``, ``pointr_shapenet55``,
    ``pointr_tiny``) or the path of an official YAML config."""
    init_checkpoint: str = ""
    """Start from these weights (fine-tuning, e.g. PoinTr -> PoinTr-C); the optimizer and step start afresh."""

    # --- data -----------------------------------------------------------------------------------------------------
    dataset: str = "pcn"
    """``pcn`` (the PCN layout, also what ``make-data`` writes) or ``shapenet55``."""
    data_root: str = "data/procedural"
    """PCN: the folder with PCN.json. ShapeNet-55: the folder with train.txt/test.txt."""
    shapenet_pc_path: str = ""
    """ShapeNet-55 only: the ``shapenet_pc`` folder of ``.npy`` clouds."""
    val_split: str = "val"
    """Split used for validation (ShapeNet-55 has only ``test``)."""
    partial_dirs: tuple[str, ...] = ("partial",)
    """PCN partial folders to draw training views from; ``partial_lidar`` adds the generated LiDAR views."""
    classes: tuple[str, ...] = ()
    """Taxonomy ids or names to train on; empty means all."""
    n_points: int = 2048
    """Input points per partial cloud."""
    complete_points: int = 16384
    """Points in each complete cloud (PCN asserts 16384)."""
    sampling: str = "zero_pad"
    """``zero_pad`` (official PCN RandomSamplePoints) or ``upsample`` (tile to n_points, as the completer does)."""
    mirror_axes: tuple[int, ...] | None = (0, 2)
    """RandomMirrorPoints axes: official (0, 2) for ShapeNet's Y-up frame, (0, 1) for the project's Z-up data;
    None or () turns mirroring off."""
    num_workers: int = 0
    """DataLoader worker processes."""

    # --- frame and curriculum -------------------------------------------------------------------------------------
    input_frame: str = "canonical"
    """``canonical``: the network sees the partial cloud in the complete object's frame (PoinTr). ``partial``: it is
    normalised by its own centroid and radius, as Pred-NBV deploys it (PoinTr-C); see ``training.curriculum``."""
    curriculum: bool = False
    """Perturb every batch with the curriculum stage of its step."""
    stages: tuple[tuple[float, float], ...] = PAPER_STAGES
    """Curriculum stages (max rotation deg, max translation), easy to hard."""
    stage_steps: int | tuple[int, ...] = 0
    """Steps per stage (one int for all or one per stage); 0 splits ``steps`` evenly over the stages."""

    # --- optimisation (official recipe) ---------------------------------------------------------------------------
    steps: int = 1000
    """Optimizer steps in all (the run stops there; ``--resume`` continues to it)."""
    batch_size: int = 8
    """Global batch size (split evenly over DDP processes)."""
    lr: float = 5e-4
    """AdamW learning rate (official 5e-4; the official KITTI fine-tune uses 1e-4)."""
    weight_decay: float = 5e-4
    """AdamW weight decay, not applied to 1-D parameters and biases."""
    lr_decay: float = 0.9
    """LambdaLR factor ``max(lr_decay ** (epoch / decay_epochs), lr_floor)``."""
    decay_epochs: float = 21.0
    """Epochs per ``lr_decay`` (and per halving of the BN momentum)."""
    lr_floor: float = 0.02
    """Lowest learning-rate factor."""
    bn_momentum: float = 0.9
    """Initial BatchNorm momentum; it follows ``max(bn_momentum * 0.5 ** (epoch / decay_epochs), bn_floor)``."""
    bn_floor: float = 0.01
    """Lowest BatchNorm momentum."""
    bn_recalibration_batches: int = 4
    """Before each validation, BatchNorm's running statistics are recomputed as the plain mean over this many
    training batches with the current weights ("precise BN"): with a small momentum they trail the weights (the
    eval-mode CD of an 8-object overfit was 42 % above the train-mode one, benchmarks/RESULTS.md). 0: off."""
    steps_per_epoch: int = 0
    """Steps that count as one epoch for the schedules; 0 means one pass over the training models."""
    grad_clip: float = 10.0
    """Gradient-norm clip (official 10)."""
    loss_gt_points: int = 0
    """Random ground-truth points per sample in the training loss (0 = all; a CPU shortcut: the Chamfer cost is
    O(fine x gt)). Validation and evaluation always use every point."""

    # --- validation, logging, checkpoints -------------------------------------------------------------------------
    val_every: int = 200
    """Validate every this many steps (and at the end); 0 never."""
    val_samples: int = 32
    """Validation objects (a fixed subset), view 00."""
    val_batch: int = 8
    """Batch size of the validation forward passes."""
    ckpt_every: int = 25
    """Write ``ckpt-last.pth`` every this many steps (atomically)."""
    log_every: int = 1
    """Write a training-log row every this many steps."""
    out_dir: str = "runs/pointr_small"
    """Run folder: ``ckpt-last.pth``, ``ckpt-best.pth``, ``train_log.csv``, ``val_log.csv``, ``config.yaml``."""
    time_limit_minutes: float = 0.0
    """Stop (validated and checkpointed) after this much wall time; 0 = no limit. ``--resume`` continues."""
    seed: int = 0
    """Seed of the weight init, the sample order and every random draw."""
    num_threads: int = 0
    """torch intra-op threads; 0 keeps torch's default."""
    progress: bool = True
    """Show a tqdm bar."""

    def __post_init__(self):
        check_choice("training config: dataset", self.dataset, ("pcn", "shapenet55"))
        check_choice("training config: input_frame", self.input_frame, FRAMES)
        check_choice("training config: sampling", self.sampling, ("zero_pad", "upsample"))
        checks = [
            (self.steps >= 1 and self.batch_size >= 1, f"need steps >= 1 and batch_size >= 1, got {self.steps}, "
                                                       f"{self.batch_size}"),
            (self.lr > 0 and self.weight_decay >= 0, f"need lr > 0 and weight_decay >= 0, got {self.lr}, "
                                                     f"{self.weight_decay}"),
            (0 < self.lr_decay <= 1 and self.decay_epochs > 0, "need 0 < lr_decay <= 1 and decay_epochs > 0"),
            (self.n_points >= 512, f"n_points must be >= 512 (PoinTr's first FPS stage), got {self.n_points}"),
            (self.ckpt_every >= 1 and self.log_every >= 1, "ckpt_every and log_every must be >= 1"),
        ]
        for ok, message in checks:
            if not ok:
                raise ConfigError(f"training config: {message}")

    @property
    def curriculum_steps(self) -> int | tuple[int, ...]:
        """Steps per curriculum stage, resolving ``stage_steps=0`` to an even split of ``steps``."""
        return self.stage_steps or max(1, self.steps // len(self.stages))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (tuples kept) for checkpoints and YAML."""
        return dataclasses.asdict(self)


PRESETS: dict[str, TrainConfig] = {
    "tiny": TrainConfig(
        model="pointr_tiny", data_root="", n_points=512, complete_points=4096, steps=2, batch_size=2,
        val_every=0, val_samples=2, val_batch=2, ckpt_every=1, loss_gt_points=512, mirror_axes=(0, 1),
        out_dir="runs/tiny", progress=False),
    "pointr_small_procedural": TrainConfig(
        model="pointr_c_small", data_root="data/procedural", partial_dirs=("partial", "partial_lidar"),
        mirror_axes=(0, 1), input_frame="canonical", steps=1300, batch_size=8, lr=5e-4, loss_gt_points=4096,
        bn_momentum=0.02, val_every=150, val_samples=16, ckpt_every=10, num_threads=1, out_dir="runs/pointr_small"),
    "pointr_c_small_procedural": TrainConfig(
        model="pointr_c_small", init_checkpoint="runs/pointr_small/ckpt-last.pth", data_root="data/procedural",
        partial_dirs=("partial", "partial_lidar"), mirror_axes=(0, 1), input_frame="partial", sampling="upsample",
        curriculum=True, steps=1000, stage_steps=60, batch_size=8, lr=2e-4, loss_gt_points=4096, val_every=100,
        bn_momentum=0.02, val_samples=16, ckpt_every=10, num_threads=1, out_dir="runs/pointr_c_small"),
    "pointr_pcn": TrainConfig(model="pointr_pcn", data_root="data/PCN", steps=300 * 604, batch_size=48,
                              out_dir="runs/pointr_pcn"),
}
"""Named presets. ``tiny`` is for tests (a 2-step run on tiny data); the ``*_procedural`` ones are the shipped run
(``scripts/train_pointr_c.sh``); ``pointr_pcn`` is the official PCN recipe (300 epochs at batch 48)."""

def _typed(name: str, value: Any) -> Any:
    """``value`` as field ``name``'s type (lists become tuples, numeric strings floats), or ConfigError."""
    hint = _HINTS[name]
    ok, result = _convert(value, hint)
    if not ok:
        raise ConfigError(f"training config field {name} must be {_describe(hint)}, got {value!r}")
    return result


def _convert(value: Any, hint: Any) -> tuple[bool, Any]:
    """(whether ``value`` fits the type ``hint``, the value converted to it)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        for arg in args:
            ok, result = _convert(value, arg)
            if ok:
                return True, result
        return False, None
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            return False, None
        items = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        if len(items) != len(value):
            return False, None
        converted = [_convert(v, a) for v, a in zip(value, items, strict=True)]
        return all(ok for ok, _ in converted), tuple(v for _, v in converted)
    if hint is float:
        return _to_float(value)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool), value
    if hint is type(None):
        return value is None, None
    return isinstance(value, hint), value


def _to_float(value: Any) -> tuple[bool, Any]:
    """Numbers and numeric strings (YAML 1.1 reads ``1e-4``, without a dot, as a string) that are finite."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        return False, None
    try:
        number = float(value)
    except ValueError:
        return False, None
    return math.isfinite(number), number


def _describe(hint: Any) -> str:
    names = {float: "a finite number", int: "a whole number", bool: "true or false", str: "a string"}
    text = names.get(hint) or str(hint).replace("NoneType", "None")
    return f"a list matching {text}" if typing.get_origin(hint) is tuple else text


def preset(name: str, **overrides: Any) -> TrainConfig:
    """The preset ``name`` with fields replaced by ``overrides``.

    Raises
    ------
    ConfigError
        Unknown preset or field name (the message lists the known ones).
    """
    if name not in PRESETS:
        raise ConfigError(f"unknown training preset {name!r}; known presets: {', '.join(PRESETS)}")
    return override(PRESETS[name], overrides)


def override(config: TrainConfig, overrides: Mapping[str, Any]) -> TrainConfig:
    """``config`` with the given fields replaced (lists become tuples); unknown fields raise ConfigError."""
    known = {f.name for f in fields(TrainConfig)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ConfigError(f"unknown training config field(s) {unknown}; fields are: {', '.join(sorted(known))}")
    if "model" in overrides:
        _check_model(overrides["model"])
    return replace(config, **{k: _typed(k, v) for k, v in overrides.items()})


def _check_model(model: str) -> None:
    from prednbv.completion.pointr import model_config

    model_config(model)  # raises ConfigError naming the registered variants


def load_config(spec: str, overrides: Mapping[str, Any] | None = None) -> TrainConfig:
    """A preset name, or a YAML file of TrainConfig fields (optionally ``preset: NAME`` as its base)."""
    overrides = dict(overrides or {})
    if spec in PRESETS:
        return preset(spec, **overrides)
    if not os.path.isfile(spec):
        raise ConfigError(f"{spec!r} is neither a training preset ({', '.join(PRESETS)}) nor a YAML file")
    import yaml

    try:
        with open(spec, encoding="utf-8") as fh:
            data = yaml.safe_load(fh) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read training config {spec!r}: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"training config {spec!r} must be a mapping of field: value")
    base = data.pop("preset", None)
    config = PRESETS[base] if base in PRESETS else TrainConfig()
    if base is not None and base not in PRESETS:
        raise ConfigError(f"{spec!r}: unknown preset {base!r}; known presets: {', '.join(PRESETS)}")
    return override(override(config, data), overrides)


_HINTS = typing.get_type_hints(TrainConfig)

__all__ = ["TrainConfig", "PRESETS", "preset", "override", "load_config"]
