"""Propeller aircraft: a light single with a nose propeller (high wing on struts or a low wing, 10-14 m span), a
twin turboprop (14-30 m, optionally a T-tail) or a four-engine military transport (28-42 m, high wing, upswept
tail); 2-6 bladed propellers at a random angle, tricycle gear.

Nose at +x, span along y; resting on its gear. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, struts
from prednbv.objects._params import param
from prednbv.objects.families import _airframe as af


@dataclasses.dataclass(frozen=True)
class PropellerParams(_params.Params):
    """Parameters of a propeller aircraft. Lengths in metres, ratios unitless, angles in degrees."""

    layout: str = param("twin", choices=("single", "twin", "quad"))
    """Engines: 'single' (nose), 'twin' or 'quad' (wing nacelles)."""
    size: float = param(0.5, 0.0, 1.0)
    """Position of the span within the layout's range (single 10-14, twin 14-30, quad 28-42 m), in [0, 1]."""
    length_ratio: float = param(0.85, 0.7, 0.98)
    """Fuselage length over span, in [0.7, 0.98]."""
    diameter: float = param(0.12, 0.1, 0.14)
    """Fuselage diameter over its length, in [0.1, 0.14]."""
    chord: float = param(0.12, 0.1, 0.145)
    """Wing root chord over span, in [0.1, 0.145]."""
    taper: float = param(0.6, 0.45, 0.8)
    """Tip chord over root chord, in [0.45, 0.8]."""
    high_wing: bool = param(True, choices=(True, False))
    """Wing on top of the fuselage (quads always), else under it."""
    t_tail: bool = param(False, choices=(True, False, False))
    """Stabiliser on the fin's top (twins only)."""
    blades: int = param(3, 2, 6)
    """Blades per propeller, in [2, 6]."""
    blade_angle: float = param(0.0, 0.0, 180.0)
    """Rotation of the propellers about their axes, degrees, in [0, 180]."""


PARAMS = PropellerParams
_SPAN = {"single": (10.0, 14.0), "twin": (14.0, 30.0), "quad": (28.0, 42.0)}
_PROP = {"single": 0.085, "twin": 0.07, "quad": 0.05}


def sample_params(rng: np.random.Generator) -> PropellerParams:
    """Draw propeller-aircraft parameters uniformly from their ranges."""
    return _params.sample(PropellerParams, rng)


def _span(p: PropellerParams) -> float:
    lo, hi = _SPAN[p.layout]
    return lo + p.size * (hi - lo)


def _engines(p: PropellerParams, span: float, root_le: np.ndarray, chord: float, length: float,
             r: float) -> list[Part]:
    """A nose propeller, or wing nacelles with propellers ahead of the leading edge."""
    prop_r = _PROP[p.layout] * span
    phase = np.radians(p.blade_angle)
    if p.layout == "single":
        return af.propellers(np.array([[length + 0.02 * length, 0.0, -0.2 * r]]), prop_r, p.blades, phase)
    stations = np.array([0.3]) if p.layout == "twin" else np.array([0.27, 0.55])
    y = np.concatenate([stations, -stations]) * 0.5 * span
    d = 0.45 * chord
    front = np.stack([np.full_like(y, root_le[0] + 0.9 * d), y, np.full_like(y, root_le[2] - 0.1 * d)], -1)
    parts = [af.nacelles(front, d, 0.9 * chord + 0.9 * d)]
    return parts + af.propellers(front + [0.1 * d, 0.0, 0.0], prop_r, p.blades, phase)


def _struts(span: float, root_le: np.ndarray, chord: float, r: float) -> Part:
    """Wing struts of a high-wing single, from the lower fuselage to mid-span."""
    x = root_le[0] - 0.35 * chord
    low = np.array([[x, 0.8 * r, -0.6 * r], [x, -0.8 * r, -0.6 * r]])
    return struts(low, low * [1, 0, 1] + [0, 0, root_le[2] + 0.6 * r] + np.array([[0, 0.28 * span, 0],
                                                                                      [0, -0.28 * span, 0]]),
                  0.05, sides=6)


def _tail(p: PropellerParams, span: float, length: float, r: float) -> list[Part]:
    """A fin and a stabiliser on the tail cone or (twin T-tail) on the fin's top."""
    chord = 0.16 * length
    height = 2.5 * r
    root = np.array([0.02 * length + chord, 0.0, 0.7 * r])
    parts = [af.fins(root, height, chord, 0.55, 30.0, 0.0, 0.11)]
    if p.t_tail and p.layout == "twin":
        stab = root + [-height * np.tan(np.radians(30.0)), 0.0, height]
        parts.append(af.wing_pair(stab, 0.18 * span, 0.5 * chord, 0.6, 8.0, 0.0, 0.1))
    else:
        parts.append(af.wing_pair([0.03 * length + 0.8 * chord, 0.0, 0.45 * r], 0.18 * span, 0.65 * chord, 0.6,
                                  8.0, 2.0, 0.1))
    return parts


def build(params: PropellerParams) -> trimesh.Trimesh:
    """Build the aircraft resting on its gear on z = 0, centred at x = y = 0."""
    span = _span(params)
    length = span * params.length_ratio
    r = 0.5 * params.diameter * length
    chord = params.chord * span
    high = params.high_wing or params.layout == "quad"
    root_le = np.array([0.62 * length, 0.0, 0.85 * r if high else -0.6 * r])
    tail_sweep = 0.9 if params.layout == "quad" else 0.7
    parts = [af.tube_fuselage(length, r, 1.05 * r, 0.12, 0.32, tail_sweep, nose_drop=0.1, nose_power=0.35),
             af.wing_pair(root_le, 0.5 * span, chord, params.taper, 2.0, 1.5 if high else 5.0, 0.15)]
    parts += _engines(params, span, root_le, chord, length, r) + _tail(params, span, length, r)
    if params.layout == "single" and high:
        parts.append(_struts(span, root_le, chord, r))
    ground = af.lowest(parts) - 0.3
    x_main = root_le[0] - 0.8 * chord
    y_main = 1.2 * r if params.layout != "twin" else 0.3 * 0.5 * span
    feet = np.array([[x_main, y_main, ground], [x_main, -y_main, ground], [0.86 * length, 0.0, ground]])
    parts += af.gear(feet, (root_le[2] if params.layout == "twin" else -0.6 * r), 0.2 + 0.012 * span)
    return MeshBuilder().add(*parts).mesh()
