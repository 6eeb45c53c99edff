"""Ships and boats, standing on their keel: a lofted hull with a fine bow (raked stem, rising forefoot), a
transom stern and deck sheer, and one of four topsides:

- ``cargo``: superstructure aft with bridge wings, a funnel, container stacks on deck;
- ``ferry``: a long multi-tier superstructure with one or two raked funnels;
- ``warship``: a midships superstructure, a mast with a yard, a gun turret forward;
- ``sailboat`` (20-35 m): a low cabin, one or two masts with main sails and a jib.

Bow at +x. The mesh is closed parts (each part watertight and wound outward), not a single watertight solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _family, _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, concat, loft, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _hulls, cruise_ship, motor_yacht, patrol_boat, sailing_yacht

FAMILIES = {"classic": None, "cruise_ship": cruise_ship, "patrol_boat": patrol_boat, "motor_yacht": motor_yacht,
            "sailing_yacht": sailing_yacht}
"""Sub-families: 'classic' (the fields of :class:`WatercraftParams`), then modules of
:mod:`prednbv.objects.families`."""


@dataclasses.dataclass(frozen=True)
class WatercraftParams(_params.Params):
    """Parameters of a watercraft. Lengths in metres, ratios unitless."""

    kind: str = param("cargo", choices=("cargo", "ferry", "warship", "sailboat"))
    """Topside arrangement: 'cargo', 'ferry', 'warship' or 'sailboat'."""
    length: float = param(80.0, 20.0, 120.0)
    """Hull length, metres, in [20, 120] (sampling gives sailboats 20-35 m)."""
    beam: float = param(0.16, 0.12, 0.21)
    """Beam (width) over length, in [0.12, 0.21]."""
    depth: float = param(0.08, 0.06, 0.11)
    """Hull depth (keel to deck) over length, in [0.06, 0.11]."""
    fullness: float = param(3.0, 2.0, 5.0)
    """Section shape exponent (2: round bilge, 5: boxy), in [2, 5]."""
    bow_fraction: float = param(0.35, 0.2, 0.45)
    """Share of the length over which the bow narrows, in [0.2, 0.45]."""
    transom: float = param(0.75, 0.5, 0.95)
    """Stern (transom) width over the beam, in [0.5, 0.95]."""
    sheer: float = param(0.15, 0.0, 0.35)
    """Rise of the deck at the bow over the depth, in [0, 0.35]."""
    tiers: int = param(3, 1, 4)
    """Superstructure tiers (decks), in [1, 4]."""
    superstructure_at: float = param(0.2, 0.1, 0.6)
    """Superstructure centre from the stern over length (cargo uses 0.1-0.25 of this range), in [0.1, 0.6]."""
    funnels: int = param(1, 1, 2)
    """Funnels (cargo, ferry) or masts (sailboat), in [1, 2]."""
    cargo_load: float = param(0.6, 0.0, 1.0)
    """How full the container deck is (cargo), in [0, 1]."""
    detail_seed: int = param(0, 0, 2**31 - 1)
    """Seed of the container stack heights (cargo), in [0, 2**31 - 1]."""
    family: str = param("classic", choices=tuple(FAMILIES))
    """Sub-family: 'classic' (the ``kind`` above: cargo, ferry, warship or sailboat), or 'cruise_ship',
    'patrol_boat', 'motor_yacht', 'sailing_yacht' (from ``variant``)."""
    variant: _params.Params | None = None
    """The family's own parameters (None for 'classic'; the family's defaults if None otherwise)."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> WatercraftParams:
    """Draw watercraft parameters uniformly from their ranges (sailboats 20-35 m, cargo bridges aft); ``family``
    pins the sub-family."""
    p = _params.sample(WatercraftParams, rng, **_family.fixed(family))
    if p.kind == "sailboat":
        p = dataclasses.replace(p, length=20.0 + 0.15 * (p.length - 20.0), tiers=1)
    if p.kind == "cargo":
        p = dataclasses.replace(p, superstructure_at=0.1 + 0.3 * (p.superstructure_at - 0.1))
    return _family.attach(p, FAMILIES, rng)


def _hull(p: WatercraftParams) -> tuple[Part, float]:
    """The hull loft from the transom (x = 0) to the stem (x = length). Returns it and the deck height amidships."""
    depth = p.depth * p.length
    hull = _hulls.hull(p.length, p.beam * p.length, depth, p.fullness, p.bow_fraction, p.transom, p.sheer)
    return hull, depth


def _tiers(p: WatercraftParams, x_centre: float, length: float, z: float, height: float = 2.8) -> Part:
    """Stacked deckhouse boxes, each shorter and narrower than the one below."""
    k = np.arange(p.tiers)
    shrink = 1.0 - 0.12 * k
    centres = np.stack([x_centre + 0.04 * length * k, 0 * k, z + (k + 0.5) * height], -1)
    ext = np.stack([length * shrink, 0.8 * p.beam * p.length * (1 - 0.06 * k), np.full(p.tiers, height)], -1)
    return boxes(centres, ext)


def _funnels(p: WatercraftParams, xs: np.ndarray, z0: float, height: float, radius: float) -> Part:
    """Raked elliptic funnels rising from ``z0`` at stations ``xs``."""
    z = np.array([z0, z0 + height])
    parts = [sections("z", z, [1.3 * radius, 1.2 * radius], [0.8 * radius, 0.75 * radius], [x, x - 0.2 * height],
                      0.0, m=16) for x in xs]
    return concat(parts)


def _containers(p: WatercraftParams, deck: float, x0: float, x1: float) -> Part:
    """Container stacks (6.1 x 2.44 x 2.6 m) in bays between x0 and x1, heights from ``detail_seed``."""
    rng = np.random.default_rng(p.detail_seed)
    bays = max(int((x1 - x0) // 6.4), 1)
    rows = max(int(0.8 * p.beam * p.length // 2.5), 1)
    heights = np.floor(rng.uniform(0.0, 1.0, (bays, rows)) * 4.0 * p.cargo_load + 0.5).astype(int)
    bay, row = np.nonzero(heights > 0)
    if len(bay) == 0:
        return boxes([[0.5 * (x0 + x1), 0.0, deck + 0.2]], [[x1 - x0, 0.8 * p.beam * p.length, 0.4]])
    h = heights[bay, row] * 2.6
    centres = np.stack([x0 + (bay + 0.5) * 6.4, (row - 0.5 * (rows - 1)) * 2.5, deck + 0.5 * h], -1)
    return boxes(centres, np.stack([np.full_like(h, 6.1), np.full_like(h, 2.44), h], -1))


def _cargo(p: WatercraftParams, deck: float) -> list[Part]:
    """Aft superstructure with bridge wings and funnel, containers forward."""
    x = p.superstructure_at * p.length
    length = 0.12 * p.length
    top = deck + 2.8 * p.tiers
    wings = boxes([[x + 0.3 * length, 0.0, top - 1.0]], [[0.3 * length, p.beam * p.length, 1.2]])
    funnel = _funnels(p, np.array([x - 0.6 * length]), deck, 2.8 * p.tiers + 3.0, 0.03 * p.beam * p.length + 0.8)
    cargo = _containers(p, deck, x + 0.7 * length, 0.86 * p.length)
    return [_tiers(p, x, length, deck), wings, funnel, cargo]


def _ferry(p: WatercraftParams, deck: float) -> list[Part]:
    """A long superstructure over most of the hull with raked funnels on top."""
    x = (0.3 + 0.3 * (p.superstructure_at - 0.1) / 0.5) * p.length
    length = 0.5 * p.length
    top = deck + 2.8 * p.tiers
    xs = x + np.linspace(-0.1, 0.05, p.funnels) * p.length
    return [_tiers(p, x, length, deck), _funnels(p, xs, top - 1.0, 5.0, 0.04 * p.length)]


def _warship(p: WatercraftParams, deck: float) -> list[Part]:
    """Midships superstructure, a mast with a yard and radar, a forward gun turret with its barrel."""
    x = (0.35 + 0.2 * (p.superstructure_at - 0.1) / 0.5) * p.length
    length = 0.2 * p.length
    top = deck + 2.8 * p.tiers
    mast_top = top + 0.12 * p.length
    mast = struts([[x + 0.1 * length, 0, top]], [[x + 0.1 * length, 0, mast_top]], 0.35, 0.15, sides=6)
    yard = struts([[x + 0.1 * length, -0.25 * p.beam * p.length, mast_top - 2.0]],
                  [[x + 0.1 * length, 0.25 * p.beam * p.length, mast_top - 2.0]], 0.12, sides=4)
    radar = boxes([[x + 0.1 * length, 0.0, mast_top - 4.5]], [[1.0, 3.5, 1.2]])
    gun_x = 0.78 * p.length
    turret = sections("z", [deck, deck + 2.2], [2.4, 1.8], [2.0, 1.6], gun_x, 0.0, m=12)
    barrel = struts([[gun_x + 1.0, 0, deck + 1.3]], [[gun_x + 1.0 + 0.06 * p.length, 0, deck + 1.6]], 0.18,
                    sides=8)
    funnel = _funnels(p, np.array([x - 0.35 * length]), top - 1.0, 4.0, 0.03 * p.length)
    return [_tiers(p, x, length, deck), mast, yard, radar, turret, barrel, funnel]


def _sail(corners: np.ndarray, thickness: float = 0.08) -> Part:
    """A thin triangular sail through three corners (3, 3), thickened along y."""
    ring = np.stack([corners - [0, thickness, 0], corners + [0, thickness, 0]])
    return loft(ring)


def _sailboat(p: WatercraftParams, deck: float) -> list[Part]:
    """A low cabin, masts with a boom and mainsail each, and a jib from the bow to the main mast."""
    cabin = boxes([[0.4 * p.length, 0, deck + 0.8]], [[0.25 * p.length, 0.55 * p.beam * p.length, 1.6]])
    heights = 1.25 * p.length * np.array([1.0, 0.7])[: p.funnels]
    xs = p.length * np.array([0.55, 0.25])[: p.funnels]
    parts = [cabin]
    for x, h in zip(xs, heights, strict=True):
        parts.append(struts([[x, 0, deck]], [[x, 0, deck + h]], 0.18, 0.08, sides=8))
        boom = 0.3 * p.length * h / heights[0]
        parts.append(struts([[x, 0, deck + 2.2]], [[x - boom, 0, deck + 2.2]], 0.1, sides=6))
        parts.append(_sail(np.array([[x - 0.15, 0, deck + 2.4], [x - 0.15, 0, deck + 0.95 * h],
                                     [x - boom, 0, deck + 2.4]])))
    main_x, main_h = xs[0], heights[0]
    parts.append(_sail(np.array([[1.02 * p.length, 0, deck + 1.6 + p.sheer * p.depth * p.length],
                                 [main_x + 0.2, 0, deck + 0.85 * main_h], [main_x + 0.4, 0, deck + 1.8]])))
    return parts


def build(params: WatercraftParams) -> trimesh.Trimesh:
    """Build the watercraft mesh standing on its keel on z = 0, centred at x = y = 0."""
    if params.family != "classic":
        return _family.build_variant(params, FAMILIES)
    hull, deck = _hull(params)
    topside = {"cargo": _cargo, "ferry": _ferry, "warship": _warship, "sailboat": _sailboat}[params.kind]
    return MeshBuilder().add(hull, *topside(params, deck)).mesh()
