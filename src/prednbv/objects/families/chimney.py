"""Industrial chimneys: a tapering round stack on a plinth with projecting bands, a service platform near the
top, and optionally a boiler house at its foot; 30-150 m tall.

Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, boxes, sections, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class ChimneyParams(_params.Params):
    """Parameters of a chimney. Lengths in metres, ratios unitless."""

    height: float = param(80.0, 30.0, 150.0)
    """Stack height, metres, in [30, 150]."""
    diameter: float = param(0.08, 0.06, 0.11)
    """Base diameter over height, in [0.06, 0.11]."""
    taper: float = param(0.6, 0.4, 0.85)
    """Top diameter over base diameter, in [0.4, 0.85]."""
    bands: int = param(3, 0, 6)
    """Projecting bands up the stack, in [0, 6]."""
    house: bool = param(True, choices=(True, False))
    """A boiler house at the foot."""
    house_size: float = param(1.0, 0.6, 1.6)
    """Boiler house length over (10 m + 0.15 x the stack height), in [0.6, 1.6]."""


PARAMS = ChimneyParams


def sample_params(rng: np.random.Generator) -> ChimneyParams:
    """Draw chimney parameters uniformly from their ranges."""
    return _params.sample(ChimneyParams, rng)


def build(params: ChimneyParams) -> trimesh.Trimesh:
    """Build the chimney standing on z = 0, centred at x = y = 0."""
    h, r0 = params.height, 0.5 * params.diameter * params.height
    r1 = r0 * params.taper
    parts = [sections("z", [0.0, 0.03 * h, 0.03 * h, h], [1.2 * r0, 1.2 * r0, r0, r1], [1.2 * r0, 1.2 * r0, r0, r1],
                      m=24)]
    z = np.linspace(0.35, 0.95, params.bands) * h if params.bands else np.zeros(0)
    if len(z):
        r = r0 + (r1 - r0) * z / h + 0.3
        parts.append(struts(np.stack([0 * z, 0 * z, z], -1), np.stack([0 * z, 0 * z, z + 0.02 * h], -1), r, sides=24))
    zp = 0.9 * h
    parts.append(struts([[0, 0, zp]], [[0, 0, zp + 0.4]], r0 + (r1 - r0) * 0.9 + 1.2, sides=24))
    if params.house:
        length = params.house_size * (10.0 + 0.15 * h)
        x = 1.2 * r0 + 0.5 * length + 1.0
        parts.append(boxes([[x, 0, 0.1 * length]], [[length, 0.6 * length, 0.2 * length]]))
    return MeshBuilder().add(*parts).mesh()
