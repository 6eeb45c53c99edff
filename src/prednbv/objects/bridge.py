"""Bridges of four kinds, the deck along x:

- ``girder``: a deck on 1-4 intermediate piers (twin columns with a cap beam) and end abutments;
- ``truss``: a Warren truss on both deck edges (top chords, diagonals, overhead cross beams);
- ``cable_stayed``: one or two H-shaped pylons with fans of stay cables to both deck edges;
- ``arch``: a tied arch over the deck on each side with vertical hangers.

Every kind has parapets and end abutments. The mesh is closed parts (each part watertight and wound outward), not a
single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class BridgeParams(_params.Params):
    """Parameters of a bridge. Lengths in metres, ratios unitless."""

    kind: str = param("girder", choices=("girder", "truss", "cable_stayed", "arch"))
    """Structure: 'girder', 'truss', 'cable_stayed' or 'arch'."""
    length: float = param(100.0, 40.0, 180.0)
    """Deck length between the abutments, metres, in [40, 180]."""
    width: float = param(12.0, 7.0, 24.0)
    """Deck width, metres, in [7, 24]."""
    clearance: float = param(12.0, 5.0, 28.0)
    """Height of the deck's underside above the ground, metres, in [5, 28]."""
    deck_depth: float = param(1.8, 1.0, 3.0)
    """Deck (girder) depth, metres, in [1.0, 3.0]."""
    spans: int = param(3, 2, 5)
    """Girder: number of spans (piers + 1), in [2, 5]."""
    rise: float = param(0.15, 0.08, 0.25)
    """Truss depth, arch rise, or pylon height above the deck, over the length (pylons use 1.5x), in [0.08, 0.25]."""
    members: int = param(8, 5, 14)
    """Truss panels, arch hangers, or stay cables per fan, in [5, 14]."""
    pylons: int = param(2, 1, 2)
    """Cable-stayed: number of pylons, in [1, 2]."""


def sample_params(rng: np.random.Generator) -> BridgeParams:
    """Draw bridge parameters uniformly from their ranges."""
    return _params.sample(BridgeParams, rng)


def _deck(p: BridgeParams) -> list[Part]:
    """Deck slab, parapets and end abutments."""
    z = p.clearance + 0.5 * p.deck_depth
    top = p.clearance + p.deck_depth
    deck = boxes([[0, 0, z]], [[p.length, p.width, p.deck_depth]])
    rail_y = 0.5 * p.width - 0.2
    rails = boxes([[0, rail_y, top + 0.5], [0, -rail_y, top + 0.5]], (p.length, 0.3, 1.0))
    end = 0.5 * p.length + 2.0
    abut = boxes([[end, 0, 0.5 * top], [-end, 0, 0.5 * top]], (4.0, p.width + 1.0, top))
    return [deck, rails, abut]


def _piers(p: BridgeParams, xs: np.ndarray) -> list[Part]:
    """Twin round columns with a cap beam under the deck at stations ``xs``."""
    if len(xs) == 0:
        return []
    col_r = 0.5 + 0.03 * p.clearance
    ys = np.array([0.3, -0.3]) * p.width
    feet = np.stack(np.broadcast_arrays(xs[:, None], ys[None], 0.0), -1).reshape(-1, 3)
    cols = struts(feet, feet + [0, 0, p.clearance - 1.0], col_r, 0.85 * col_r, sides=12)
    caps = boxes(np.stack([xs, 0 * xs, np.full_like(xs, p.clearance - 0.5)], -1), (2.5 * col_r, 0.8 * p.width, 1.0))
    return [cols, caps]


def _truss(p: BridgeParams) -> list[Part]:
    """Warren trusses on both edges: top chords, diagonals, and overhead cross beams."""
    n, h = p.members, p.rise * p.length
    base = p.clearance + p.deck_depth
    x = np.linspace(-0.5 * p.length, 0.5 * p.length, n + 1)
    y = 0.5 * p.width
    parts = []
    mid = 0.5 * (x[:-1] + x[1:])
    for side in (y, -y):
        bottom = np.stack([x, np.full_like(x, side), np.full_like(x, base)], -1)
        top = np.stack([mid, np.full_like(mid, side), np.full_like(mid, base + h)], -1)
        p0 = np.concatenate([top[:-1], bottom[:-1], bottom[1:]])
        p1 = np.concatenate([top[1:], top, top])
        parts.append(struts(p0, p1, 0.35, sides=4, phase=np.pi / 4))
    parts.append(struts(top, top * [1, -1, 1], 0.2, sides=4, phase=np.pi / 4))
    return parts


def _cable_stayed(p: BridgeParams) -> list[Part]:
    """H-shaped pylons (legs through the deck to the ground, a cross beam) and fans of cables to the deck edges."""
    xs = np.array([0.0]) if p.pylons == 1 else np.array([-0.25, 0.25]) * p.length
    height = p.clearance + p.deck_depth + 1.5 * p.rise * p.length
    y = 0.5 * p.width + 1.0
    feet = np.stack(np.broadcast_arrays(xs[:, None], np.array([y, -y])[None], 0.0), -1).reshape(-1, 3)
    legs = struts(feet, feet * [1, 0.6, 0] + [0, 0, height], 1.2, 0.8, sides=4, phase=np.pi / 4)
    beams = boxes(np.stack([xs, 0 * xs, np.full_like(xs, p.clearance - 0.5)], -1), (2.4, 2 * y, 1.5))
    reach = (0.5 if p.pylons == 1 else 0.23) * p.length
    anchors = np.linspace(0.15, 1.0, p.members) * reach
    parts = [legs, beams]
    deck = p.clearance + p.deck_depth
    for x in xs:
        ends = np.concatenate([x + anchors, x - anchors])
        z_top = height - np.linspace(0.5, 0.25 * (height - deck), p.members)
        z_top = np.concatenate([z_top, z_top])
        for side in (1.0, -1.0):
            low = np.stack([ends, np.full_like(ends, side * 0.5 * p.width), np.full_like(ends, deck)], -1)
            high = np.stack([np.full_like(ends, x), np.full_like(ends, side * 0.6 * y), z_top], -1)
            parts.append(struts(high, low, 0.12, sides=4))
    return parts


def _arch(p: BridgeParams) -> list[Part]:
    """A parabolic arch rib over each deck edge (polyline of struts) with vertical hangers."""
    base = p.clearance + p.deck_depth
    k = np.linspace(-1.0, 1.0, 25)
    x, z = 0.5 * p.length * k, base + p.rise * p.length * (1 - k**2)
    hx = np.linspace(-1.0, 1.0, p.members + 2)[1:-1]
    parts = []
    for side in (0.5 * p.width, -0.5 * p.width):
        rib = np.stack([x, np.full_like(x, side), z], -1)
        parts.append(struts(rib[:-1], rib[1:], 0.7, sides=6))
        top = np.stack([0.5 * p.length * hx, np.full_like(hx, side), base + p.rise * p.length * (1 - hx**2)], -1)
        parts.append(struts(top * [1, 1, 0] + [0, 0, base], top, 0.12, sides=4))
    return parts


def build(params: BridgeParams) -> trimesh.Trimesh:
    """Build the bridge mesh standing on z = 0, centred at x = y = 0."""
    builder = MeshBuilder().add(*_deck(params))
    if params.kind == "girder":
        xs = np.linspace(-0.5, 0.5, params.spans + 1)[1:-1] * params.length
        builder.add(*_piers(params, xs))
    elif params.kind == "truss":
        builder.add(*_truss(params), *_piers(params, np.array([0.0]) if params.length > 90 else np.array([])))
    elif params.kind == "cable_stayed":
        builder.add(*_cable_stayed(params))
    else:
        builder.add(*_arch(params))
    return builder.mesh()
