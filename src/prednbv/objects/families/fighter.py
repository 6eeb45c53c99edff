"""Fighter jets: a slender, flattened fuselage with a pointed radome, a bubble canopy, side or chin intakes, thin
mid-set wings (delta, trapezoidal or swept), canards on some deltas, one fin or two canted fins, one or two
exhaust nozzles; 14-22 m long.

Nose at +x, span along y; resting on its landing gear. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _airframe as af


@dataclasses.dataclass(frozen=True)
class FighterParams(_params.Params):
    """Parameters of a fighter. Lengths in metres, ratios unitless, angles in degrees."""

    length: float = param(16.0, 14.0, 22.0)
    """Fuselage length, metres, in [14, 22]."""
    span_ratio: float = param(0.66, 0.55, 0.8)
    """Wing span over length, in [0.55, 0.8]."""
    width: float = param(0.065, 0.055, 0.08)
    """Fuselage half-width over length, in [0.055, 0.08]."""
    wing: str = param("trapezoid", choices=("delta", "trapezoid", "swept"))
    """Wing planform: 'delta', 'trapezoid' (F-16-like) or 'swept'."""
    sweep: float = param(0.5, 0.0, 1.0)
    """Position of the leading-edge sweep within the planform's range (delta 50-60, trapezoid 30-42, swept
    35-48 degrees), in [0, 1]."""
    canards: bool = param(False, choices=(True, False))
    """Canard foreplanes (deltas only; other planforms get a horizontal tail)."""
    fins: int = param(1, 1, 2)
    """One fin on the centreline or two canted ones, in [1, 2]."""
    fin_cant: float = param(18.0, 8.0, 28.0)
    """Outward cant of twin fins, degrees, in [8, 28]."""
    engines: int = param(1, 1, 2)
    """Exhaust nozzles, in [1, 2]."""
    intakes: str = param("side", choices=("side", "side", "chin"))
    """Air intakes on both flanks ('side') or one under the nose ('chin')."""


PARAMS = FighterParams
_SWEEP = {"delta": (50.0, 60.0), "trapezoid": (30.0, 42.0), "swept": (35.0, 48.0)}
_ROOT_CHORD = {"delta": 0.5, "trapezoid": 0.3, "swept": 0.3}
_TAPER = {"delta": 0.08, "trapezoid": 0.3, "swept": 0.35}


def sample_params(rng: np.random.Generator) -> FighterParams:
    """Draw fighter parameters uniformly from their ranges."""
    return _params.sample(FighterParams, rng)


def _fuselage(p: FighterParams) -> Part:
    """The flattened body from the nozzles (x = 0) to the radome's tip (x = length)."""
    t = np.array([0.0, 0.05, 0.3, 0.6, 0.72, 0.82, 0.9, 0.96, 1.0])
    w = p.width * p.length * np.array([0.8 + 0.35 * (p.engines - 1), 1.0, 1.0, 1.0, 0.8, 0.6, 0.42, 0.22, 0.0])
    h = p.width * p.length * np.array([0.7, 0.8, 0.85, 0.85, 0.8, 0.65, 0.45, 0.25, 0.0])
    zc = p.width * p.length * np.array([0.05, 0.0, 0.0, 0.0, 0.0, -0.05, -0.1, -0.12, -0.14])
    return sections("x", t * p.length, w, h, 0.0, zc, m=20, power=2.4)


def _intakes(p: FighterParams) -> Part:
    """Side intakes (two lofts flanking the body) or one chin intake under it, open end forward."""
    r = p.width * p.length
    t = np.array([0.35, 0.45, 0.62, 0.64])
    half = 0.38 * r * np.array([0.0, 0.9, 1.0, 0.9])
    if p.intakes == "chin":
        return sections("x", t * p.length, 1.1 * half, 0.85 * half, 0.0, -0.75 * r, m=12, power=3.0)
    left = sections("x", t * p.length, 0.8 * half, 1.1 * half, 1.05 * r, -0.25 * r, m=12, power=3.0)
    right = sections("x", t * p.length, 0.8 * half, 1.1 * half, -1.05 * r, -0.25 * r, m=12, power=3.0)
    from prednbv.objects._mesh import concat

    return concat([left, right])


def _wings(p: FighterParams) -> list[Part]:
    """Main wings, and canards or a horizontal tail."""
    lo, hi = _SWEEP[p.wing]
    sweep = lo + p.sweep * (hi - lo)
    chord = _ROOT_CHORD[p.wing] * p.length
    half = 0.5 * p.span_ratio * p.length
    root = np.array([0.12 * p.length + chord, 0.0, -0.1 * p.width * p.length])
    parts = [af.wing_pair(root, half, chord, _TAPER[p.wing], sweep, -2.0 if p.wing == "delta" else 0.0, 0.05)]
    if p.wing == "delta" and p.canards:
        root = np.array([0.76 * p.length, 0.0, 0.3 * p.width * p.length])
        parts.append(af.wing_pair(root, 0.22 * p.span_ratio * p.length, 0.1 * p.length, 0.35, 45.0, 3.0, 0.05))
    elif p.wing != "delta":
        root = np.array([0.2 * p.length, 0.0, 0.0])
        parts.append(af.wing_pair(root, 0.28 * p.span_ratio * p.length, 0.17 * p.length, 0.35, 40.0, -5.0, 0.05))
    return parts


def _tail(p: FighterParams) -> list[Part]:
    """One fin, or two canted fins over the engines; exhaust nozzles."""
    r = p.width * p.length
    chord = 0.2 * p.length
    if p.fins == 1:
        fin = af.fins([0.03 * p.length + chord, 0.0, 0.6 * r], 0.2 * p.length, chord, 0.35, 45.0, 0.0, 0.05)
    else:
        fin = af.fins([0.07 * p.length + chord, 0.6 * r, 0.6 * r], 0.16 * p.length, 0.9 * chord, 0.35, 40.0,
                      p.fin_cant, 0.05)
    ys = np.array([0.0]) if p.engines == 1 else np.array([-0.45, 0.45]) * r
    centres = np.stack([np.zeros_like(ys), ys, np.full_like(ys, 0.05 * r)], -1)
    nozzle_r = (0.5 if p.engines == 1 else 0.42) * r
    nozzles = struts(centres + [0.05 * p.length, 0, 0], centres - [0.06 * p.length, 0, 0], nozzle_r, 0.85 * nozzle_r,
                     sides=14)
    return [fin, nozzles]


def build(params: FighterParams) -> trimesh.Trimesh:
    """Build the fighter resting on its gear on z = 0, centred at x = y = 0."""
    r = params.width * params.length
    parts = [_fuselage(params), _intakes(params), *_wings(params), *_tail(params)]
    parts.append(af.canopy([0.74 * params.length, 0.0, 0.7 * r], 0.2 * params.length, 1.0 * r, 0.9 * r))
    ground = af.lowest(parts) - 0.9
    x_main = 0.42 * params.length
    feet = np.array([[x_main, 1.1 * r, ground], [x_main, -1.1 * r, ground], [0.8 * params.length, 0.0, ground]])
    parts += af.gear(feet, -0.5 * r, 0.35)
    return MeshBuilder().add(*parts).mesh()
