"""Parts shared by the watercraft families: a lofted hull (raked stem, rising forefoot, transom, sheer), deckhouse
tiers, lifeboats, masts and sails.

Ship frame: transom at x = 0, stem at x = length, keel at z = 0 amidships, z up, before grounding.
"""

from __future__ import annotations

import numpy as np

from prednbv.objects._mesh import Part, boxes, loft, sections


def hull_profile(power: float, m: int = 22) -> np.ndarray:
    """Unit hull section: the lower half superellipse from the right deck edge to the left, then back along the deck.

    Returns (m + 3, 2) float64 in (y, z), y in [-1, 1], z in [-1, 0] (0: deck).
    """
    t = np.linspace(0.0, -np.pi, m)
    c, s = np.cos(t), np.sin(t)
    lower = np.stack([np.sign(c) * np.abs(c) ** (2 / power), -np.abs(s) ** (2 / power)], -1)
    deck = np.stack([np.linspace(-1.0, 1.0, 5)[1:-1], np.zeros(3)], -1)
    return np.concatenate([lower, deck])


def hull(length: float, beam: float, depth: float, fullness: float = 3.0, bow: float = 0.35,
         transom: float = 0.75, sheer: float = 0.15, offset_y: float = 0.0) -> Part:
    """A hull loft from the transom (x = 0) to the stem (x = length), keel on z = 0 amidships.

    Parameters
    ----------
    length, beam, depth : float
        Hull length, full beam and depth (keel to deck amidships), metres.
    fullness : float
        Section exponent (2: round bilge, 5: boxy).
    bow : float
        Share of the length over which the bow narrows, in (0, 0.6).
    transom : float
        Transom width over the beam.
    sheer : float
        Rise of the deck at the bow over the depth.
    offset_y : float
        Hull centre line's y (a catamaran's two hulls), metres.
    """
    t = np.concatenate([np.linspace(0.0, 1.0 - bow, 5), np.linspace(1.0 - bow, 1.0, 12)[1:]])
    u = np.clip((t - (1.0 - bow)) / bow, 0.0, 1.0)
    stern = np.clip(t / 0.2, 0.0, 1.0)
    width = 0.5 * beam * (transom + (1.0 - transom) * np.sqrt(1 - (1 - stern) ** 2)) * np.sqrt(1 - u**1.8 + 1e-3)
    keel = depth * (0.12 * (1 - stern) ** 2 + 0.55 * u**2.5)
    deck = depth * (1.0 + sheer * u**2)
    x = t * length + 0.04 * length * u**2
    return sections("x", x, width, deck - keel, offset_y, deck, profile=hull_profile(fullness))


def tiers(x_centres, lengths, widths, z0: float, height: float) -> Part:
    """Stacked deckhouse boxes: tier k at ``x_centres[k]`` with ``lengths[k]`` x ``widths[k]``, ``height`` each."""
    x = np.asarray(x_centres, dtype=np.float64)
    k = np.arange(len(x))
    centres = np.stack([x, 0 * x, z0 + (k + 0.5) * height], -1)
    return boxes(centres, np.stack([lengths, widths, np.full(len(x), height)], -1))


def sail(corners: np.ndarray, thickness: float = 0.06) -> Part:
    """A thin triangular sail through three corners (3, 3), thickened along y."""
    return loft(np.stack([corners - [0, thickness, 0], corners + [0, thickness, 0]]))
