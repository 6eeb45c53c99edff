"""Storage tanks, in four families:

- ``vertical``: a tank farm of 1-4 vertical cylindrical tanks (cone, dome or floating flat roofs) with a stair
  tower and a bund wall around them; tanks 5-60 m across, farms up to about 150 m;
- ``sphere``: 1-3 spherical pressure vessels (LPG, 10-22 m) on ring-braced columns;
- ``bullet``: 1-4 horizontal capsule tanks on saddles, side by side;
- ``gasholder``: a cylindrical holder inside a frame of columns with ring girders.

The mesh is closed parts (each part watertight and wound outward), not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, capsules, ellipsoids, struts
from prednbv.objects._params import param

FAMILIES = ("vertical", "sphere", "bullet", "gasholder")
"""Sub-families, equally likely."""


@dataclasses.dataclass(frozen=True)
class StorageTankParams(_params.Params):
    """Parameters of a storage-tank group. Lengths in metres, ratios unitless."""

    family: str = param("vertical", choices=FAMILIES)
    """'vertical', 'sphere', 'bullet' or 'gasholder'."""
    count: int = param(2, 1, 4)
    """Tanks (spheres: at most 3), in [1, 4]."""
    diameter: float = param(25.0, 10.0, 60.0)
    """Vertical: one tank's diameter (n tanks: this / sqrt(n)); gasholder: its diameter; sphere: 10 + 0.2 x this;
    bullet: 2.5 + 0.07 x this, metres, in [10, 60]."""
    aspect: float = param(0.6, 0.3, 1.2)
    """Vertical and gasholder: height over diameter; bullet: length over 6 diameters, in [0.3, 1.2]."""
    roof: str = param("cone", choices=("cone", "dome", "flat"))
    """Vertical: 'cone', 'dome' or 'flat' (floating) roof."""
    columns: int = param(8, 6, 12)
    """Sphere legs and gasholder frame columns, in [6, 12]."""
    bund: bool = param(True, choices=(True, False))
    """Vertical: a low bund wall around the farm."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> StorageTankParams:
    """Draw storage-tank parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _params.sample(StorageTankParams, rng, **({} if family is None else {"family": family}))


def _grid(count: int, pitch: float) -> np.ndarray:
    """(count, 3) ground positions in a row (up to 3) or a 2 x 2 block, centred on the origin."""
    if count == 4:
        return np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [-0.5, 0.5, 0], [0.5, 0.5, 0]]) * pitch
    x = (np.arange(count) - 0.5 * (count - 1)) * pitch
    return np.stack([x, 0 * x, 0 * x], -1)


def _vertical(p: StorageTankParams) -> list[Part]:
    """Vertical tanks with roofs, a stair tower on the first, and the bund (farms of n tanks: diameter / sqrt(n))."""
    d = p.diameter / np.sqrt(p.count)
    r, h = 0.5 * d, min(p.aspect * d, 25.0)
    c = _grid(p.count, 1.4 * d)
    parts = [struts(c, c + [0, 0, h], r, sides=28),
             struts(c + [0, 0, h - 1.0], c + [0, 0, h - 0.4], r + 0.6, sides=28)]
    if p.roof == "cone":
        parts.append(struts(c + [0, 0, h], c + [0, 0, h + 0.18 * r], 1.01 * r, 0.0, sides=28))
    elif p.roof == "dome":
        parts.append(ellipsoids(c + [0, 0, h], np.tile([r, r, 0.2 * r], (len(c), 1)), m=28, k=8))
    stair = c[0] + [r + 1.0, 0, 0]
    parts.append(boxes([stair + [0, 0, 0.5 * h]], [[2.0, 2.0, h]]))
    if p.bund:
        lo, hi = c.min(axis=0) - 0.85 * d, c.max(axis=0) + 0.85 * d
        mid, ext = 0.5 * (lo + hi), hi - lo
        walls = np.array([[mid[0], lo[1], 0.8], [mid[0], hi[1], 0.8], [lo[0], mid[1], 0.8], [hi[0], mid[1], 0.8]])
        parts.append(boxes(walls, np.array([[ext[0], 0.6, 1.6], [ext[0], 0.6, 1.6], [0.6, ext[1], 1.6],
                                            [0.6, ext[1], 1.6]])))
    return parts


def _sphere(p: StorageTankParams) -> list[Part]:
    """Spheres on columns with a brace ring."""
    d = 10.0 + 0.2 * p.diameter
    r = 0.5 * d
    c = _grid(min(p.count, 3), 1.5 * d)
    zc = 0.55 * d + r
    parts = [ellipsoids(c + [0, 0, zc], np.full(len(c), r), m=24, k=12)]
    a = 2 * np.pi * np.arange(p.columns) / p.columns
    ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1) * r
    feet = (c[:, None] + ring[None]).reshape(-1, 3)
    parts.append(struts(feet, feet + [0, 0, zc], 0.35, sides=8))
    braces = feet + [0, 0, 0.3 * zc]
    nxt = (c[:, None] + np.roll(ring, -1, axis=0)[None]).reshape(-1, 3) + [0, 0, 0.3 * zc]
    parts.append(struts(braces, nxt, 0.15, sides=4))
    return parts


def _bullet(p: StorageTankParams) -> list[Part]:
    """Horizontal capsule tanks side by side on two saddles each."""
    d = 2.5 + 0.07 * p.diameter
    length = max(6.0 * d * p.aspect, 2.5 * d)
    y = (np.arange(p.count) - 0.5 * (p.count - 1)) * 1.6 * d
    z = 1.0 + 0.5 * d
    p0 = np.stack([np.full_like(y, -0.5 * (length - d)), y, np.full_like(y, z)], -1)
    parts = [capsules(p0, p0 * [-1, 1, 1], 0.5 * d, m=20, k=5)]
    sx = np.array([-0.3, 0.3]) * length
    saddles = np.stack(np.broadcast_arrays(sx[:, None], y[None], 0.5 * (1.0 + 0.3 * d)), -1).reshape(-1, 3)
    parts.append(boxes(saddles, (0.6, 0.8 * d, 1.0 + 0.3 * d)))
    return parts


def _gasholder(p: StorageTankParams) -> list[Part]:
    """One holder inside a ring of columns joined by ring girders."""
    r, h = 0.5 * p.diameter, min(p.aspect * p.diameter, 60.0) + 8.0
    parts = [struts([[0, 0, 0]], [[0, 0, 0.8 * h]], r, sides=32),
             ellipsoids([[0, 0, 0.8 * h]], [[r, r, 0.12 * r]], m=32, k=6)]
    a = 2 * np.pi * np.arange(p.columns) / p.columns
    feet = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], -1) * (r + 2.0)
    parts.append(struts(feet, feet + [0, 0, h], 0.6, sides=6))
    for z in np.linspace(0.35, 1.0, 3) * h:
        parts.append(struts(feet + [0, 0, z - 0.5], np.roll(feet, -1, axis=0) + [0, 0, z - 0.5], 0.35, sides=4))
    return parts


def build(params: StorageTankParams) -> trimesh.Trimesh:
    """Build the tanks standing on z = 0, centred at x = y = 0."""
    build_family = {"vertical": _vertical, "sphere": _sphere, "bullet": _bullet, "gasholder": _gasholder}
    return MeshBuilder().add(*build_family[params.family](params)).mesh()
