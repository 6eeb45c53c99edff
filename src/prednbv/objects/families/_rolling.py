"""Parts shared by the train families: wheelsets on standard gauge, bogies, couplers, car bodies.

Train frame: along x, the leading end at +x, rails at z = 0 (wheels stand on them), before grounding.
"""

from __future__ import annotations

import numpy as np

from prednbv.objects._mesh import Part, boxes, sections, struts

GAUGE = 1.435
"""Standard gauge between the rails, metres."""


def wheelsets(axle_x: np.ndarray, radius: float) -> Part:
    """Pairs of wheels (14-sided discs 0.14 m wide) on axles at ``axle_x`` (N,), standing on z = 0."""
    x = np.asarray(axle_x, dtype=np.float64)
    y = 0.5 * GAUGE - 0.07
    left = np.stack([x, np.full_like(x, y), np.full_like(x, radius)], -1)
    starts = np.concatenate([left, left * [1, -1, 1]])
    return struts(starts, starts + np.concatenate([np.tile([0, 0.14, 0], (len(x), 1)),
                                                   np.tile([0, -0.14, 0], (len(x), 1))]), radius, sides=14)


def bogies(centre_x: np.ndarray, axles: int, radius: float) -> list[Part]:
    """Bogies of ``axles`` axles centred at ``centre_x`` (B,): side frames and wheelsets."""
    c = np.asarray(centre_x, dtype=np.float64)
    pitch = 2.2 * radius + 0.4
    offsets = (np.arange(axles) - 0.5 * (axles - 1)) * pitch
    frame_len = (axles - 1) * pitch + 2.0 * radius + 0.4
    frames = boxes(np.stack([c, 0 * c, np.full_like(c, radius + 0.15)], -1), (frame_len, 2.0, 0.5))
    return [frames, wheelsets((c[:, None] + offsets[None]).ravel(), radius)]


def couplers(x: np.ndarray, z: float, gap: float) -> Part:
    """Coupler bars across the gaps centred at ``x`` (K,), ``gap`` metres wide, at height ``z``."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    return boxes(np.stack([x, 0 * x, np.full_like(x, z)], -1), (gap + 0.8, 0.3, 0.3))


def body(x0: float, length: float, half_width: float, floor: float, height: float, power: float = 6.0,
         m: int = 20) -> Part:
    """A car body loft from ``x0`` to ``x0 + length``: rounded-box section, slightly narrowed ends."""
    x = x0 + np.array([0.0, 0.25, length - 0.25, length])
    hw = half_width * np.array([0.94, 1.0, 1.0, 0.94])
    return sections("x", x, hw, 0.5 * height, 0.0, floor + 0.5 * height, m=m, power=power)
