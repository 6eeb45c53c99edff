"""Sounding rockets and missiles: a slender body of one or two finned stages, a long pointed nose, large swept
fins flush with the base of each stage; 6-20 m tall.

Axis along z, standing on its fins and nozzle. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, struts
from prednbv.objects._params import param
from prednbv.objects.families import _rocketry as rk


@dataclasses.dataclass(frozen=True)
class SoundingRocketParams(_params.Params):
    """Parameters of a sounding rocket. Lengths in metres, ratios unitless."""

    height: float = param(12.0, 6.0, 20.0)
    """Overall height, metres, in [6, 20]."""
    diameter: float = param(0.045, 0.03, 0.065)
    """First-stage diameter over height, in [0.03, 0.065]."""
    stages: int = param(2, 1, 2)
    """Finned stages, in [1, 2]."""
    booster_share: float = param(0.4, 0.3, 0.5)
    """First-stage length over the body length (two stages), in [0.3, 0.5]."""
    upper_diameter: float = param(0.75, 0.55, 1.0)
    """Upper-stage diameter over the first stage's, in [0.55, 1.0]."""
    nose: float = param(4.0, 3.0, 6.0)
    """Nose length over its base diameter, in [3, 6]."""
    fins: int = param(4, choices=(3, 4))
    """Fins per stage, 3 or 4."""
    fin_span: float = param(1.6, 1.0, 2.5)
    """Fin span over the stage diameter, in [1.0, 2.5]."""
    fin_chord: float = param(2.5, 1.5, 3.5)
    """Fin root chord over the stage diameter, in [1.5, 3.5]."""


PARAMS = SoundingRocketParams


def sample_params(rng: np.random.Generator) -> SoundingRocketParams:
    """Draw sounding-rocket parameters uniformly from their ranges."""
    return _params.sample(SoundingRocketParams, rng)


def build(params: SoundingRocketParams) -> trimesh.Trimesh:
    """Build the rocket standing on z = 0, centred at x = y = 0."""
    r = 0.5 * params.diameter * params.height
    ru = r * params.upper_diameter if params.stages == 2 else r
    nose = params.nose * 2.0 * ru
    body = params.height - nose
    split = params.booster_share * body if params.stages == 2 else body
    z = [0.0, split, split + 1.5 * (r - ru) + 0.02, body] if params.stages == 2 else [0.0, body]
    radius = [r, r, ru, ru] if params.stages == 2 else [r, r]
    parts = [rk.body(z, radius, nose=nose, bluntness=0.8, m=20)]
    chord = params.fin_chord * 2.0 * r
    parts += rk.fin_set(params.fins, r, chord, chord, params.fin_span * 2.0 * r, sweep=0.25, taper=0.5)
    if params.stages == 2:
        base = split + 1.5 * (r - ru) + 0.02
        chord_u = 0.6 * params.fin_chord * 2.0 * ru
        parts += rk.fin_set(params.fins, ru, base + chord_u, chord_u, 0.7 * params.fin_span * 2.0 * ru, sweep=0.3,
                            taper=0.5, phase=np.pi / params.fins)
    parts.append(struts([[0.0, 0.0, 0.02 * params.height]], [[0.0, 0.0, -0.25 * r]], 0.6 * r, 0.75 * r, sides=12))
    return MeshBuilder().add(*parts).mesh()
