"""Cranes, in three families:

- ``tower``: a hammerhead tower crane -- a square lattice mast on a ballast base, a slewing cab, a horizontal
  lattice jib with a trolley and hook block, a counter-jib with counterweight blocks, and a cat-head with tie
  bars to both jibs; 30-90 m tall;
- ``gantry``: a ship-to-shore container crane -- a portal frame on four legs, a long boom reaching over the
  water side, a machinery house, an A-frame with stays, a spreader hanging below; 40-90 m tall;
- ``crawler``: a lattice-boom crawler crane -- two crawler tracks, an upper works house with a counterweight, a
  luffed lattice boom with a hook hanging from its tip; 30-110 m tall.

Jibs and booms along +x. The mesh is closed parts (each part watertight and wound outward), not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, lattice, struts
from prednbv.objects._params import param

FAMILIES = ("tower", "gantry", "crawler")
"""Sub-families, equally likely."""


@dataclasses.dataclass(frozen=True)
class CraneParams(_params.Params):
    """Parameters of a crane. Lengths in metres, ratios unitless, angles in degrees."""

    family: str = param("tower", choices=FAMILIES)
    """'tower', 'gantry' or 'crawler'."""
    height: float = param(50.0, 30.0, 80.0)
    """Tower: hook height under the jib; gantry: boom height; crawler: boom length x 0.9, metres, in [30, 80]."""
    reach: float = param(1.0, 0.7, 1.3)
    """Jib or boom reach over the height (gantry: outreach beyond the legs), in [0.7, 1.3]."""
    mast: float = param(0.04, 0.03, 0.05)
    """Tower: mast width over height; crawler: boom width over length, in [0.03, 0.05]."""
    counter: float = param(0.3, 0.22, 0.4)
    """Counter-jib length over jib length (tower), or backreach over outreach (gantry), in [0.22, 0.4]."""
    luff: float = param(65.0, 45.0, 80.0)
    """Crawler: boom elevation, degrees, in [45, 80]."""
    slew: float = param(0.0, 0.0, 360.0)
    """Tower and crawler: slewing angle of the upper works about z, degrees, in [0, 360]."""
    hook: float = param(0.5, 0.1, 0.9)
    """Trolley position along the jib, or hook drop under the boom tip, as a fraction, in [0.1, 0.9]."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> CraneParams:
    """Draw crane parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _params.sample(CraneParams, rng, **({} if family is None else {"family": family}))


def _slewed(part: Part, angle: float) -> Part:
    """``part`` turned about the z axis by ``angle`` degrees."""
    from prednbv.objects._mesh import rotation_z, transform

    return transform(part, rotation_z(np.radians(angle)))


def _tower(p: CraneParams) -> list[Part]:
    """Hammerhead tower crane."""
    w = p.mast * p.height
    h = p.height
    jib, counter = p.reach * h, p.counter * p.reach * h
    chord = 0.012 * h + 0.05
    parts = [boxes([[0, 0, 0.6]], [[4.0 * w, 4.0 * w, 1.2]]),
             lattice([0, 0, 1.2], [0, 0, h], 0.7 * w, None, max(int(h / (1.3 * w)), 4), 4, chord,
                     phase=np.pi / 4)]
    upper = [boxes([[0, 0, h + 0.8]], [[1.6 * w, 1.6 * w, 1.6]]),
             boxes([[0.9 * w, -0.9 * w, h + 2.2]], [[2.2, 2.0, 2.4]]),
             lattice([0, 0, h + 2.0], [jib, 0, h + 2.0], 0.6 * w, 0.4 * w, max(int(jib / (1.5 * w)), 4), 3, chord,
                     up=(0, 0, 1), phase=np.pi / 2),
             lattice([0, 0, h + 2.0], [-counter, 0, h + 2.0], 0.5 * w, None, max(int(counter / (1.5 * w)), 2), 4,
                     chord, phase=np.pi / 4),
             boxes([[-0.85 * counter, 0, h + 0.8]], [[0.2 * counter, 1.2 * w, 2.4]]),
             struts([[0, 0, h + 1.6]], [[0, 0, h + 2.0 + 0.12 * jib]], 0.35 * w, 0.2 * w, sides=4, phase=np.pi / 4)]
    top = np.array([0, 0, h + 2.0 + 0.12 * jib])
    upper.append(struts(np.stack([top, top]), np.array([[0.7 * jib, 0, h + 2.6], [-0.9 * counter, 0, h + 2.4]]),
                        0.08, sides=4))
    x = 0.1 * jib + p.hook * 0.85 * jib
    upper.append(boxes([[x, 0, h + 1.3]], [[2.0, 1.0, 0.8]]))
    upper.append(struts([[x, 0, h + 0.9]], [[x, 0, 0.35 * h]], 0.04, sides=4))
    upper.append(boxes([[x, 0, 0.35 * h - 0.6]], [[1.0, 0.8, 1.2]]))
    return parts + [_slewed(u, p.slew) for u in upper]


def _gantry(p: CraneParams) -> list[Part]:
    """Ship-to-shore container crane: portal legs up to the boom girders, boom, machinery house, A-frame, trolley
    and spreader."""
    h = p.height
    gauge, span = 0.35 * h, 0.32 * h
    outreach, back = p.reach * h, p.counter * p.reach * h
    legs = np.array([[gauge / 2, span / 2], [-gauge / 2, span / 2], [gauge / 2, -span / 2], [-gauge / 2, -span / 2]])
    feet = np.column_stack([legs, np.zeros(4)])
    parts = [boxes(feet + [0, 0, 0.6], (3.0, 2.0, 1.2)),
             struts(feet + [0, 0, 1.2], feet + [0, 0, h - 1.0], 0.011 * h + 0.4, sides=4, phase=np.pi / 4),
             boxes([[0, span / 2, 0.75 * h], [0, -span / 2, 0.75 * h]], (gauge + 3.0, 1.6, 1.6)),
             boxes([[0, 0, 0.3 * h], [0, 0, 0.55 * h]], (1.2, span, 1.2))]
    for y in (span / 2, -span / 2):
        parts.append(boxes([[0.5 * (outreach - back), y, h]], [[outreach + back + gauge, 1.4, 2.2]]))
    parts.append(boxes([[-gauge / 2 - 0.5 * back, 0, h + 3.0]], [[0.6 * back, 0.7 * span, 5.0]]))
    apex = np.array([[-gauge / 2, span / 2, 1.35 * h], [-gauge / 2, -span / 2, 1.35 * h]])
    parts.append(struts(apex, apex * [1, 1, 0] + [0, 0, 0.75 * h], 0.6, sides=4))
    stays = np.array([[outreach * 0.6, span / 2, h], [outreach * 0.6, -span / 2, h], [-gauge / 2 - back, span / 2, h],
                      [-gauge / 2 - back, -span / 2, h]])
    parts.append(struts(np.concatenate([apex, apex]), stays, 0.2, sides=4))
    x = gauge / 2 + p.hook * outreach
    parts.append(boxes([[x, 0, h - 1.6]], [[4.0, span, 1.4]]))
    parts.append(struts(np.array([[x - 1.0, -3.0, h - 2.3], [x + 1.0, 3.0, h - 2.3]]),
                        np.array([[x - 1.0, -3.0, 0.45 * h + 0.6], [x + 1.0, 3.0, 0.45 * h + 0.6]]), 0.12, sides=4))
    parts.append(boxes([[x, 0, 0.45 * h]], [[2.4, 12.2, 1.2]]))
    return parts


def _crawler(p: CraneParams) -> list[Part]:
    """Lattice-boom crawler crane."""
    length = p.height / 0.9
    size = 3.0 + 0.05 * length
    tracks = boxes([[0, 1.1 * size, 0.5 * size * 0.35], [0, -1.1 * size, 0.5 * size * 0.35]],
                   (2.6 * size, 0.8 * size, 0.35 * size))
    base = boxes([[0, 0, 0.45 * size]], [[1.4 * size, 1.6 * size, 0.35 * size]])
    house = boxes([[-0.3 * size, 0, 0.95 * size]], [[2.2 * size, 1.5 * size, 0.7 * size]])
    weight = boxes([[-1.5 * size, 0, 0.9 * size]], [[0.5 * size, 1.5 * size, 0.9 * size]])
    cab = boxes([[0.9 * size, 0.95 * size, 0.9 * size]], [[0.9 * size, 0.5 * size, 0.8 * size]])
    el = np.radians(p.luff)
    foot = np.array([0.6 * size, 0, 1.2 * size])
    tip = foot + length * np.array([np.cos(el), 0, np.sin(el)])
    w = p.mast * length
    boom = lattice(foot, tip, w, 0.5 * w, max(int(length / (2.0 * w)), 6), 4, 0.006 * length + 0.06,
                   up=(0, 0, 1), phase=np.pi / 4)
    mast_top = np.array([-0.8 * size, 0, 1.2 * size + 0.25 * length])
    pendant = struts(np.stack([mast_top, mast_top]), np.stack([tip, np.array([-1.5 * size, 0, 1.3 * size])]), 0.08,
                     sides=4)
    a_frame = struts([[-0.5 * size, 0, 1.3 * size]], [mast_top], 0.4 * w, sides=4)
    drop = p.hook * (tip[2] - 2.0)
    hook = [struts([tip], [tip - [0, 0, drop]], 0.05, sides=4), boxes([tip - [0, 0, drop + 0.6]], [[0.9, 0.7, 1.2]])]
    upper = [house, weight, cab, boom, pendant, a_frame, *hook]
    return [tracks, base] + [_slewed(u, p.slew) for u in upper]


def build(params: CraneParams) -> trimesh.Trimesh:
    """Build the crane standing on z = 0, centred at x = y = 0."""
    parts = {"tower": _tower, "gantry": _gantry, "crawler": _crawler}[params.family](params)
    return MeshBuilder().add(*parts).mesh()
