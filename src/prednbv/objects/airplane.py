"""Fixed-wing aircraft: from a light single-prop to a four-engine transport like the paper's C-17.

Lofted fuselage with an elliptic nose and an upswept tail cone; swept, tapered wings with dihedral (or anhedral)
set low, mid or high; 0-4 engines (1: a nose propeller; 2/4: nacelles on pylons under the wings; 3: two under the
wings and one on the tail); a vertical fin with a conventional or T-tail horizontal stabiliser; tricycle landing
gear it stands on. Nose points to +x, span along y.

The mesh is closed parts (each part watertight and wound outward), not a single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _family, _params
from prednbv.objects._mesh import MeshBuilder, boxes, concat, sections, struts
from prednbv.objects._params import param
from prednbv.objects._wing import mirrored, panels
from prednbv.objects.families import airliner, fighter, glider, propeller

FAMILIES = {"classic": None, "airliner": airliner, "fighter": fighter, "glider": glider, "propeller": propeller}
"""Sub-families: 'classic' (the fields of :class:`AirplaneParams`), then modules of :mod:`prednbv.objects.families`."""


@dataclasses.dataclass(frozen=True)
class AirplaneParams(_params.Params):
    """Parameters of an airplane. Lengths in metres, ratios unitless, angles in degrees."""

    span: float = param(35.0, 10.0, 60.0)
    """Wing span tip to tip, metres, in [10, 60]."""
    length_ratio: float = param(1.0, 0.75, 1.25)
    """Fuselage length over span, in [0.75, 1.25]."""
    fuselage_width: float = param(0.1, 0.075, 0.13)
    """Fuselage diameter over its length, in [0.075, 0.13]."""
    fuselage_height: float = param(1.08, 1.0, 1.25)
    """Fuselage height over width, in [1.0, 1.25]."""
    nose_fraction: float = param(0.1, 0.07, 0.16)
    """Length of the nose taper over fuselage length, in [0.07, 0.16]."""
    tail_fraction: float = param(0.25, 0.18, 0.32)
    """Length of the tail cone over fuselage length, in [0.18, 0.32]."""
    tail_upsweep: float = param(0.8, 0.55, 1.0)
    """How far the tail cone's centre rises (1: its top stays level), in [0.55, 1.0]."""
    wing_chord: float = param(0.17, 0.11, 0.22)
    """Wing root chord over span, in [0.11, 0.22]."""
    wing_taper: float = param(0.35, 0.22, 0.6)
    """Tip chord over root chord, in [0.22, 0.6]."""
    wing_sweep: float = param(25.0, 0.0, 37.0)
    """Leading-edge sweep, degrees, in [0, 37]."""
    wing_dihedral: float = param(5.0, -4.0, 7.0)
    """Dihedral (negative: anhedral), degrees, in [-4, 7]."""
    wing_position: float = param(0.38, 0.3, 0.46)
    """Root leading edge's distance from the nose over fuselage length, in [0.3, 0.46]."""
    wing_height: float = param(-0.5, -0.75, 0.75)
    """Wing root height over the fuselage's half-height (-: low wing, +: high wing), in [-0.75, 0.75]."""
    wing_thickness: float = param(0.12, 0.09, 0.16)
    """Wing thickness-to-chord ratio, in [0.09, 0.16]."""
    engines: int = param(2, choices=(0, 1, 2, 2, 2, 3, 4, 4))
    """Number of engines, 0-4 (weighted towards 2 and 4); sampling gives 0 or 1 (a glider, a nose propeller) only
    to airplanes under 22 m span."""
    engine_diameter: float = param(0.45, 0.3, 0.6)
    """Nacelle diameter over fuselage diameter, in [0.3, 0.6]."""
    engine_length: float = param(2.4, 1.8, 3.2)
    """Nacelle length over its diameter, in [1.8, 3.2]."""
    engine_station: float = param(0.33, 0.22, 0.42)
    """Inner engines' span position over half-span (outer ones 0.25 further out), in [0.22, 0.42]."""
    htail_span: float = param(0.36, 0.28, 0.46)
    """Horizontal stabiliser span over wing span, in [0.28, 0.46]."""
    vtail_height: float = param(1.3, 0.9, 1.7)
    """Fin height over fuselage height, in [0.9, 1.7]."""
    tail_chord: float = param(0.6, 0.45, 0.85)
    """Fin and stabiliser root chords over wing root chord, in [0.45, 0.85]."""
    tail_sweep: float = param(35.0, 15.0, 50.0)
    """Tail leading-edge sweep, degrees, in [15, 50]."""
    t_tail: bool = param(False, choices=(False, False, True))
    """Stabiliser on top of the fin (T-tail) rather than on the fuselage."""
    gear_height: float = param(0.45, 0.25, 0.6)
    """Landing gear height over fuselage height, in [0.25, 0.6]."""
    family: str = param("classic", choices=tuple(FAMILIES))
    """Sub-family: 'classic' (a light single-prop to a C-17-like transport, from the fields above), 'airliner',
    'fighter', 'glider' or 'propeller' (from ``variant``)."""
    variant: _params.Params | None = None
    """The family's own parameters (None for 'classic'; the family's defaults if None otherwise)."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> AirplaneParams:
    """Draw airplane parameters uniformly from their ranges; ``family`` pins the sub-family."""
    p = _params.sample(AirplaneParams, rng, **_family.fixed(family))
    p = dataclasses.replace(p, engines=2) if p.span >= 22.0 and p.engines < 2 else p
    return _family.attach(p, FAMILIES, rng)


class _Frame:
    """Derived dimensions shared by the parts (metres): fuselage length, radii, wing root and span."""

    def __init__(self, p: AirplaneParams) -> None:
        self.length = p.span * p.length_ratio
        self.r = 0.5 * p.fuselage_width * self.length
        self.h = self.r * p.fuselage_height
        self.chord = p.wing_chord * p.span
        self.root_le = np.array([self.length * (1.0 - p.wing_position), 0.0, p.wing_height * self.h * 0.8])
        self.half = 0.5 * p.span
        self.sweep, self.dihedral = np.radians(p.wing_sweep), np.radians(p.wing_dihedral)

    def wing_le(self, y: np.ndarray) -> np.ndarray:
        """Leading-edge points of the right wing at span positions y. (K,) -> (K, 3)."""
        return self.root_le + np.stack([-y * np.tan(self.sweep), y, y * np.tan(self.dihedral)], -1)

    def wing_chord(self, y: np.ndarray, taper: float) -> np.ndarray:
        """Local chord at span positions y. (K,) -> (K,)."""
        return self.chord * (1.0 - (1.0 - taper) * y / self.half)


def _fuselage(p: AirplaneParams, f: _Frame):
    """Fuselage loft along x: tail cone from x = 0, constant section, elliptic nose ending at x = length."""
    t_tail = np.linspace(0.0, 1.0, 9)
    t_nose = np.linspace(0.0, 1.0, 10)[::-1]
    x = np.concatenate([t_tail * p.tail_fraction, 1.0 - t_nose * p.nose_fraction]) * f.length
    taper_tail = 0.1 + 0.9 * (1.0 - (1.0 - t_tail) ** 2) ** 0.6
    taper_nose = np.sqrt(np.clip(1.0 - (1.0 - t_nose) ** 2, 0.0, 1.0))
    scale = np.concatenate([taper_tail, taper_nose])
    zc = np.concatenate([p.tail_upsweep * f.h * (1.0 - taper_tail), -0.25 * f.h * (1.0 - taper_nose)])
    return sections("x", x, f.r * scale, f.h * scale, 0.0, zc, m=20)


def _wings(p: AirplaneParams, f: _Frame):
    """Left and right wing panels from inside the fuselage to the tips."""
    root = f.wing_le(np.array([0.0]))[0]
    tip = f.wing_le(np.array([f.half]))[0]
    root_le, tip_le = mirrored(root, tip)
    return panels(root_le, tip_le, f.chord, f.chord * p.wing_taper, (-1, 0, 0), (0, 0, 1), p.wing_thickness)


def _nacelles(p: AirplaneParams, f: _Frame):
    """Engines: nacelles and pylons under the wings, a tail engine, or a nose propeller."""
    d = p.engine_diameter * 2.0 * f.r
    parts = []
    wing_pairs = p.engines // 2
    if wing_pairs:
        y = (p.engine_station + 0.25 * np.arange(wing_pairs)) * f.half
        le = f.wing_le(y)
        front = le + np.array([0.45 * d * p.engine_length, 0.0, -0.75 * d])
        front = np.concatenate([front, front * [1.0, -1.0, 1.0]])
        parts.append(_nacelle_tubes(front, d, p.engine_length))
        top = np.concatenate([le, le * [1.0, -1.0, 1.0]]) + [-0.3 * f.chord, 0.0, -0.25 * d]
        parts.append(boxes(top, (0.6 * f.chord, 0.12 * d, 0.6 * d)))
    if p.engines == 3:
        front = np.array([[0.3 * p.tail_fraction * f.length + d * p.engine_length, 0.0, f.h + 0.45 * d]])
        parts.append(_nacelle_tubes(front, d, p.engine_length))
    if p.engines == 1:
        parts.extend(_propeller(f, d))
    return parts


def _nacelle_tubes(front: np.ndarray, d: float, length_ratio: float):
    """Nacelles with their inlet at ``front`` (B, 3), lofted along -x: lip, bulge, exhaust."""
    length = d * length_ratio
    t = np.array([0.0, 0.06, 0.3, 0.75, 1.0])
    radius = 0.5 * d * np.array([0.85, 0.97, 1.0, 0.85, 0.55])
    parts = [sections("x", front[i, 0] - t * length, radius, radius, front[i, 1], front[i, 2], m=14)
             for i in range(len(front))]
    return concat(parts)


def _propeller(f: _Frame, d: float):
    """A spinner cone and three blades at the nose."""
    nose = np.array([[f.length, 0.0, -0.25 * f.h]])
    spinner = struts(nose - [0.05 * d, 0, 0], nose + [0.5 * d, 0, 0], 0.35 * d, 0.0, sides=12)
    ang = np.radians([90.0, 210.0, 330.0])
    tips = nose + 1.6 * d * np.stack([np.zeros(3), np.cos(ang), np.sin(ang)], -1) + [0.1 * d, 0, 0]
    blades = struts(np.repeat(nose + [0.1 * d, 0, 0], 3, axis=0), tips, 0.1 * d, 0.04 * d, sides=4)
    return [spinner, blades]


def _tail(p: AirplaneParams, f: _Frame):
    """Vertical fin on the tail cone and a horizontal stabiliser on the fuselage or on the fin's top (T-tail)."""
    chord = 1.3 * p.tail_chord * f.chord
    height = p.vtail_height * 2.0 * f.h
    sweep = np.tan(np.radians(p.tail_sweep))
    base_z = f.h * (0.1 + 0.9 * p.tail_upsweep * 0.9)
    fin_root = np.array([0.02 * f.length + chord, 0.0, base_z])
    fin_tip = fin_root + [-height * sweep * 0.6, 0.0, height]
    tip_chord = chord * (0.75 if p.t_tail else 0.45)
    fin = panels(fin_root, fin_tip, chord, tip_chord, (-1, 0, 0), (0, 1, 0), 0.11)
    half = 0.5 * p.htail_span * p.span
    if p.t_tail:
        root = fin_tip + [0.15 * tip_chord, 0.0, 0.0]
        root_chord = tip_chord * 0.9
    else:
        root = np.array([0.03 * f.length + 0.9 * chord, 0.0, base_z - 0.35 * f.h])
        root_chord = 0.7 * chord
    tip = root + [-half * sweep * 0.8, half, half * np.tan(np.radians(3.0))]
    root_le, tip_le = mirrored(root, tip)
    stab = panels(root_le, tip_le, root_chord, 0.45 * root_chord, (-1, 0, 0), (0, 0, 1), 0.1)
    return [fin, stab]


def _gear(p: AirplaneParams, f: _Frame, engine_drop: float):
    """Tricycle landing gear: struts and wheels under the nose and the wing roots."""
    height = max(p.gear_height * 2.0 * f.h, engine_drop + 0.15 * f.h)
    wheel = 0.3 * min(height, 0.8 * f.h)
    bottom = -f.h * 0.9
    x_main = f.root_le[0] - 0.55 * f.chord
    x_nose = f.length * (1.0 - 0.6 * p.nose_fraction) - 0.05 * f.length
    feet = np.array([[x_main, 0.75 * f.r, bottom - height], [x_main, -0.75 * f.r, bottom - height],
                     [x_nose, 0.0, bottom - height + 0.15 * wheel]])
    legs = struts(feet * [1, 1, 0] + [0, 0, bottom + 0.2 * f.h], feet, 0.12 * wheel, sides=6)
    axle = np.array([0.0, 0.35 * wheel, 0.0])
    axle_y = np.concatenate([feet - axle - [0, 0.45 * wheel, 0], feet + axle - [0, 0.45 * wheel, 0]])
    wheels = struts(axle_y, axle_y + [0, 0.9 * wheel, 0], wheel, sides=12)
    return [legs, wheels]


def _engine_drop(p: AirplaneParams, f: _Frame) -> float:
    """How far the lowest nacelle hangs below the fuselage's belly, metres (0 without wing engines)."""
    if p.engines < 2:
        return 0.0
    d = p.engine_diameter * 2.0 * f.r
    lowest = f.wing_le(np.array([p.engine_station * f.half]))[0, 2] - 1.25 * d
    return max(0.0, -0.9 * f.h - lowest)


def build(params: AirplaneParams) -> trimesh.Trimesh:
    """Build the airplane mesh, resting on its wheels on z = 0, centred at x = y = 0."""
    if params.family != "classic":
        return _family.build_variant(params, FAMILIES)
    f = _Frame(params)
    builder = MeshBuilder().add(_fuselage(params, f), _wings(params, f))
    builder.add(*_nacelles(params, f), *_tail(params, f), *_gear(params, f, _engine_drop(params, f)))
    return builder.mesh()
