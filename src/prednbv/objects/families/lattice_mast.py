"""Self-supporting lattice masts (radio, TV, cellular): a triangular or square braced lattice tapering to the top,
service platforms, dish and panel antennas at several levels, and a top antenna pole; 30-120 m tall.

Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, lattice, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class LatticeMastParams(_params.Params):
    """Parameters of a lattice mast. Lengths in metres, ratios unitless."""

    height: float = param(60.0, 30.0, 110.0)
    """Lattice height, metres, in [30, 110]."""
    base: float = param(0.1, 0.06, 0.15)
    """Base circumradius over height, in [0.06, 0.15]."""
    taper: float = param(0.25, 0.1, 0.5)
    """Top circumradius over the base's, in [0.1, 0.5]."""
    chords: int = param(3, choices=(3, 3, 4))
    """Legs: 3 (triangular) or 4 (square)."""
    panels: int = param(10, 6, 16)
    """Braced panels up the mast, in [6, 16]."""
    levels: int = param(2, 1, 3)
    """Antenna levels (a platform with dishes and panels each), in [1, 3]."""
    dishes: int = param(2, 0, 4)
    """Dish antennas per level, in [0, 4]."""
    pole: float = param(0.08, 0.0, 0.15)
    """Top antenna pole length over height, in [0, 0.15]."""


PARAMS = LatticeMastParams


def sample_params(rng: np.random.Generator) -> LatticeMastParams:
    """Draw lattice-mast parameters uniformly from their ranges."""
    return _params.sample(LatticeMastParams, rng)


def _width(p: LatticeMastParams, z: np.ndarray) -> np.ndarray:
    """Circumradius of the lattice at heights z, metres (linear taper)."""
    r0 = p.base * p.height
    return r0 + (r0 * p.taper - r0) * z / p.height


def _antennas(p: LatticeMastParams, leg: float) -> list[Part]:
    """At each level: a platform ring, panel antennas on it and dishes pointing outward."""
    z = p.height * (1.0 - 0.12 * np.arange(p.levels) - 0.04)
    w = _width(p, z)
    parts = [struts(np.stack([0 * z, 0 * z, z], -1), np.stack([0 * z, 0 * z, z + 0.15], -1), w + 0.8, sides=12)]
    a = 2 * np.pi * (np.arange(6) + 0.5) / 6
    ring = np.stack([np.cos(a), np.sin(a), np.zeros(6)], -1)
    panel_c = (ring[None] * (w + 0.6)[:, None, None] + np.stack([0 * z, 0 * z, z + 1.5], -1)[:, None]).reshape(-1, 3)
    parts.append(boxes(panel_c, (0.4, 0.4, 2.4)))
    if p.dishes:
        b = 2 * np.pi * np.arange(p.dishes) / p.dishes
        d = np.stack([np.cos(b), np.sin(b), np.zeros(p.dishes)], -1)
        zd = z - 3.0
        base = d[None] * (_width(p, zd) + 0.3)[:, None, None] + np.stack([0 * zd, 0 * zd, zd], -1)[:, None]
        base = base.reshape(-1, 3)
        dirs = np.tile(d, (p.levels, 1))
        parts.append(struts(base, base + 0.5 * dirs, 0.7 + 0.004 * p.height, 0.2, sides=14))
    return parts


def build(params: LatticeMastParams) -> trimesh.Trimesh:
    """Build the mast standing on z = 0, centred at x = y = 0."""
    r0 = params.base * params.height
    leg = 0.004 * params.height + 0.06
    parts = [lattice([0, 0, 0], [0, 0, params.height], r0, r0 * params.taper, params.panels, params.chords, leg,
                     up=(1.0, 0.0, 0.0))]
    parts += _antennas(params, leg)
    if params.pole > 0.005:
        parts.append(struts([[0, 0, params.height - 1.0]], [[0, 0, params.height * (1.0 + params.pole)]], 0.25,
                            0.08, sides=6))
    parts.append(boxes([[0, 0, 0.25]], [[2.3 * r0, 2.3 * r0, 0.5]]))
    return MeshBuilder().add(*parts).mesh()
