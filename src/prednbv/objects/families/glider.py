"""Sailplanes: a pod-and-boom fuselage, a long thin wing of high aspect ratio set on the shoulder, a long canopy,
a T-tail or a cruciform tail, a main wheel under the pod; 15-26 m span. Parked, a glider rests on its wheel and
one wing tip (``on_tip``) or is held level on a wing stand; the tail rests on its skid.

Nose at +x, span along y. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, grounded, rotation_about, sections, struts, transform
from prednbv.objects._params import param
from prednbv.objects.families import _airframe as af


@dataclasses.dataclass(frozen=True)
class GliderParams(_params.Params):
    """Parameters of a glider. Lengths in metres, ratios unitless, angles in degrees."""

    span: float = param(18.0, 15.0, 26.0)
    """Wing span, metres, in [15, 26]."""
    length_ratio: float = param(0.38, 0.3, 0.45)
    """Fuselage length over span, in [0.3, 0.45]."""
    chord: float = param(0.05, 0.04, 0.065)
    """Wing root chord over span, in [0.04, 0.065]."""
    taper: float = param(0.45, 0.35, 0.55)
    """Tip chord over root chord, in [0.35, 0.55]."""
    dihedral: float = param(3.0, 1.5, 4.5)
    """Dihedral, degrees, in [1.5, 4.5]."""
    tail: str = param("t_tail", choices=("t_tail", "t_tail", "cross"))
    """Stabiliser on top of the fin ('t_tail') or part-way up it ('cross')."""
    on_tip: bool = param(True, choices=(True, False))
    """Parked on one wing tip (rolled until the tip touches the ground) rather than level."""


PARAMS = GliderParams


def sample_params(rng: np.random.Generator) -> GliderParams:
    """Draw glider parameters uniformly from their ranges."""
    return _params.sample(GliderParams, rng)


def _fuselage(length: float) -> Part:
    """The pod (cockpit) tapering into the tail boom, tail at x = 0, nose at x = length."""
    s = length / 7.5
    t = np.array([0.0, 0.05, 0.3, 0.5, 0.62, 0.72, 0.82, 0.92, 0.97, 1.0])
    w = s * np.array([0.08, 0.1, 0.14, 0.22, 0.32, 0.34, 0.33, 0.27, 0.17, 0.0])
    h = s * np.array([0.1, 0.13, 0.17, 0.26, 0.4, 0.42, 0.4, 0.3, 0.18, 0.0])
    zc = s * np.array([0.3, 0.28, 0.22, 0.12, 0.02, 0.0, -0.02, -0.05, -0.08, -0.1])
    return sections("x", t * length, w, h, 0.0, zc, m=16)


def _tail(p: GliderParams, length: float) -> list[Part]:
    """A swept fin on the boom's end and its stabiliser on top (T-tail) or at mid-height."""
    s = length / 7.5
    height, chord = 1.25 * s, 0.95 * s
    root = np.array([chord + 0.02 * length, 0.0, 0.35 * s])
    fin = af.fins(root, height, chord, 0.55, 25.0, 0.0, 0.1)
    z = height if p.tail == "t_tail" else 0.35 * height
    x = root[0] - z * np.tan(np.radians(25.0)) - 0.05 * chord
    stab = af.wing_pair([x, 0.0, root[2] + z], 0.085 * p.span, 0.55 * chord, 0.55, 5.0, 0.0, 0.1)
    return [fin, stab]


def _tilt(part: Part, axis: str, pivot: np.ndarray, point: np.ndarray) -> Part:
    """Rotate ``part`` about the ``axis`` ('x' or 'y') line through ``pivot`` (3,) until ``point`` (3,) is level with
    it (both on the ground)."""
    d = point - pivot
    angle = np.arctan(d[2] / d[0]) if axis == "y" else -np.arctan(d[2] / d[1])
    return transform(part, rotation_about(axis, angle, pivot))


def build(params: GliderParams) -> trimesh.Trimesh:
    """Build the glider resting on z = 0 (wheel and tail skid, and one tip if ``on_tip``), centred at x = y = 0."""
    length = params.span * params.length_ratio
    s = length / 7.5
    chord = params.chord * params.span
    root = np.array([0.66 * length, 0.0, 0.25 * s])
    parts = [_fuselage(length), af.wing_pair(root, 0.5 * params.span, chord, params.taper, 1.0, params.dihedral,
                                             0.14)]
    parts += _tail(params, length)
    parts.append(af.canopy([0.82 * length, 0.0, 0.3 * s], 0.32 * length, 0.5 * s, 0.45 * s))
    main = np.array([0.58 * length, 0.0, -0.5 * s])
    skid = np.array([0.04 * length, 0.0, 0.1 * s])
    parts += af.gear(main[None], -0.3 * s, 0.18 * s)
    parts.append(struts([skid + [0, 0, 0.15 * s]], [skid], 0.05 * s, sides=6))
    mesh = _tilt(MeshBuilder().add(*parts).arrays(), "y", main, skid)
    if params.on_tip:
        mesh = _tilt(mesh, "x", main, mesh.vertices[np.argmax(mesh.vertices[:, 1])])
    return grounded(*mesh)
