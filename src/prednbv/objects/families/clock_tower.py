"""Clock towers and campaniles: a square shaft on a plinth with string courses, clock faces on all four sides, an
open belfry (corner piers under a slab), and a pyramidal spire, a dome or a battlemented flat top with corner
pinnacles; 20-100 m tall.

Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, ellipsoids, pyramids, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class ClockTowerParams(_params.Params):
    """Parameters of a clock tower. Lengths in metres, ratios unitless."""

    height: float = param(45.0, 20.0, 100.0)
    """Height to the top of the roof, metres, in [20, 100]."""
    width: float = param(0.13, 0.09, 0.18)
    """Shaft width over height, in [0.09, 0.18]."""
    courses: int = param(3, 1, 5)
    """String courses (projecting bands) up the shaft, in [1, 5]."""
    clock_at: float = param(0.62, 0.5, 0.7)
    """Height of the clock faces' centres over the height, in [0.5, 0.7]."""
    belfry: float = param(0.12, 0.08, 0.16)
    """Belfry (open stage) height over the height, in [0.08, 0.16]."""
    roof: str = param("spire", choices=("spire", "spire", "dome", "flat"))
    """Roof: a pyramidal 'spire', a 'dome' or a 'flat' top with battlements."""
    pinnacles: bool = param(True, choices=(True, False))
    """Small pyramids on the corners at the roof's base."""


PARAMS = ClockTowerParams


def sample_params(rng: np.random.Generator) -> ClockTowerParams:
    """Draw clock-tower parameters uniformly from their ranges."""
    return _params.sample(ClockTowerParams, rng)


def _roof_height(p: ClockTowerParams) -> float:
    """Height of the roof above the belfry's top slab, metres."""
    return {"spire": 0.25, "dome": 0.1, "flat": 0.03}[p.roof] * p.height


def _shaft(p: ClockTowerParams, w: float, top: float) -> list[Part]:
    """Plinth, shaft, string courses and the four clock faces."""
    parts = [boxes([[0, 0, 0.03 * p.height]], [[1.15 * w, 1.15 * w, 0.06 * p.height]]),
             boxes([[0, 0, 0.5 * top]], [[w, w, top]])]
    z = np.linspace(0.2, 0.95, p.courses) * top
    parts.append(boxes(np.stack([0 * z, 0 * z, z], -1), (1.08 * w, 1.08 * w, 0.01 * p.height + 0.2)))
    zc = p.clock_at * p.height
    dirs = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=np.float64)
    faces = dirs * 0.5 * w + [0, 0, zc]
    parts.append(struts(faces, faces + 0.04 * w * dirs, 0.36 * w, sides=20))
    return parts


def _belfry(p: ClockTowerParams, w: float, z0: float) -> list[Part]:
    """Four corner piers and the slab over them."""
    h = p.belfry * p.height
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * 0.4 * w
    piers = boxes(np.column_stack([corners, np.full(4, z0 + 0.5 * h)]), (0.2 * w, 0.2 * w, h))
    slab = boxes([[0, 0, z0 + h + 0.02 * w]], [[1.06 * w, 1.06 * w, 0.04 * w]])
    return [piers, slab]


def _roof(p: ClockTowerParams, w: float, z0: float) -> list[Part]:
    """The spire, dome or battlements, and corner pinnacles."""
    h = _roof_height(p)
    if p.roof == "spire":
        parts = [pyramids([[0, 0, z0]], [0.45 * w], h)]
    elif p.roof == "dome":
        parts = [ellipsoids([[0, 0, z0]], [[0.45 * w, 0.45 * w, h]], m=16, k=8)]
    else:
        k = np.arange(8)
        xy = np.stack([np.where(k < 4, (k - 1.5) / 1.5, np.sign(k - 5.5)), np.where(k < 4, 1, (k - 5.5) / 1.5)], -1)
        xy = np.concatenate([xy, -xy]) * 0.47 * w
        parts = [boxes(np.column_stack([xy, np.full(len(xy), z0 + 0.5 * h)]), (0.1 * w, 0.1 * w, h))]
    if p.pinnacles:
        corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * 0.45 * w
        parts.append(pyramids(np.column_stack([corners, np.full(4, z0)]), [0.06 * w] * 4, 0.12 * p.height))
    return parts


def build(params: ClockTowerParams) -> trimesh.Trimesh:
    """Build the clock tower standing on z = 0, centred at x = y = 0."""
    w = params.width * params.height
    shaft_top = params.height - _roof_height(params) - params.belfry * params.height - 0.04 * w
    parts = _shaft(params, w, shaft_top) + _belfry(params, w, shaft_top)
    parts += _roof(params, w, shaft_top + params.belfry * params.height + 0.04 * w)
    return MeshBuilder().add(*parts).mesh()
