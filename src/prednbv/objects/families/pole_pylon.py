"""Tubular power-line pylons: a tapered steel monopole with two or three levels of cross-arms, or an H-frame portal
(two poles and a cross beam), with insulator strings hanging from every arm tip; 15-45 m tall.

Arms along y. Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, sections, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class PolePylonParams(_params.Params):
    """Parameters of a tubular pylon. Lengths in metres, ratios unitless."""

    kind: str = param("monopole", choices=("monopole", "monopole", "portal"))
    """'monopole' (one pole with arms) or 'portal' (two poles and a cross beam)."""
    height: float = param(30.0, 15.0, 45.0)
    """Pole height, metres, in [15, 45]."""
    diameter: float = param(0.05, 0.035, 0.07)
    """Pole base diameter over height, in [0.035, 0.07]."""
    levels: int = param(2, 1, 3)
    """Monopole: cross-arm levels, in [1, 3]."""
    reach: float = param(0.18, 0.12, 0.3)
    """Cross-arm reach from the axis (monopole) or portal half-width over height, in [0.12, 0.3]."""
    insulator: float = param(0.08, 0.05, 0.12)
    """Insulator string length over height, in [0.05, 0.12]."""


PARAMS = PolePylonParams


def sample_params(rng: np.random.Generator) -> PolePylonParams:
    """Draw tubular-pylon parameters uniformly from their ranges."""
    return _params.sample(PolePylonParams, rng)


def _pole(x: float, y: float, h: float, r0: float) -> Part:
    """One tapered octagonal pole from z = 0 to ``h`` at (x, y)."""
    return sections("z", [0.0, h], [r0, 0.45 * r0], [r0, 0.45 * r0], x, y, m=8, phase=np.pi / 8)


def _insulators(tips: np.ndarray, length: float) -> Part:
    """Insulator strings hanging from ``tips`` (B, 3)."""
    return struts(tips, tips - [0, 0, length], 0.18, sides=8)


def build(params: PolePylonParams) -> trimesh.Trimesh:
    """Build the pylon standing on z = 0, centred at x = y = 0."""
    h, r0 = params.height, 0.5 * params.diameter * params.height
    reach = params.reach * h
    ins = params.insulator * h
    if params.kind == "monopole":
        z = h * (0.95 - 0.16 * np.arange(params.levels))
        arms = np.stack([0 * z, 0 * z, z], -1)
        tips = np.concatenate([arms + [0, reach, 0], arms - [0, reach, 0]])
        parts = [_pole(0.0, 0.0, h, r0), struts(np.concatenate([arms, arms]), tips, 0.25 * r0 + 0.05, 0.1, sides=6)]
    else:
        parts = [_pole(0.0, reach, h, 0.8 * r0), _pole(0.0, -reach, h, 0.8 * r0),
                 boxes([[0, 0, 0.92 * h]], [[0.8 * r0, 2.0 * reach + 3.0, 0.8 * r0]])]
        tips = np.array([[0, reach + 1.2, 0.92 * h], [0, 0, 0.92 * h], [0, -reach - 1.2, 0.92 * h]])
    parts.append(_insulators(tips, ins))
    return MeshBuilder().add(*parts).mesh()
