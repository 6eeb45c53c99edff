"""Sailing yachts: a monohull with a low cabin trunk, a fin keel with a ballast bulb and a spade rudder (it
rests on the bulb), or a catamaran (two slender hulls under a bridge deck); one or two masts with a boom,
mainsail and jib; 9-30 m long, masts to about 1.5 hull lengths.

Bow at +x; resting on its keel (catamaran: its hulls) at z = 0. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, ellipsoids, struts
from prednbv.objects._params import param
from prednbv.objects._wing import panels
from prednbv.objects.families import _hulls


@dataclasses.dataclass(frozen=True)
class SailingYachtParams(_params.Params):
    """Parameters of a sailing yacht. Lengths in metres, ratios unitless."""

    length: float = param(14.0, 9.0, 30.0)
    """Hull length, metres, in [9, 30]."""
    hulls: int = param(1, choices=(1, 1, 1, 2))
    """One hull (monohull) or two (catamaran)."""
    beam: float = param(0.3, 0.25, 0.36)
    """Beam over length (catamaran: overall beam is 1.6x this), in [0.25, 0.36]."""
    keel: float = param(0.16, 0.1, 0.2)
    """Monohull keel depth below the hull over length, in [0.1, 0.2]."""
    mast: float = param(1.35, 1.1, 1.6)
    """Main mast height over length, in [1.1, 1.6]."""
    masts: int = param(1, choices=(1, 1, 2))
    """Masts: a sloop (1) or a ketch (2)."""
    sails: bool = param(True, choices=(True, True, False))
    """Sails set (else furled: bare masts and booms)."""


PARAMS = SailingYachtParams


def sample_params(rng: np.random.Generator) -> SailingYachtParams:
    """Draw sailing-yacht parameters uniformly from their ranges."""
    return _params.sample(SailingYachtParams, rng)


def _hull_parts(p: SailingYachtParams) -> tuple[list[Part], float]:
    """The hull(s), cabin or bridge deck, keel and rudder; returns them and the deck height above the keel line."""
    L = p.length
    depth = 0.09 * L
    if p.hulls == 2:
        beam = 1.6 * p.beam * L
        hulls = [_hulls.hull(L, 0.22 * beam, depth, 2.2, 0.4, 0.7, 0.1, y) for y in (0.39 * beam, -0.39 * beam)]
        bridge = boxes([[0.45 * L, 0, depth + 0.2]], [[0.55 * L, 0.8 * beam, 0.6]])
        cabin = boxes([[0.45 * L, 0, depth + 0.9]], [[0.3 * L, 0.45 * beam, 1.2]])
        return hulls + [bridge, cabin], depth + 0.5
    beam = p.beam * L
    hull = _hulls.hull(L, beam, depth, 2.3, 0.45, 0.8, 0.15)
    cabin = boxes([[0.5 * L, 0, depth + 0.4]], [[0.35 * L, 0.55 * beam, 0.8]])
    k = p.keel * L
    fin = panels([[0.55 * L, 0, 0.1]], [[0.55 * L - 0.25 * k, 0, -k]], 0.14 * L, 0.1 * L, (-1, 0, 0), (0, 1, 0),
                 0.12)
    bulb = ellipsoids([[0.55 * L - 0.25 * k - 0.05 * L, 0, -k]], [[0.12 * L, 0.03 * L, 0.025 * L]], m=12, k=6)
    rudder = panels([[0.1 * L, 0, 0.15]], [[0.09 * L, 0, -0.6 * k]], 0.06 * L, 0.045 * L, (-1, 0, 0), (0, 1, 0), 0.1)
    return [hull, cabin, fin, bulb, rudder], depth


def _rig(p: SailingYachtParams, deck: float) -> list[Part]:
    """Masts, booms, mainsails and a jib from the bow to the main mast."""
    L = p.length
    xs = L * np.array([0.58, 0.22])[: p.masts]
    heights = p.mast * L * np.array([1.0, 0.65])[: p.masts]
    parts = []
    for x, h in zip(xs, heights, strict=True):
        boom = 0.38 * L * h / heights[0]
        parts.append(struts([[x, 0, deck]], [[x, 0, deck + h]], 0.012 * L + 0.05, 0.006 * L + 0.03, sides=8))
        parts.append(struts([[x, 0, deck + 1.5]], [[x - boom, 0, deck + 1.7]], 0.008 * L + 0.04, sides=6))
        if p.sails:
            parts.append(_hulls.sail(np.array([[x - 0.1, 0, deck + 1.8], [x - 0.1, 0, deck + 0.96 * h],
                                               [x - boom, 0, deck + 1.9]])))
    if p.sails:
        parts.append(_hulls.sail(np.array([[1.0 * L, 0, deck + 0.6], [xs[0] + 0.15, 0, deck + 0.85 * heights[0]],
                                           [xs[0] - 0.05 * L, 0, deck + 1.0]])))
    return parts


def build(params: SailingYachtParams) -> trimesh.Trimesh:
    """Build the yacht resting on its keel (or hulls) on z = 0, centred at x = y = 0."""
    hull, deck = _hull_parts(params)
    return MeshBuilder().add(*hull, *_rig(params, deck)).mesh()
