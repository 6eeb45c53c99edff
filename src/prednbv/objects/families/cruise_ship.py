"""Cruise ships: a long hull under a tall block of 7-14 passenger decks set back in terraces at both ends, bridge
wings at the front, lifeboats along both sides, one or two funnels aft and a radar mast; 120-300 m long.

Bow at +x; standing on the keel at z = 0. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, capsules, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _hulls


@dataclasses.dataclass(frozen=True)
class CruiseShipParams(_params.Params):
    """Parameters of a cruise ship. Lengths in metres, ratios unitless."""

    length: float = param(220.0, 120.0, 300.0)
    """Hull length, metres, in [120, 300]."""
    beam: float = param(0.13, 0.115, 0.15)
    """Beam over length, in [0.115, 0.15]."""
    depth: float = param(0.065, 0.055, 0.08)
    """Hull depth (keel to main deck) over length, in [0.055, 0.08]."""
    decks: int = param(10, 7, 14)
    """Passenger decks above the hull, in [7, 14]."""
    block: float = param(0.72, 0.6, 0.8)
    """Length of the lowest deck block over the hull length, in [0.6, 0.8]."""
    terrace: float = param(0.5, 0.2, 1.0)
    """How steeply the aft decks step back (0: a sheer stern, 1: deep terraces), in [0.2, 1.0]."""
    funnels: int = param(1, choices=(1, 1, 2))
    """Funnels, 1 or 2."""
    lifeboats: int = param(8, 5, 12)
    """Lifeboats per side, in [5, 12]."""


PARAMS = CruiseShipParams


def sample_params(rng: np.random.Generator) -> CruiseShipParams:
    """Draw cruise-ship parameters uniformly from their ranges."""
    return _params.sample(CruiseShipParams, rng)


def _decks(p: CruiseShipParams, deck: float, beam: float) -> tuple[Part, float, float]:
    """The stepped deck block; returns it, its forward end's x and the top deck's z."""
    h = 2.9
    k = np.arange(p.decks)
    front0 = 0.86 * p.length
    back0 = front0 - p.block * p.length
    front = front0 - 0.008 * p.length * k ** 1.2
    back = back0 + p.terrace * 0.012 * p.length * k
    widths = beam * np.where(k < 2, 0.98, 1.0) * (1.0 - 0.015 * np.clip(k - p.decks + 3, 0, None))
    return _hulls.tiers(0.5 * (front + back), front - back, widths, deck, h), front0, deck + h * p.decks


def _lifeboats(p: CruiseShipParams, deck: float, beam: float, front: float) -> Part:
    """Lifeboats (capsules) hung outside both sides, three decks up."""
    x = np.linspace(front - 0.55 * p.block * p.length, front - 0.12 * p.length, p.lifeboats)
    z = deck + 2.9 * 3 + 1.0
    y = 0.5 * beam + 1.5
    boat = 0.045 * p.length / 10.0 + 4.5
    p0 = np.concatenate([np.stack([x - 0.5 * boat, np.full_like(x, y), np.full_like(x, z)], -1),
                         np.stack([x - 0.5 * boat, np.full_like(x, -y), np.full_like(x, z)], -1)])
    return capsules(p0, p0 + [boat, 0, 0], 1.4, m=10, k=3)


def build(params: CruiseShipParams) -> trimesh.Trimesh:
    """Build the ship standing on its keel on z = 0, centred at x = y = 0."""
    depth, beam = params.depth * params.length, params.beam * params.length
    hull = _hulls.hull(params.length, beam, depth, fullness=3.2, bow=0.25, transom=0.9, sheer=0.1)
    block, front, top = _decks(params, depth, beam)
    wings = boxes([[front - 0.03 * params.length, 0, top - 2.0 - 2.9 * 2]], [[6.0, 1.1 * beam, 1.6]])
    xs = front - params.block * params.length * np.array([0.72, 0.55])[: params.funnels]
    funnel_r = 0.03 * params.length
    funnels = sections("z", [top - 1.0, top + 0.05 * params.length + 4.0], 1.4 * funnel_r, 0.8 * funnel_r, 0.0,
                       0.0, m=16)
    parts: list[Part] = [hull, block, wings, _lifeboats(params, depth, beam, front)]
    parts += [funnels._replace(vertices=funnels.vertices + [x, 0, 0]) for x in xs]
    mast_x = front - 0.12 * params.length
    parts.append(struts([[mast_x, 0, top]], [[mast_x, 0, top + 0.04 * params.length + 3.0]], 0.6, 0.3, sides=6))
    return MeshBuilder().add(*parts).mesh()
