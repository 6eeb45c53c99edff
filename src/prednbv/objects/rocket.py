"""Launch vehicles standing on their engines: 1-3 stages, an ogive nose (or a payload fairing), 3-4 fins,
0-4 strap-on boosters with nose cones, engine bells under the core and the boosters. Axis along z.

The mesh is closed parts (each part watertight and wound outward), not a single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _family, _params
from prednbv.objects._mesh import MeshBuilder, Part, rotation_z, sections, struts, transform
from prednbv.objects._params import param
from prednbv.objects._wing import panels
from prednbv.objects.families import heavy_launcher, sounding_rocket, soyuz

FAMILIES = {"classic": None, "heavy": heavy_launcher, "soyuz": soyuz, "sounding": sounding_rocket}
"""Sub-families: 'classic' (the fields of :class:`RocketParams`), then modules of :mod:`prednbv.objects.families`."""


@dataclasses.dataclass(frozen=True)
class RocketParams(_params.Params):
    """Parameters of a rocket. Lengths in metres, ratios unitless."""

    height: float = param(50.0, 15.0, 110.0)
    """Overall height from the engine bells to the nose tip, metres, in [15, 110]."""
    diameter: float = param(0.08, 0.055, 0.12)
    """First-stage diameter over height, in [0.055, 0.12]."""
    stages: int = param(2, 1, 3)
    """Number of stages stacked on the first, in [1, 3]."""
    first_stage: float = param(0.55, 0.4, 0.65)
    """First stage's share of the body length (the rest is split among upper stages), in [0.4, 0.65]."""
    stage_taper: float = param(0.85, 0.6, 1.0)
    """Diameter of each stage over the one below, in [0.6, 1.0]."""
    fairing: float = param(1.0, 1.0, 1.35)
    """Payload fairing diameter over the top stage's (1: no bulge), in [1.0, 1.35]."""
    nose: float = param(2.0, 1.2, 3.2)
    """Nose cone length over its base diameter, in [1.2, 3.2]."""
    nose_bluntness: float = param(0.6, 0.35, 1.0)
    """Ogive exponent of the nose (small: pointed cone, 1: round ogive), in [0.35, 1.0]."""
    fins: int = param(4, choices=(3, 4))
    """Number of fins at the base, 3 or 4."""
    fin_span: float = param(0.6, 0.25, 1.0)
    """Fin span over first-stage diameter, in [0.25, 1.0]."""
    fin_chord: float = param(1.4, 0.8, 2.2)
    """Fin root chord over first-stage diameter, in [0.8, 2.2]."""
    boosters: int = param(0, choices=(0, 0, 1, 2, 2, 3, 4, 4))
    """Number of strap-on boosters, 0-4."""
    booster_diameter: float = param(0.4, 0.28, 0.55)
    """Booster diameter over first-stage diameter, in [0.28, 0.55]."""
    booster_length: float = param(0.45, 0.28, 0.65)
    """Booster length over overall height, in [0.28, 0.65]."""
    engines: int = param(1, choices=(1, 1, 3, 4, 5))
    """Engine bells under the core, in {1, 3, 4, 5}."""
    family: str = param("classic", choices=tuple(FAMILIES))
    """Sub-family: 'classic' (a 1-3 stage launcher from the fields above), 'heavy' (side cores), 'soyuz' (conical
    strap-ons) or 'sounding' (a finned sounding rocket), the last three from ``variant``."""
    variant: _params.Params | None = None
    """The family's own parameters (None for 'classic'; the family's defaults if None otherwise)."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> RocketParams:
    """Draw rocket parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _family.attach(_params.sample(RocketParams, rng, **_family.fixed(family)), FAMILIES, rng)


def _nose_profile(base: float, radius: float, length: float, bluntness: float):
    """Stations and radii of an ogive-like nose from ``base`` up to the tip. Returns two (K,)."""
    t = np.linspace(0.0, 1.0, 9)
    return base + t * length, radius * (1.0 - t**2) ** bluntness * (1.0 - 0.02 * t)


def _body(p: RocketParams, bell: float) -> tuple[Part, float]:
    """The core's loft: stages with conical interstages, fairing and nose. Returns the part and stage-1 radius."""
    r = 0.5 * p.diameter * p.height
    nose_length = p.nose * 2.0 * r * p.stage_taper ** (p.stages - 1) * p.fairing
    body = p.height - bell - nose_length
    lengths = [body] if p.stages == 1 else [p.first_stage * body] + [(1 - p.first_stage) * body / (p.stages - 1)] * (
        p.stages - 1)
    z, radii, top, radius = [bell], [r], bell, r
    for length in lengths[:-1]:
        top += length
        z += [top, top + 0.8 * radius * (1.0 - p.stage_taper) + 0.01 * r]
        radii += [radius, radius * p.stage_taper]
        radius *= p.stage_taper
    top += lengths[-1]
    if p.fairing > 1.0:
        start = top - 0.35 * lengths[-1]
        z += [start, start + 1.5 * radius * (p.fairing - 1.0) + 0.01 * r]
        radii += [radius, radius * p.fairing]
        radius *= p.fairing
    z.append(top)
    radii.append(radius)
    nz, nr = _nose_profile(top, radius, p.height - top, p.nose_bluntness)
    stations, radius_all = np.concatenate([z, nz[1:]]), np.concatenate([radii, nr[1:]])
    radius_all[-1] = 0.0
    return sections("z", stations, radius_all, radius_all, m=24), r


def _bells(centres: np.ndarray, radius: float, height: float) -> Part:
    """Engine bells (frusta, wide end down) with their throat at ``centres`` (B, 3) z = ``height``."""
    bottom = centres * [1.0, 1.0, 0.0]
    return struts(bottom, bottom + [0.0, 0.0, height], radius, 0.45 * radius, sides=14)


def _engine_layout(n: int, spread: float) -> np.ndarray:
    """Horizontal positions of ``n`` engines: one in the middle, the rest on a ring. Returns (n, 3)."""
    if n == 1:
        return np.zeros((1, 3))
    ring = n - 1 if n in (3, 5) else n
    ang = np.linspace(0.0, 2 * np.pi, ring, endpoint=False) + np.pi / 4
    pts = np.stack([spread * np.cos(ang), spread * np.sin(ang), np.zeros(ring)], -1)
    return np.concatenate([np.zeros((1, 3)), pts]) if ring < n else pts


def _fins(p: RocketParams, r: float, bell: float) -> list[Part]:
    """Trapezoidal fins on the first stage's base, swept back, evenly spaced."""
    chord, span = p.fin_chord * 2 * r, p.fin_span * 2 * r
    root = np.array([[r * 0.9, 0.0, bell + chord]])
    tip = root + [span, 0.0, -0.55 * chord]
    fin = panels(root, tip, chord, 0.45 * chord, (0, 0, -1), (0, 1, 0), 0.08)
    return [transform(fin, rotation_z(2 * np.pi * k / p.fins)) for k in range(p.fins)]


def _boosters(p: RocketParams, r: float, bell: float) -> list[Part]:
    """Strap-on boosters around the core, between the fins, each with a nose cone and a bell."""
    rb = p.booster_diameter * r
    length = p.booster_length * p.height
    phase = np.pi / p.fins
    parts = []
    for k in range(p.boosters):
        ang = phase + 2 * np.pi * k / p.boosters
        cx, cy = (r + rb * 0.95) * np.cos(ang), (r + rb * 0.95) * np.sin(ang)
        nz, nr = _nose_profile(length - 2.5 * rb, rb, 2.5 * rb, 0.6)
        z = np.concatenate([[bell], nz])
        radius = np.concatenate([[rb], nr])
        radius[-1] = 0.0
        parts.append(sections("z", z, radius, radius, cx, cy, m=16))
        parts.append(_bells(np.array([[cx, cy, 0.0]]), 0.8 * rb, bell))
    return parts


def build(params: RocketParams) -> trimesh.Trimesh:
    """Build the rocket mesh standing on its engine bells on z = 0, centred at x = y = 0."""
    if params.family != "classic":
        return _family.build_variant(params, FAMILIES)
    r = 0.5 * params.diameter * params.height
    bell = 0.35 * r + 0.004 * params.height
    body, r = _body(params, bell)
    spread = 0.55 * r if params.engines > 1 else 0.0
    bell_r = 0.75 * r if params.engines == 1 else 0.38 * r
    builder = MeshBuilder().add(body, _bells(_engine_layout(params.engines, spread), bell_r, bell))
    builder.add(*_fins(params, r, bell), *_boosters(params, r, bell))
    return builder.mesh()
