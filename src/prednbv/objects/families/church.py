"""Churches: a nave under a gable roof, buttresses along its walls, an optional transept crossing it, a round apse
at the east end, and a west tower with a spire; 20-80 m tall to the spire's tip.

Nave along x, the tower at -x. Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, gables, pyramids, sections, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class ChurchParams(_params.Params):
    """Parameters of a church. Lengths in metres, ratios unitless."""

    length: float = param(35.0, 18.0, 60.0)
    """Nave length, metres, in [18, 60]."""
    width: float = param(0.38, 0.28, 0.48)
    """Nave width over its length, in [0.28, 0.48]."""
    wall: float = param(0.32, 0.22, 0.42)
    """Wall height over the nave length, in [0.22, 0.42]."""
    pitch: float = param(0.45, 0.3, 0.7)
    """Roof rise over the nave width, in [0.3, 0.7]."""
    tower: float = param(1.6, 1.2, 2.2)
    """Tower height (to the spire's base) over the wall height, in [1.2, 2.2]."""
    spire: float = param(1.2, 0.6, 2.0)
    """Spire height over the tower's height, in [0.6, 2.0] (shortened to keep its tip under 100 m)."""
    transept: bool = param(True, choices=(True, False))
    """A transept crossing the nave."""
    apse: bool = param(True, choices=(True, False))
    """A round apse at the east end."""
    buttresses: int = param(4, 0, 7)
    """Buttresses along each side wall, in [0, 7]."""


PARAMS = ChurchParams


def sample_params(rng: np.random.Generator) -> ChurchParams:
    """Draw church parameters uniformly from their ranges."""
    return _params.sample(ChurchParams, rng)


def _nave(p: ChurchParams, w: float, h: float) -> list[Part]:
    """Nave walls and roof, the transept and the apse."""
    parts = [boxes([[0, 0, 0.5 * h]], [[p.length, w, h]]),
             gables([[0, 0, h]], [[p.length + 0.6, w + 0.6]], p.pitch * w)]
    if p.transept:
        x = 0.2 * p.length
        parts.append(boxes([[x, 0, 0.5 * h]], [[0.9 * w, 2.0 * w, h]]))
        roof = gables([[0, 0, 0]], [[2.0 * w + 0.6, 0.9 * w + 0.6]], p.pitch * w)
        parts.append(roof._replace(vertices=roof.vertices[:, [1, 0, 2]] + [x, 0, h], faces=roof.faces[:, ::-1]))
    if p.apse:
        r = 0.42 * w
        x = 0.5 * p.length
        parts.append(sections("z", [0.0, 0.9 * h], r, r, x, 0.0, m=16))
        parts.append(sections("z", [0.9 * h, 0.9 * h + 0.8 * p.pitch * w], [r + 0.3, 0.0], [r + 0.3, 0.0], x, 0.0,
                              m=16))
    if p.buttresses:
        x = np.linspace(-0.4, 0.4, p.buttresses) * p.length
        y = np.full_like(x, 0.5 * w + 0.35)
        c = np.concatenate([np.stack([x, y, 0.4 * h + 0 * x], -1), np.stack([x, -y, 0.4 * h + 0 * x], -1)])
        parts.append(boxes(c, (0.8, 0.7, 0.8 * h)))
    return parts


def _tower(p: ChurchParams, w: float, h: float) -> list[Part]:
    """The west tower, its belfry band, spire and cross."""
    tw = max(0.7 * w, 4.0)
    th = p.tower * h
    x = -0.5 * p.length - 0.45 * tw
    parts = [boxes([[x, 0, 0.5 * th]], [[tw, tw, th]]), boxes([[x, 0, th - 0.05 * th]], [[tw + 0.5, tw + 0.5, 0.6]])]
    spire = min(p.spire * th, 100.0 - th)  # the tallest spires stand about 100 m
    parts.append(pyramids([[x, 0, th]], [0.48 * tw], spire))
    top = th + spire
    parts.append(struts([[x, 0, top - 0.3]], [[x, 0, top + 2.0]], 0.08, sides=4))
    parts.append(struts([[x, -0.6, top + 1.3]], [[x, 0.6, top + 1.3]], 0.08, sides=4))
    return parts


def build(params: ChurchParams) -> trimesh.Trimesh:
    """Build the church standing on z = 0, centred at x = y = 0."""
    w, h = params.width * params.length, params.wall * params.length
    return MeshBuilder().add(*_nave(params, w, h), *_tower(params, w, h)).mesh()
