"""Airliners: a long circular tube with a pointed nose, a low swept wing with winglets, two or four engines
under the wings or two on the rear fuselage (then a T-tail), an optional upper deck; 24-65 m span.

Nose at +x, span along y; resting on its landing gear. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, sections
from prednbv.objects._params import param
from prednbv.objects._wing import panels
from prednbv.objects.families import _airframe as af


@dataclasses.dataclass(frozen=True)
class AirlinerParams(_params.Params):
    """Parameters of an airliner. Lengths in metres, ratios unitless, angles in degrees."""

    span: float = param(36.0, 24.0, 65.0)
    """Wing span, metres, in [24, 65]."""
    length_ratio: float = param(1.05, 0.9, 1.25)
    """Fuselage length over span, in [0.9, 1.25]."""
    diameter: float = param(0.1, 0.085, 0.11)
    """Fuselage diameter over its length, in [0.085, 0.11]."""
    wing_chord: float = param(0.17, 0.14, 0.2)
    """Wing root chord over span, in [0.14, 0.2]."""
    taper: float = param(0.28, 0.2, 0.35)
    """Tip chord over root chord, in [0.2, 0.35]."""
    sweep: float = param(27.0, 22.0, 36.0)
    """Leading-edge sweep, degrees, in [22, 36]."""
    dihedral: float = param(5.0, 3.0, 7.0)
    """Dihedral, degrees, in [3, 7]."""
    layout: str = param("wing2", choices=("wing2", "wing2", "wing2", "wing4", "rear2"))
    """Engines: 'wing2', 'wing4' (under the wings) or 'rear2' (on the rear fuselage, with a T-tail)."""
    engine_diameter: float = param(0.5, 0.4, 0.6)
    """Nacelle diameter over fuselage diameter, in [0.4, 0.6]."""
    winglets: bool = param(True, choices=(True, False))
    """Winglets at the wing tips."""
    upper_deck: bool = param(False, choices=(False, False, False, True))
    """A hump over the forward fuselage (a 747-style upper deck)."""
    fin_height: float = param(1.6, 1.3, 2.0)
    """Fin height over fuselage diameter, in [1.3, 2.0]."""


PARAMS = AirlinerParams


def sample_params(rng: np.random.Generator) -> AirlinerParams:
    """Draw airliner parameters uniformly from their ranges; rear engines go to spans of 24-36 m, four engines to
    40-65 m, upper decks to four-engine spans over 55 m."""
    p = _params.sample(AirlinerParams, rng)
    t = (p.span - 24.0) / 41.0
    if p.layout == "rear2":
        p = dataclasses.replace(p, span=24.0 + 12.0 * t)
    elif p.layout == "wing4":
        p = dataclasses.replace(p, span=40.0 + 25.0 * t)
    return dataclasses.replace(p, upper_deck=p.upper_deck and p.layout == "wing4" and p.span > 55.0)


def _dims(p: AirlinerParams) -> tuple[float, float, float, np.ndarray]:
    """Fuselage length, radius, root chord and the right wing's root leading edge (3,)."""
    length = p.span * p.length_ratio
    r = 0.5 * p.diameter * length
    return length, r, p.wing_chord * p.span, np.array([0.56 * length, 0.0, -0.55 * r])


def _wing(p: AirlinerParams, root_le: np.ndarray, chord: float) -> list[Part]:
    """The wing pair and, optionally, winglets rising from the tips."""
    half = 0.5 * p.span
    parts = [af.wing_pair(root_le, half, chord, p.taper, p.sweep, p.dihedral, 0.12)]
    if p.winglets:
        tip, tip_chord = af.wing_tip(root_le, half, chord, p.taper, p.sweep, p.dihedral)
        rise = 0.06 * half + 0.5
        tips = np.stack([tip, tip * [1, -1, 1]])
        parts.append(panels(tips, tips + [-0.8 * tip_chord, 0, rise], tip_chord, 0.4 * tip_chord, (-1, 0, 0),
                            (0, 1, 0), 0.09))
    return parts


def _wing_engines(p: AirlinerParams, root_le: np.ndarray, chord: float, r: float) -> list[Part]:
    """Nacelles hung forward of the wing's leading edge on pylons."""
    d = p.engine_diameter * 2.0 * r
    stations = [0.34] if p.layout == "wing2" else [0.3, 0.6]
    y = np.array(stations) * 0.5 * p.span
    le = root_le + np.stack([-y * np.tan(np.radians(p.sweep)), y, y * np.tan(np.radians(p.dihedral))], -1)
    le = np.concatenate([le, le * [1, -1, 1]])
    front = le + [0.9 * d, 0.0, -0.7 * d]
    pylon = af.pylon_boxes(le - [0.2 * chord, 0, 0], front - [0.9 * d, 0, 0], 0.5 * chord, 0.12 * d)
    return [af.nacelles(front, d, 2.0 * d), pylon]


def _rear_engines(p: AirlinerParams, length: float, r: float) -> list[Part]:
    """Two nacelles on short pylons either side of the rear fuselage."""
    d = p.engine_diameter * 2.0 * r * 0.8
    y = r + 0.75 * d
    front = np.array([[0.3 * length, y, 0.45 * r], [0.3 * length, -y, 0.45 * r]])
    pylon = af.pylon_boxes(front * [1, 0.5, 1] - [d, 0, 0], front * [1, 0.5, 1] - [d, 0, 0.01], 0.8 * d, 2 * y)
    return [af.nacelles(front, d, 2.3 * d), pylon]


def _tail(p: AirlinerParams, length: float, r: float) -> list[Part]:
    """Fin and a stabiliser on the tail cone, or on the fin's top (T-tail) with rear engines."""
    height = p.fin_height * 2.0 * r
    chord = 0.17 * length
    fin_root = np.array([0.03 * length + chord, 0.0, 0.75 * r])
    parts = [af.fins(fin_root, height, chord, 0.45, 38.0, 0.0, 0.11)]
    if p.layout == "rear2":
        root = fin_root + [-height * np.tan(np.radians(38.0)) + 0.05 * chord, 0.0, height]
        stab_chord = 0.45 * chord
    else:
        root = np.array([0.02 * length + 0.8 * chord, 0.0, 0.35 * r])
        stab_chord = 0.7 * chord
    parts.append(af.wing_pair(root, 0.17 * p.span, stab_chord, 0.4, 33.0, 5.0, 0.1))
    return parts


def _upper_deck(length: float, r: float) -> Part:
    """A hump over the front third of the fuselage, rising steeply behind the cockpit and fading aft."""
    t = np.linspace(0.0, 1.0, 9)
    x = length * (0.95 - 0.33 * t)
    shape = np.sin(np.pi * np.clip(t, 0.0, 1.0)) ** 0.5 * np.where(t < 0.3, 1.0, 1.0 - 0.6 * (t - 0.3) / 0.7)
    shape[[0, -1]] = 0.0
    return sections("x", x, 0.72 * r * shape, 0.6 * r * shape, 0.0, 0.55 * r, m=16)


def build(params: AirlinerParams) -> trimesh.Trimesh:
    """Build the airliner resting on its gear on z = 0, centred at x = y = 0."""
    length, r, chord, root_le = _dims(params)
    parts = [af.tube_fuselage(length, r, 1.05 * r, 0.08, 0.24, 0.75, nose_drop=0.25)]
    parts += _wing(params, root_le, chord) + _tail(params, length, r)
    parts += _rear_engines(params, length, r) if params.layout == "rear2" else _wing_engines(params, root_le,
                                                                                               chord, r)
    if params.upper_deck:
        parts.append(_upper_deck(length, r))
    ground = af.lowest(parts) - 0.6 - 0.02 * length
    wheel = 0.3 + 0.006 * length
    x_main = root_le[0] - 0.7 * chord
    feet = np.array([[x_main, 1.1 * r, ground], [x_main, -1.1 * r, ground], [0.9 * length, 0.0, ground]])
    parts += af.gear(feet, -0.6 * r, wheel)
    return MeshBuilder().add(*parts).mesh()
