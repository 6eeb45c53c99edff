"""Radar and antenna installations, in three families:

- ``radome``: a geodesic 'golf ball' radome (a truncated sphere) on a tower or a building; 12-50 m tall;
- ``dish``: a parabolic dish antenna with a feed on a tripod, tilted on an alidade (a yoke on a round pedestal)
  -- from a 8 m satellite ground station to a 70 m radio telescope;
- ``array``: a phased-array radar building: a truncated pyramid with two to four sloping faces carrying flat
  array panels (an early-warning radar); 15-40 m tall.

The mesh is closed parts (each part watertight and wound outward), not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, loft, rotation_about, sections, struts, transform
from prednbv.objects._params import param

FAMILIES = ("radome", "dish", "array")
"""Sub-families, equally likely."""


@dataclasses.dataclass(frozen=True)
class RadarParams(_params.Params):
    """Parameters of a radar installation. Lengths in metres, ratios unitless, angles in degrees."""

    family: str = param("radome", choices=FAMILIES)
    """'radome', 'dish' or 'array'."""
    size: float = param(20.0, 8.0, 70.0)
    """Radome: 8 + 0.3 x this is its diameter; dish: its diameter; array: its base width x 0.5 + 12, metres,
    in [8, 70]."""
    support: float = param(1.0, 0.4, 2.0)
    """Radome: tower height over the dome's diameter; dish: pedestal height over the dish's radius; array:
    height over base width, in [0.4, 2.0]."""
    tower: bool = param(True, choices=(True, False))
    """Radome: on a lattice tower (else on a building)."""
    depth: float = param(0.35, 0.25, 0.5)
    """Dish: depth over radius (focal ratio), in [0.25, 0.5]."""
    elevation: float = param(45.0, 10.0, 85.0)
    """Dish: elevation of its axis above the horizon, degrees, in [10, 85]."""
    azimuth: float = param(0.0, 0.0, 360.0)
    """Dish and array: azimuth, degrees, in [0, 360]."""
    faces: int = param(2, 2, 4)
    """Array: sloping faces with panels, in [2, 4]."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> RadarParams:
    """Draw radar parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _params.sample(RadarParams, rng, **({} if family is None else {"family": family}))


def _radome(p: RadarParams) -> list[Part]:
    """A truncated sphere on a square lattice tower or on a box building."""
    d = 8.0 + 0.3 * p.size
    r = 0.5 * d
    base = p.support * d
    theta = np.linspace(np.arccos(-0.6), 0.0, 10)
    z = base + 0.6 * r + r * np.cos(theta)
    rad = r * np.sin(theta)
    rad[-1] = 0.0
    parts = [sections("z", z, rad, rad, m=24)]
    if p.tower:
        from prednbv.objects._mesh import lattice

        parts.append(lattice([0, 0, 0], [0, 0, base + 0.1], 0.55 * d, 0.45 * d, max(int(base / 3.0), 3), 4,
                             0.25, phase=np.pi / 4))
        parts.append(boxes([[0, 0, base]], [[0.9 * d, 0.9 * d, 0.6]]))
    else:
        parts.append(boxes([[0, 0, 0.5 * base]], [[1.1 * d, 1.1 * d, base]]))
    return parts


def _dish_surface(radius: float, depth: float, thickness: float) -> Part:
    """A parabolic dish shell opening towards +z, vertex at the origin: a closed surface of revolution."""
    s = np.linspace(0.0, 1.0, 9)[1:]
    r = radius * s
    front = depth * radius * s**2
    back = front - thickness * (1.5 - 0.5 * s)
    phi = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
    circle = np.stack([np.cos(phi), np.sin(phi), 0 * phi], -1)
    rings = [circle * rr + [0, 0, zz] for rr, zz in zip(r, front, strict=True)]
    rings += [circle * rr + [0, 0, zz] for rr, zz in zip(r[::-1], back[::-1], strict=True)]
    return loft(np.stack(rings), np.zeros(3), np.array([0.0, 0.0, -1.5 * thickness]))


def _dish(p: RadarParams) -> list[Part]:
    """Dish, feed and tripod, tilted on a yoke over a round pedestal."""
    radius = 0.5 * p.size
    hub = max(p.support * radius, 0.55 * radius + 2.0)
    dish = [_dish_surface(radius, p.depth, 0.01 * radius + 0.1)]
    focus = radius / (4.0 * p.depth)  # z = r^2 / (4 f) passes through the rim at z = depth * radius
    a = 2 * np.pi * np.arange(3) / 3
    legs = np.stack([0.8 * radius * np.cos(a), 0.8 * radius * np.sin(a), np.full(3, 0.64 * p.depth * radius)], -1)
    dish.append(struts(legs, np.tile([0, 0, focus], (3, 1)), 0.006 * radius + 0.05, sides=4))
    dish.append(struts([[0, 0, 0.95 * focus]], [[0, 0, focus + 0.08 * radius]], 0.04 * radius, sides=10))
    dish.append(boxes([[0, 0, -0.08 * radius]], [[0.25 * radius, 0.25 * radius, 0.16 * radius]]))
    tilt = rotation_about("y", np.radians(90.0 - p.elevation))
    tilt[:3, 3] = [0, 0, hub]
    turn = rotation_about("z", np.radians(p.azimuth))
    parts = [transform(transform(d, tilt), turn) for d in dish]
    yoke = [boxes([[0, 0.2 * radius, 0.5 * hub + 0.25 * hub], [0, -0.2 * radius, 0.75 * hub]],
                  (0.1 * radius + 0.5, 0.06 * radius + 0.3, 0.5 * hub)),
            boxes([[0, 0, 0.5 * hub]], [[0.3 * radius, 0.5 * radius, 0.08 * hub + 0.3]])]
    parts += [transform(y, turn) for y in yoke]
    parts.append(struts([[0, 0, 0]], [[0, 0, 0.5 * hub]], 0.16 * radius + 0.6, 0.12 * radius + 0.5, sides=16))
    return parts


def _array(p: RadarParams) -> list[Part]:
    """A truncated pyramid building with flat array panels on its sloping faces."""
    w = 12.0 + 0.5 * p.size
    h = min(p.support * w, 40.0)
    top = 0.45 * w
    square = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=np.float64)
    body = loft(np.stack([0.5 * w * square, 0.5 * top * square + [0, 0, h]]))
    slope = np.arctan2(h, 0.5 * (w - top))
    panels = []
    for k in range(p.faces):
        panel = boxes([[0, 0, 0]], [[0.15, 0.55 * w, 0.55 * h / np.sin(slope)]])
        m = rotation_about("y", -(0.5 * np.pi - slope))
        m[:3, 3] = [0.25 * (w + top) + 0.1, 0, 0.5 * h]
        panels.append(transform(transform(panel, m), rotation_about("z", np.radians(p.azimuth) + k * np.pi / 2)))
    return [body, *panels]


def build(params: RadarParams) -> trimesh.Trimesh:
    """Build the installation standing on z = 0, centred at x = y = 0."""
    parts = {"radome": _radome, "dish": _dish, "array": _array}[params.family](params)
    return MeshBuilder().add(*parts).mesh()
