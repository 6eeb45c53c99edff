"""Houses and small buildings, in four families:

- ``gable``: a one- or two-storey house under a gable roof with overhangs, a chimney, an optional porch;
- ``hip``: the same under a hipped roof (a gable whose ends slope too);
- ``l_shape``: two gabled wings at right angles, the side wing lower, an attached garage;
- ``barn``: a long barn under a steep roof, a silo beside it on some farms.

6-30 m across. Long side along x. The mesh is closed parts (each part watertight and wound outward).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, ellipsoids, gables, loft, struts
from prednbv.objects._params import param

FAMILIES = ("gable", "hip", "l_shape", "barn")
"""Sub-families, equally likely."""


@dataclasses.dataclass(frozen=True)
class HouseParams(_params.Params):
    """Parameters of a house. Lengths in metres, ratios unitless."""

    family: str = param("gable", choices=FAMILIES)
    """'gable', 'hip', 'l_shape' or 'barn'."""
    length: float = param(12.0, 7.0, 20.0)
    """Footprint along x, metres (a barn's is 1.5x), in [7, 20]."""
    depth: float = param(0.65, 0.45, 0.85)
    """Footprint along y over the length, in [0.45, 0.85]."""
    storeys: int = param(2, 1, 2)
    """Storeys of 2.8 m (a barn: one 5 m storey), in [1, 2]."""
    pitch: float = param(0.4, 0.2, 0.6)
    """Roof rise over the roof's span, in [0.2, 0.6] (barns x 1.3)."""
    chimney: bool = param(True, choices=(True, False))
    """A chimney through the roof."""
    porch: bool = param(False, choices=(True, False))
    """A porch (gable, hip) or a garage (l_shape) or a silo (barn)."""
    wing: float = param(0.6, 0.4, 0.8)
    """L-shape: side wing length over the length; also where the chimney sits along x, in [0.4, 0.8]."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> HouseParams:
    """Draw house parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _params.sample(HouseParams, rng, **({} if family is None else {"family": family}))


def _hip(centre, length: float, width: float, rise: float) -> Part:
    """A hipped roof on a ``length`` x ``width`` base at ``centre`` (3,): a ridge shorter than the length."""
    c = np.asarray(centre, dtype=np.float64)
    ridge = max(length - width, 0.05 * length)
    base = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * [0.5 * length, 0.5 * width, 0]
    top = np.array([[-0.5 * ridge, -0.01, rise], [0.5 * ridge, -0.01, rise], [0.5 * ridge, 0.01, rise],
                    [-0.5 * ridge, 0.01, rise]])
    return loft(np.stack([base, top]) + c)


def _roof(kind: str, centre, length: float, width: float, rise: float) -> Part:
    """A gable or hipped roof with 0.4 m overhangs."""
    if kind == "hip":
        return _hip(centre, length + 0.8, width + 0.8, rise)
    return gables([centre], [[length + 0.8, width + 0.8]], rise)


def _main(p: HouseParams, length: float, width: float, wall: float, pitch: float) -> list[Part]:
    """The main block, its roof and chimney."""
    kind = "hip" if p.family == "hip" else "gable"
    parts = [boxes([[0, 0, 0.5 * wall]], [[length, width, wall]]),
             _roof(kind, [0, 0, wall], length, width, pitch * width)]
    if p.chimney:
        x = (p.wing - 0.6) * length
        parts.append(boxes([[x, 0.2 * width, wall + 0.5 * pitch * width + 0.5]], [[0.7, 0.7, pitch * width + 1.5]]))
    return parts


def _extra(p: HouseParams, length: float, width: float, wall: float, pitch: float) -> list[Part]:
    """Porch, side wing and garage, or silo."""
    parts = []
    if p.family == "l_shape":
        wl, ww = p.wing * length, 0.8 * width
        x = 0.5 * length - 0.5 * ww
        y = 0.5 * width + 0.5 * wl - 0.5
        w2 = wall * (0.75 if p.storeys == 2 else 1.0)
        parts.append(boxes([[x, y, 0.5 * w2]], [[ww, wl, w2]]))
        roof = gables([[0, 0, 0]], [[wl + 0.8, ww + 0.8]], pitch * ww)
        parts.append(roof._replace(vertices=roof.vertices[:, [1, 0, 2]] + [x, y, w2], faces=roof.faces[:, ::-1]))
        if p.porch:
            parts.append(boxes([[-0.5 * length - 3.0, 0, 1.4]], [[6.0, 0.8 * width, 2.8]]))
    elif p.family == "barn" and p.porch:
        r = 0.18 * width + 1.5
        centre = np.array([[0.5 * length + r + 2.0, 0.2 * width, 0.0]])
        parts.append(struts(centre, centre + [0, 0, 2.2 * wall], r, sides=20))
        parts.append(ellipsoids(centre + [0, 0, 2.2 * wall], [[r, r, 0.8 * r]], m=20, k=6))
    elif p.porch:
        parts.append(boxes([[0, -0.5 * width - 1.2, 0.15]], [[0.4 * length, 2.4, 0.3]]))
        parts.append(boxes([[0, -0.5 * width - 1.2, 2.7]], [[0.4 * length, 2.6, 0.2]]))
        posts = np.array([[-0.19, -1], [0.19, -1]]) * [length, 1] + [0, -0.5 * width - 1.3]
        parts.append(struts(np.column_stack([posts, np.full(2, 0.3)]), np.column_stack([posts, np.full(2, 2.6)]),
                            0.1, sides=6))
    return parts


def build(params: HouseParams) -> trimesh.Trimesh:
    """Build the house standing on z = 0, centred at x = y = 0."""
    barn = params.family == "barn"
    length = params.length * (1.5 if barn else 1.0)
    width = params.depth * length
    wall = 5.0 if barn else 2.8 * params.storeys + 0.3
    pitch = params.pitch * (1.3 if barn else 1.0)
    parts = _main(params, length, width, wall, pitch) + _extra(params, length, width, wall, pitch)
    return MeshBuilder().add(*parts).mesh()
