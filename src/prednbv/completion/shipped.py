"""The completer the ``prednbv`` planner uses by default: the shipped PoinTr-C checkpoint if present.

``--checkpoint FILE`` overrides it; without either, the planner falls back to the observed cloud (no prediction)
and says so in one line on stderr.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import NamedTuple

CHECKPOINT_DIR = Path(__file__).resolve().parents[1] / "checkpoints"
DEFAULT_CHECKPOINT = CHECKPOINT_DIR / "pointr_c_small.pth"
"""The PoinTr-C checkpoint shipped with the package (trained on the procedural objects)."""


class CompleterChoice(NamedTuple):
    """A completer and what it is, for results and reports ("PoinTr-C (pointr_c_small.pth)", "observed cloud")."""

    completer: object
    description: str


def default_completer(checkpoint=None, device: str = "cpu", warn=None) -> CompleterChoice:
    """The completer for the ``prednbv`` planner.

    checkpoint : a PoinTr checkpoint file; None uses :data:`DEFAULT_CHECKPOINT` when it exists.
    warn : called with a one-line message when falling back (default: print it on stderr).
    Raises InputFileError for a given checkpoint that does not exist, CheckpointError if it cannot be loaded.
    """
    from prednbv.errors import InputFileError

    if checkpoint is not None:
        path = Path(checkpoint)
        if not path.is_file():
            raise InputFileError(f"{path}: no such checkpoint file; pass a PoinTr .pth file or leave out --checkpoint")
        return CompleterChoice(load_completer(path, device), f"PoinTr ({path.name})")
    if DEFAULT_CHECKPOINT.is_file():
        return CompleterChoice(load_completer(DEFAULT_CHECKPOINT, device), f"PoinTr-C ({DEFAULT_CHECKPOINT.name})")
    from prednbv.completion.base import IdentityCompleter

    message = (f"warning: no shipped PoinTr-C checkpoint at {DEFAULT_CHECKPOINT}; the prednbv planner predicts "
               "with the observed cloud itself (pass --checkpoint FILE for a trained model)")
    (warn or _stderr)(message)
    return CompleterChoice(IdentityCompleter(), "observed cloud (no checkpoint)")


def load_completer(path: Path, device: str = "cpu"):
    """A PoinTrCompleter from ``path``: its stored config, else the YAML of the same stem beside it, whose
    ``input: n_points`` (if any) sets how many points the model is fed."""
    from prednbv.completion import PoinTrCompleter, load_pointr

    model = load_pointr(path, map_location=device)
    return PoinTrCompleter(model, num_input=_input_points(path.with_suffix(".yaml")), device=device)


def _input_points(yaml_path: Path, default: int = 2048) -> int:
    if not yaml_path.is_file():
        return default
    import yaml

    section = (yaml.safe_load(yaml_path.read_text()) or {}).get("input") or {}
    return int(section.get("n_points", default))


def _stderr(message: str) -> None:
    print(message, file=sys.stderr)
