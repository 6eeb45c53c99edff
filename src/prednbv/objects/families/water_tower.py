"""Water towers: a tank (a sphere, a cylinder with a conical floor and roof, or a concrete 'mushroom' bowl) on
one concrete column or on 4-8 braced steel legs; 18-55 m tall.

Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, ellipsoids, sections, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class WaterTowerParams(_params.Params):
    """Parameters of a water tower. Lengths in metres, ratios unitless."""

    height: float = param(30.0, 15.0, 45.0)
    """Height of the tank's floor, metres, in [15, 45]."""
    tank: float = param(12.0, 7.0, 20.0)
    """Tank diameter, metres, in [7, 20]."""
    tank_shape: str = param("cylinder", choices=("sphere", "cylinder", "bowl"))
    """Tank: 'sphere', 'cylinder' (conical floor and roof) or 'bowl' (a flared concrete cup)."""
    support: str = param("legs", choices=("legs", "column"))
    """Support: braced steel 'legs' or one concrete 'column'."""
    legs: int = param(4, 4, 8)
    """Steel legs, in [4, 8]."""
    spread: float = param(0.8, 0.6, 1.1)
    """Leg footprint radius over the tank radius, in [0.6, 1.1]."""
    column: float = param(0.35, 0.25, 0.5)
    """Column diameter over the tank diameter, in [0.25, 0.5]."""


PARAMS = WaterTowerParams


def sample_params(rng: np.random.Generator) -> WaterTowerParams:
    """Draw water-tower parameters uniformly from their ranges."""
    return _params.sample(WaterTowerParams, rng)


def _tank(p: WaterTowerParams, z0: float) -> Part:
    """The tank from its floor at ``z0`` up."""
    r = 0.5 * p.tank
    if p.tank_shape == "sphere":
        return ellipsoids([[0, 0, z0 + r]], [r], m=20, k=10)
    if p.tank_shape == "cylinder":
        z = z0 + np.array([0.0, 0.3 * r, 0.3 * r + 1.1 * r, 0.3 * r + 1.1 * r + 0.35 * r])
        return sections("z", z, [0.3 * r, r, r, 0.0], [0.3 * r, r, r, 0.0], m=20)
    z = z0 + np.array([0.0, 0.5 * r, 0.95 * r, 1.05 * r, 1.2 * r])
    rad = r * np.array([0.35, 0.85, 1.0, 1.0, 0.0])
    return sections("z", z, rad, rad, m=20)


def _legs(p: WaterTowerParams, z0: float) -> list[Part]:
    """Steel legs from the ground to the tank's rim, a central riser pipe, and two rings of braces."""
    r = 0.5 * p.tank
    a = 2 * np.pi * np.arange(p.legs) / p.legs
    ring = np.stack([np.cos(a), np.sin(a), np.zeros(p.legs)], -1)
    feet = ring * p.spread * r
    tops = ring * 0.85 * r + [0, 0, z0 + 0.3 * r]
    parts = [struts(feet, tops, 0.015 * p.height + 0.15, sides=6),
             struts([[0, 0, 0]], [[0, 0, z0 + 0.1]], 0.6, sides=10)]
    levels = np.array([0.35, 0.7])
    pts = feet[None] + levels[:, None, None] * (tops - feet)[None]
    parts.append(struts(pts.reshape(-1, 3), np.roll(pts, -1, axis=1).reshape(-1, 3), 0.12, sides=4))
    return parts


def build(params: WaterTowerParams) -> trimesh.Trimesh:
    """Build the water tower standing on z = 0, centred at x = y = 0."""
    z0 = params.height
    if params.support == "legs":
        support = _legs(params, z0)
    else:
        cr = 0.5 * params.column * params.tank
        support = [sections("z", [0.0, 0.4, 0.4, z0 + 0.1], [1.3 * cr, 1.3 * cr, cr, cr], [1.3 * cr, 1.3 * cr, cr, cr],
                            m=16)]
    return MeshBuilder().add(_tank(params, z0), *support).mesh()
