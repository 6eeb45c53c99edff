"""R-7-style launchers (Soyuz, Vostok): a waisted core with four tapering strap-on boosters around its base, each
narrowing to a point against the core, an upper stage, a wide payload fairing with an optional launch-escape tower,
engine bells under every block; 38-52 m tall.

Axis along z, standing on its engine bells. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _rocketry as rk


@dataclasses.dataclass(frozen=True)
class SoyuzParams(_params.Params):
    """Parameters of an R-7-style launcher. Lengths in metres, ratios unitless."""

    height: float = param(46.0, 38.0, 52.0)
    """Overall height (escape tower included), metres, in [38, 52]."""
    core_diameter: float = param(0.064, 0.055, 0.072)
    """Core's widest diameter over height, in [0.055, 0.072]."""
    waist: float = param(0.73, 0.65, 0.85)
    """Core diameter at its base over its widest, in [0.65, 0.85]."""
    booster_length: float = param(0.43, 0.38, 0.48)
    """Strap-on booster length over height, in [0.38, 0.48]."""
    booster_base: float = param(0.9, 0.8, 1.05)
    """Booster base diameter over the core's widest, in [0.8, 1.05]."""
    fairing: float = param(1.25, 1.05, 1.45)
    """Fairing diameter over the core's widest, in [1.05, 1.45]."""
    escape_tower: bool = param(True, choices=(True, False))
    """A launch-escape tower (a spike with a small motor) on the fairing."""


PARAMS = SoyuzParams


def sample_params(rng: np.random.Generator) -> SoyuzParams:
    """Draw R-7-style launcher parameters uniformly from their ranges."""
    return _params.sample(SoyuzParams, rng)


def _booster(p: SoyuzParams, r: float, bell: float, angle: float) -> Part:
    """One strap-on booster leaning on the core: a cone from its base (beside the core) to a tip against it."""
    rb = 0.5 * p.booster_base * 2.0 * r
    length = p.booster_length * p.height
    t = np.linspace(0.0, 1.0, 8)
    radius = rb * (1.0 - t) ** 0.9 + 0.05 * rb * (1.0 - t)
    radius[-1] = 0.0
    dist = (r * p.waist + 0.9 * rb) * (1.0 - t) + 1.02 * r * t
    z = bell + t * length
    c, s = np.cos(angle), np.sin(angle)
    from prednbv.objects._mesh import loft, superellipse

    unit = superellipse(16)
    rings = np.stack([np.stack([dist[k] * c + radius[k] * unit[:, 0], dist[k] * s + radius[k] * unit[:, 1],
                                np.full(16, z[k])], -1) for k in range(len(t) - 1)])
    return loft(rings, None, np.array([dist[-1] * c, dist[-1] * s, z[-1]]))


def build(params: SoyuzParams) -> trimesh.Trimesh:
    """Build the launcher standing on its bells on z = 0, centred at x = y = 0."""
    r = 0.5 * params.core_diameter * params.height
    bell = 0.3 * r + 0.3
    tower = 0.12 * params.height if params.escape_tower else 0.0
    fr = params.fairing * r
    nose = 1.3 * fr
    fairing_top = params.height - tower - nose
    fairing_bottom = fairing_top - 0.17 * params.height
    core_top = fairing_bottom - 0.14 * params.height
    z = [bell, bell + 0.3 * (core_top - bell), core_top, core_top + 0.01, fairing_bottom - 0.8 * (fr - 0.8 * r),
         fairing_bottom, fairing_top]
    radius = [params.waist * r, r, r, 0.85 * r, 0.85 * r, fr, fr]
    parts = [rk.body(z, radius, nose=nose, bluntness=0.7, m=24)]
    angles = np.pi / 4 + np.arange(4) * np.pi / 2
    parts += [_booster(params, r, bell, a) for a in angles]
    base_r = params.waist * r + 0.9 * params.booster_base * r
    centres = np.concatenate([[[0.0, 0.0, 0.0]], rk.ring(4, base_r, np.pi / 4)])
    parts.append(rk.bells((centres[:, None] + rk.ring(4, 0.4 * r, np.pi / 4)[None]).reshape(-1, 3), 0.28 * r, bell))
    if params.escape_tower:
        top = np.array([[0.0, 0.0, params.height - tower - 0.2 * nose]])
        parts.append(struts(top, top + [0, 0, tower], 0.12 * r, 0.05 * r, sides=6))
        parts.append(sections("z", [params.height - 0.45 * tower, params.height - 0.15 * tower, params.height],
                              [0.2 * r, 0.2 * r, 0.0], [0.2 * r, 0.2 * r, 0.0], m=10))
    return MeshBuilder().add(*parts).mesh()
