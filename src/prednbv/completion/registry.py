"""Completers by name, one registry for the extension point (as timm's ``register_model``).

``make_completer("symmetry")`` is what ``prednbv complete --completer symmetry`` and ``benchmarks/bench_real_partial.py
--completer symmetry`` build. ``pointr_c`` is the shipped PoinTr-C (or any ``checkpoint``), ``symmetry`` the training-
free :class:`~prednbv.completion.symmetry.SymmetryCompleter`, ``symmetry_fill`` the same with the observed cloud's gaps
filled (chords up to 12 % of the radius, 16 % in a cloud of scan lines) and PoinTr-C's 6144 output points,
``symmetry_free`` the same without gravity (axes and mirror planes in any orientation, from the cloud's principal
directions: Table I's perturbed objects), ``symmetry_pointr`` the symmetry completer with PoinTr-C (or ``checkpoint``)
as the witness of its weaker hypotheses, ``identity`` the observed cloud itself (no prediction).
"""

from __future__ import annotations

from collections.abc import Callable

from prednbv.completion.shipped import CompleterChoice, default_completer
from prednbv.errors import ConfigError, check_choice

__all__ = ["COMPLETERS", "make_completer", "register_completer"]

#: name -> factory(checkpoint, device) -> CompleterChoice
COMPLETERS: dict[str, Callable[..., CompleterChoice]] = {}


def register_completer(name: str):
    """Decorator: register ``factory(checkpoint=None, device='cpu') -> CompleterChoice`` under ``name``."""
    def wrap(factory):
        COMPLETERS[name] = factory
        return factory
    return wrap


@register_completer("pointr_c")
def _pointr_c(checkpoint=None, device: str = "cpu") -> CompleterChoice:
    return default_completer(checkpoint, device)


@register_completer("symmetry")
def _symmetry(checkpoint=None, device: str = "cpu") -> CompleterChoice:
    from prednbv.completion.symmetry import SymmetryCompleter

    _no_checkpoint("symmetry", checkpoint)
    return CompleterChoice(SymmetryCompleter(), "symmetry of the observed cloud (no training)")


@register_completer("symmetry_fill")
def _symmetry_fill(checkpoint=None, device: str = "cpu") -> CompleterChoice:
    from prednbv.completion.symmetry import SymmetryCompleter

    _no_checkpoint("symmetry_fill", checkpoint)
    return CompleterChoice(SymmetryCompleter(num_points=6144, fill_gap=0.12, line_fill_gap=0.16),
                           "symmetry of the observed cloud with its gaps filled, 6144 points (no training)")


@register_completer("symmetry_free")
def _symmetry_free(checkpoint=None, device: str = "cpu") -> CompleterChoice:
    from prednbv.completion.symmetry import SymmetryCompleter

    _no_checkpoint("symmetry_free", checkpoint)
    return CompleterChoice(SymmetryCompleter(num_points=6144, fill_gap=0.12, line_fill_gap=0.16, orientation="free"),
                           "symmetry of the observed cloud in any orientation (gravity not assumed), gaps filled, "
                           "6144 points (no training)")


@register_completer("symmetry_pointr")
def _symmetry_pointr(checkpoint=None, device: str = "cpu") -> CompleterChoice:
    from prednbv.completion.symmetry import SymmetryCompleter

    witness = default_completer(checkpoint, device)
    return CompleterChoice(SymmetryCompleter(witness=witness.completer),
                           f"symmetry of the observed cloud, weaker symmetries where {witness.description} agrees")


@register_completer("identity")
def _identity(checkpoint=None, device: str = "cpu") -> CompleterChoice:
    from prednbv.completion.base import IdentityCompleter

    _no_checkpoint("identity", checkpoint)
    return CompleterChoice(IdentityCompleter(), "observed cloud (no prediction)")


def _no_checkpoint(name: str, checkpoint) -> None:
    if checkpoint is not None:
        raise ConfigError(f"the {name} completer needs no checkpoint; drop --checkpoint or use --completer pointr_c")


def make_completer(name: str = "pointr_c", checkpoint=None, device: str = "cpu") -> CompleterChoice:
    """The registered completer ``name`` and its description; ConfigError naming the choices for an unknown one."""
    check_choice("completer", name, tuple(COMPLETERS), ConfigError)
    return COMPLETERS[name](checkpoint=checkpoint, device=device)
