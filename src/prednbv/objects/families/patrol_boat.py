"""Patrol boats and fast craft: a fine-bowed planing hull with high freeboard, a bridge deckhouse forward of
midships, a mast with radar, a deck gun on the foredeck, and a rigid-hull inflatable on the afterdeck;
20-60 m long.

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
class PatrolBoatParams(_params.Params):
    """Parameters of a patrol boat. Lengths in metres, ratios unitless."""

    length: float = param(35.0, 20.0, 60.0)
    """Hull length, metres, in [20, 60]."""
    beam: float = param(0.18, 0.16, 0.22)
    """Beam over length, in [0.16, 0.22]."""
    depth: float = param(0.11, 0.09, 0.13)
    """Hull depth over length, in [0.09, 0.13]."""
    bridge_at: float = param(0.55, 0.45, 0.65)
    """Deckhouse centre from the stern over length, in [0.45, 0.65]."""
    tiers: int = param(2, 1, 2)
    """Deckhouse tiers, in [1, 2]."""
    gun: bool = param(True, choices=(True, True, False))
    """A deck gun on the foredeck."""
    rib: bool = param(True, choices=(True, False))
    """A rigid-hull inflatable boat on the afterdeck."""


PARAMS = PatrolBoatParams


def sample_params(rng: np.random.Generator) -> PatrolBoatParams:
    """Draw patrol-boat parameters uniformly from their ranges."""
    return _params.sample(PatrolBoatParams, rng)


def _topside(p: PatrolBoatParams, deck: float, beam: float) -> list[Part]:
    """Deckhouse with a raked front, mast, radar, gun and RIB."""
    L = p.length
    x = p.bridge_at * L
    length = 0.25 * L
    h = 2.4
    k = np.arange(p.tiers)
    x_k = x - 0.08 * length * k
    lengths = length * (1.0 - 0.3 * k)
    house = sections("x", np.array([x - 0.5 * length, x + 0.3 * length, x + 0.5 * length]),
                     [0.4 * beam, 0.4 * beam, 0.3 * beam], [0.5 * h * p.tiers, 0.5 * h * p.tiers, 0.35 * h * p.tiers],
                     0.0, deck + 0.5 * h * p.tiers, m=12, power=6.0)
    parts = [house, _hulls.tiers(x_k[1:], lengths[1:], np.full(p.tiers - 1, 0.6 * beam), deck + h, h)
             if p.tiers > 1 else boxes([[x, 0, deck + h + 0.2]], [[0.6 * length, 0.6 * beam, 0.4]])]
    top = deck + h * p.tiers
    mast_x = x - 0.1 * length
    parts.append(struts([[mast_x, 0, top]], [[mast_x, 0, top + 0.15 * L]], 0.25, 0.1, sides=6))
    parts.append(boxes([[mast_x, 0, top + 0.11 * L]], [[0.6, 0.04 * L + 1.0, 0.3]]))
    if p.gun:
        gx = 0.8 * L
        parts.append(sections("z", [deck, deck + 1.2], [1.0, 0.8], [0.9, 0.7], gx, 0.0, m=12))
        parts.append(struts([[gx + 0.4, 0, deck + 0.8]], [[gx + 0.4 + 0.05 * L, 0, deck + 1.0]], 0.08, sides=6))
    if p.rib:
        parts.append(capsules([[0.08 * L, 0, deck + 0.6]], [[0.08 * L + 0.12 * L, 0, deck + 0.6]], 0.5, m=10, k=3))
    return parts


def build(params: PatrolBoatParams) -> trimesh.Trimesh:
    """Build the boat standing on its keel on z = 0, centred at x = y = 0."""
    depth, beam = params.depth * params.length, params.beam * params.length
    hull = _hulls.hull(params.length, beam, depth, fullness=2.4, bow=0.45, transom=0.85, sheer=0.3)
    return MeshBuilder().add(hull, *_topside(params, depth, beam)).mesh()
