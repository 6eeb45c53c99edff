"""Motor yachts: a sleek hull with a sharply raked stem, 2-4 rounded superstructure decks each shorter and set
further aft than the one below, a raked radar mast on the top deck, and a tender on the aft deck; 20-70 m long.

Bow at +x; standing on the keel at z = 0. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, capsules, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _hulls


@dataclasses.dataclass(frozen=True)
class MotorYachtParams(_params.Params):
    """Parameters of a motor yacht. Lengths in metres, ratios unitless."""

    length: float = param(40.0, 20.0, 70.0)
    """Hull length, metres, in [20, 70]."""
    beam: float = param(0.19, 0.17, 0.23)
    """Beam over length, in [0.17, 0.23]."""
    depth: float = param(0.09, 0.075, 0.11)
    """Hull depth over length, in [0.075, 0.11]."""
    decks: int = param(3, 2, 4)
    """Superstructure decks, in [2, 4]."""
    deck_height: float = param(2.6, 2.3, 3.0)
    """Height of each deck, metres, in [2.3, 3.0]."""
    rake: float = param(0.5, 0.2, 0.9)
    """How much each deck's front is set back and raked, in [0.2, 0.9]."""
    tender: bool = param(True, choices=(True, False))
    """A tender on the aft deck."""


PARAMS = MotorYachtParams


def sample_params(rng: np.random.Generator) -> MotorYachtParams:
    """Draw motor-yacht parameters uniformly from their ranges."""
    return _params.sample(MotorYachtParams, rng)


def _deck(x_back: float, x_front: float, half_w: float, z: float, h: float, rake: float) -> Part:
    """One superstructure deck from ``x_back`` to ``x_front``: a rounded section whose front slopes back."""
    length = x_front - x_back
    t = np.array([0.0, 0.04, 0.6, 0.85, 1.0])
    x = x_back + t * length
    hw = half_w * np.array([0.9, 1.0, 1.0, 0.85, 0.45])
    top = np.array([1.0, 1.0, 1.0, 1.0 - 0.4 * rake, 0.35])
    half_h = 0.5 * h * np.array([1.0, 1.0, 1.0, 1.0, 1.0]) * (0.5 + 0.5 * top)
    zc = z + half_h
    return sections("x", x, hw, half_h, 0.0, zc, m=16, power=4.0)


def build(params: MotorYachtParams) -> trimesh.Trimesh:
    """Build the yacht standing on its keel on z = 0, centred at x = y = 0."""
    L = params.length
    depth, beam = params.depth * L, params.beam * L
    parts: list[Part] = [_hulls.hull(L, beam, depth, fullness=2.6, bow=0.42, transom=0.8, sheer=0.25)]
    h = params.deck_height
    for k in range(params.decks):
        back = (0.1 + 0.08 * k * params.rake) * L
        front = (0.75 - (0.07 + 0.05 * params.rake) * k) * L
        half_w = 0.5 * beam * (0.92 - 0.1 * k)
        parts.append(_deck(back, front, half_w, depth + k * h, h, params.rake))
    top = depth + params.decks * h
    mast_x = (0.45 - 0.03 * params.decks) * L
    parts.append(struts([[mast_x, 0, top - 0.3]], [[mast_x - 1.5, 0, top + 0.06 * L + 1.5]], 0.35, 0.15, sides=6))
    if params.tender:
        parts.append(capsules([[0.02 * L + 0.5, 0, depth + 0.7]], [[0.02 * L + 0.5 + 0.1 * L, 0, depth + 0.7]], 0.7,
                              m=10, k=3))
    return MeshBuilder().add(*parts).mesh()
