"""Shape completion: PoinTr in plain PyTorch (CPU and GPU), its checkpoints, losses, metrics and the Completer.

Public API
----------
- :func:`build_pointr` (registered variants ``pointr_pcn``, ``pointr_shapenet55``, ``pointr_small``, a mapping with
  the official YAML model keys, or an official YAML path) and :class:`PoinTr`; ``forward(xyz (B, N, 3)) ->
  (coarse (B, 2M, 3), fine (B, M·S + N, 3))``.
- :func:`load_pointr` / :func:`save_pointr_checkpoint`: the official checkpoint format, loaded safely and strictly;
  ``load_pointr()`` is the shipped PoinTr-C (:data:`DEFAULT_CHECKPOINT`), :func:`default_completer` the planner's
  completer (the shipped PoinTr-C wrapped with its input size).
- :func:`chamfer_l1`, :func:`chamfer_l2` (training losses), :func:`emd_approx`, :func:`emd_exact`,
  :func:`fscore`, :func:`compute_metrics`.
- :class:`Completer` (the planner's interface, in :mod:`prednbv.completion.base`, which does not import torch) and
  :class:`PoinTrCompleter`.

Only :mod:`prednbv.completion.base` is imported eagerly (no torch); the rest loads on first use.
"""

from importlib import import_module

from prednbv.completion.base import Completer, IdentityCompleter

# Everything else imports torch, so it is loaded on first access (PEP 562): `import prednbv.completion.base`
# (what the planner does) then stays torch-free.
_LAZY = {
    "PoinTrCompleter": "completer",
    "load_pointr": "checkpoint",
    "save_pointr_checkpoint": "checkpoint",
    "DEFAULT_CHECKPOINT": "shipped",
    "default_completer": "shipped",
    "chamfer_l1": "losses",
    "chamfer_l2": "losses",
    "ChamferDistanceL1": "losses",
    "ChamferDistanceL2": "losses",
    "emd_approx": "losses",
    "emd_exact": "losses",
    "fscore": "metrics",
    "compute_metrics": "metrics",
    "PoinTr": "pointr",
    "VARIANTS": "pointr",
    "build_pointr": "pointr",
    "model_config": "pointr",
    "count_parameters": "pointr",
}

__all__ = ["Completer", "IdentityCompleter", *_LAZY]


def __getattr__(name: str):
    if name in _LAZY:
        value = getattr(import_module(f"prednbv.completion.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'prednbv.completion' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
