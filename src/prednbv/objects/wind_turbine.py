"""Horizontal-axis wind turbines: a tapered tubular tower on a foundation, a nacelle, a hub with a spinner and
three tapered, twisted-free blades at a given rotor angle, the rotor facing +x.

The mesh is closed parts (each part watertight and wound outward), not a single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, rotation_about, sections, struts, transform
from prednbv.objects._params import param
from prednbv.objects._wing import panels


@dataclasses.dataclass(frozen=True)
class WindTurbineParams(_params.Params):
    """Parameters of a wind turbine. Lengths in metres, ratios unitless, angles in degrees."""

    hub_height: float = param(80.0, 30.0, 110.0)
    """Height of the rotor axis, metres, in [30, 110]."""
    rotor: float = param(1.0, 0.75, 1.3)
    """Rotor diameter over hub height, in [0.75, 1.3]."""
    base_diameter: float = param(0.055, 0.045, 0.07)
    """Tower base diameter over hub height, in [0.045, 0.07]."""
    taper: float = param(0.6, 0.45, 0.75)
    """Tower top diameter over base diameter, in [0.45, 0.75]."""
    nacelle: float = param(0.13, 0.09, 0.17)
    """Nacelle length over hub height, in [0.09, 0.17]."""
    blade_chord: float = param(0.08, 0.06, 0.1)
    """Blade root chord over blade length, in [0.06, 0.1]."""
    rotor_angle: float = param(0.0, 0.0, 120.0)
    """Rotation of the rotor about its axis, degrees, in [0, 120] (three-fold symmetric)."""


def sample_params(rng: np.random.Generator) -> WindTurbineParams:
    """Draw wind-turbine parameters uniformly from their ranges."""
    return _params.sample(WindTurbineParams, rng)


def build(params: WindTurbineParams) -> trimesh.Trimesh:
    """Build the wind turbine standing on z = 0, centred at x = y = 0 (before centring, the tower is at the origin)."""
    h, r0 = params.hub_height, 0.5 * params.base_diameter * params.hub_height
    r1 = r0 * params.taper
    n_len = params.nacelle * h
    n_half = max(1.4 * r1, 0.02 * h)
    tower = sections("z", [0.0, 0.8, 0.8, h - n_half], [3 * r0, 3 * r0, r0, r1], [3 * r0, 3 * r0, r0, r1], m=20)
    x = np.array([-0.35, -0.3, 0.5, 0.65]) * n_len
    nacelle = sections("x", x, n_half * np.array([0.8, 1, 1, 0.85]), n_half * np.array([0.8, 1, 1, 0.85]), 0.0, h,
                       m=16, power=3.0)
    hub_x = 0.65 * n_len
    t = np.linspace(0.0, 1.0, 6)
    spinner_r = 1.05 * n_half * np.sqrt(1.0 - t**2)
    spinner = sections("x", hub_x + t * 1.6 * n_half, spinner_r, spinner_r, 0.0, h, m=16)
    length = 0.5 * params.rotor * h - n_half
    chord = params.blade_chord * length
    root = np.array([[hub_x + 0.3 * n_half, -0.35 * chord, h + 0.8 * n_half]])
    blade = panels(root, root + [0.03 * length, 0.3 * chord, length], chord, 0.25 * chord, (0, 1, 0), (1, 0, 0),
                   0.18)
    angles = np.radians(params.rotor_angle) + np.array([0.0, 2.0, 4.0]) * np.pi / 3
    blades = [transform(blade, rotation_about("x", a, (0.0, 0.0, h))) for a in angles]
    base = struts([[0, 0, 0]], [[0, 0, 0.8]], 3 * r0 + 0.5, sides=8)
    return MeshBuilder().add(tower, nacelle, spinner, *blades, base).mesh()
