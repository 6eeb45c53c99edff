"""Towers: the classic three kinds (a lattice transmission tower, a lighthouse, a telecom tower), and the families
of :data:`FAMILIES` (clock towers, churches, silos, water towers, chimneys, lattice masts, tubular pylons).

The classic kinds:

- ``lattice``: four tapering legs, horizontal struts and X bracing on every face, a peak, 1-3 levels of cross-arms
  with hanging insulators.
- ``lighthouse``: a tapering round or octagonal shaft on a plinth, a gallery with railing posts, the lantern room
  and its dome; optionally a keeper's house at its foot.
- ``telecom``: a slender concrete shaft on a flared base, a pod (the observation / equipment deck) near the top,
  extra platforms, and an antenna mast.

The mesh is closed parts (each part watertight and wound outward), not a single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _family, _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import (
    chimney,
    church,
    clock_tower,
    lattice_mast,
    pole_pylon,
    silo,
    water_tower,
)

FAMILIES = {"classic": None, "clock_tower": clock_tower, "church": church, "silo": silo, "water_tower": water_tower,
            "chimney": chimney, "lattice_mast": lattice_mast, "pylon": pole_pylon}
"""Sub-families: 'classic' (the fields of :class:`TowerParams`), then modules of :mod:`prednbv.objects.families`."""


@dataclasses.dataclass(frozen=True)
class TowerParams(_params.Params):
    """Parameters of a tower. Lengths in metres, ratios unitless. Each field says which kinds use it."""

    kind: str = param("lattice", choices=("lattice", "lighthouse", "telecom"))
    """Which tower: 'lattice', 'lighthouse' or 'telecom'."""
    height: float = param(40.0, 15.0, 60.0)
    """Height of the structure without the antenna, metres, in [15, 60]."""
    base_width: float = param(0.2, 0.12, 0.3)
    """Base width (lattice) or diameter (lighthouse; telecom uses 0.4 x this) over height, in [0.12, 0.3]."""
    taper: float = param(0.35, 0.2, 0.65)
    """Top width over base width, in [0.2, 0.65]."""
    panels: int = param(8, 5, 12)
    """Lattice: number of braced panels up the body, in [5, 12]."""
    arms: int = param(2, 1, 3)
    """Lattice: levels of cross-arms; telecom: number of platforms below the pod, in [1, 3]."""
    arm_length: float = param(1.2, 0.6, 1.8)
    """Lattice: cross-arm reach over the base width, in [0.6, 1.8]."""
    round_shaft: bool = param(True, choices=(True, False))
    """Lighthouse: a round shaft (else octagonal)."""
    pod_height: float = param(0.78, 0.65, 0.9)
    """Telecom: height of the pod over height; lighthouse: gallery height is fixed at the shaft top, in [0.65, 0.9]."""
    pod_size: float = param(3.0, 2.0, 4.5)
    """Telecom: pod diameter over shaft diameter; lighthouse: gallery diameter over top diameter (/2), in [2, 4.5]."""
    antenna: float = param(0.15, 0.03, 0.3)
    """Antenna mast length over height, in [0.03, 0.3]."""
    annex: bool = param(False, choices=(True, False))
    """Lighthouse: a keeper's house at the foot; telecom: a low equipment building."""
    family: str = param("classic", choices=tuple(FAMILIES))
    """Sub-family: 'classic' (the ``kind`` above: lattice, lighthouse or telecom), or 'clock_tower', 'church',
    'silo', 'water_tower', 'chimney', 'lattice_mast', 'pylon' (tubular) from ``variant``."""
    variant: _params.Params | None = None
    """The family's own parameters (None for 'classic'; the family's defaults if None otherwise)."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> TowerParams:
    """Draw tower parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _family.attach(_params.sample(TowerParams, rng, **_family.fixed(family)), FAMILIES, rng)


def _lattice_corners(p: TowerParams) -> np.ndarray:
    """Corner points of every panel level of the lattice body. Returns (panels + 1, 4, 3)."""
    t = 1.0 - (1.0 - np.linspace(0.0, 1.0, p.panels + 1)) ** 1.25
    z = t * p.height * 0.86
    half_b, half_t = 0.5 * p.base_width * p.height, 0.5 * p.base_width * p.height * p.taper
    half = half_t + (half_b - half_t) * np.clip(1.0 - t / 0.7, 0.0, 1.0) ** 1.4
    signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)
    xy = half[:, None, None] * signs[None]
    return np.concatenate([xy, np.broadcast_to(z[:, None, None], (len(z), 4, 1))], axis=-1)


def _lattice(p: TowerParams) -> list[Part]:
    """Legs, horizontals, X bracing, peak and cross-arms of a transmission tower."""
    c = _lattice_corners(p)
    nxt = np.roll(c, -1, axis=1)
    starts = [c[:-1], c[1:], c[:-1], nxt[:-1]]
    ends = [c[1:], nxt[1:], nxt[1:], c[1:]]
    p0 = np.concatenate([s.reshape(-1, 3) for s in starts])
    p1 = np.concatenate([e.reshape(-1, 3) for e in ends])
    leg = 0.006 * p.height + 0.04
    radius = np.concatenate([np.full(4 * p.panels, leg), np.full(12 * p.panels, 0.5 * leg)])
    peak = np.array([0.0, 0.0, p.height])
    parts = [struts(p0, p1, radius, sides=4, phase=np.pi / 4),
             struts(c[-1], np.broadcast_to(peak, (4, 3)), leg, sides=4, phase=np.pi / 4)]
    parts.append(_cross_arms(p, c, leg))
    return parts


def _cross_arms(p: TowerParams, c: np.ndarray, leg: float) -> Part:
    """Triangulated cross-arms reaching out along +-x at the upper panel levels, with hanging insulators."""
    levels = c[-1 - np.arange(p.arms) * 2 - 1] if p.panels > 2 * p.arms else c[-1 - np.arange(p.arms)]
    reach = p.arm_length * p.base_width * p.height * (1.0 - 0.15 * np.arange(p.arms))[:, None]
    half = levels[:, 0, :1]
    z = levels[:, 0, 2:3]
    tips = np.stack([np.concatenate([half + reach, 0 * z, z], 1), np.concatenate([-half - reach, 0 * z, z], 1)], 1)
    roots = levels[:, [[0, 3], [1, 2]]]
    p0 = np.concatenate([roots.reshape(-1, 3), (roots + [0, 0, 0.08 * p.height]).reshape(-1, 3)])
    p1 = np.concatenate([np.repeat(tips, 2, axis=1).reshape(-1, 3)] * 2)
    hang = tips.reshape(-1, 3)
    p0 = np.concatenate([p0, hang])
    p1 = np.concatenate([p1, hang - [0, 0, 0.06 * p.height]])
    radius = np.concatenate([np.full(len(p0) - len(hang), 0.6 * leg), np.full(len(hang), 1.5 * leg)])
    return struts(p0, p1, radius, sides=4, phase=np.pi / 4)


def _lighthouse(p: TowerParams) -> list[Part]:
    """Plinth, tapering shaft, gallery deck with railing posts, lantern room, dome and finial."""
    r0 = 0.5 * p.base_width * p.height
    r1 = max(r0 * p.taper, 1.2)
    sides, power, phase = (24, 2.0, 0.0) if p.round_shaft else (8, 2.0, np.pi / 8)
    shaft_top = 0.82 * p.height
    z = np.array([0.0, 0.04, 0.04, 0.3, 0.6, 1.0]) * shaft_top
    r = np.array([1.15 * r0, 1.15 * r0, r0, r0 - 0.33 * (r0 - r1) * 1.2, r1 + 0.3 * (r0 - r1) * 0.5, r1])
    z[2] += 0.01
    parts = [sections("z", z, r, r, m=sides, power=power, phase=phase)]
    deck_r = r1 * (1.0 + p.pod_size / 6.0)
    parts.append(struts([[0, 0, shaft_top]], [[0, 0, shaft_top + 0.4]], deck_r, sides=24))
    ang = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    posts = np.stack([0.96 * deck_r * np.cos(ang), 0.96 * deck_r * np.sin(ang), np.full(16, shaft_top + 0.4)], -1)
    parts.append(struts(posts, posts + [0, 0, 1.1], 0.05, sides=4))
    lantern_r, lantern_h = 0.75 * r1, 0.1 * p.height
    top = shaft_top + 0.4 + lantern_h
    parts.append(struts([[0, 0, shaft_top + 0.4]], [[0, 0, top]], lantern_r, sides=12))
    t = np.linspace(0.0, 1.0, 7)
    dome_r = 1.1 * lantern_r * np.sqrt(1.0 - t**2)
    parts.append(sections("z", top + t * 0.9 * lantern_r, dome_r, dome_r, m=16))
    parts.append(struts([[0, 0, top + 0.85 * lantern_r]], [[0, 0, p.height + 0.3 + p.antenna * 5]], 0.08,
                        0.0, sides=6))
    if p.annex:
        parts.append(boxes([[1.15 * r0 + 3.0, 0.0, 2.2]], [[7.0, 5.0, 4.4]]))
    return parts


def _telecom(p: TowerParams) -> list[Part]:
    """Flared base, slender shaft, platforms, the pod near the top, a top cap and the antenna mast."""
    r0 = 0.2 * p.base_width * p.height
    r1 = r0 * (0.55 + 0.4 * p.taper)
    zp = p.pod_height * p.height
    pod_r, pod_h = 0.9 * p.pod_size * r1, 0.06 * p.height + 2.0
    shaft_z = np.array([0.0, 0.06 * p.height, p.height])
    shaft_r = np.array([2.2 * r0, r0, r1])
    parts = [sections("z", shaft_z, shaft_r, shaft_r, m=20)]
    pz = zp + np.array([-0.5, -0.3, 0.3, 0.5]) * pod_h
    pr = np.array([0.95 * r1, pod_r, pod_r, 0.7 * pod_r])
    parts.append(sections("z", pz, pr, pr, m=24))
    heights = zp - pod_h - (np.arange(p.arms) + 1) * 0.08 * p.height
    heights = heights[heights > 0.15 * p.height]
    if len(heights):
        centres = np.zeros((len(heights), 3))
        centres[:, 2] = heights
        parts.append(struts(centres, centres + [0, 0, 0.6], 0.55 * pod_r, sides=20))
    parts.append(struts([[0, 0, p.height - 0.2]], [[0, 0, p.height + p.antenna * p.height]], 0.25 * r1,
                        0.04 * r1, sides=8))
    if p.annex:
        parts.append(boxes([[2.2 * r0 + 2.5, 0.0, 1.6]], [[5.0, 4.0, 3.2]]))
    return parts


def build(params: TowerParams) -> trimesh.Trimesh:
    """Build the tower mesh standing on z = 0, centred at x = y = 0."""
    if params.family != "classic":
        return _family.build_variant(params, FAMILIES)
    parts = {"lattice": _lattice, "lighthouse": _lighthouse, "telecom": _telecom}[params.kind](params)
    return MeshBuilder().add(*parts).mesh()
