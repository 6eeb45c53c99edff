"""Grain silos and elevators: a row or a double row of concrete or steel bins with conical or domed roofs, a
taller headhouse at one end, and a conveyor gallery along the roofs; 12-50 m tall.

Rows along x. Closed parts, not a single solid; standing on z = 0.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, ellipsoids, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class SiloParams(_params.Params):
    """Parameters of a silo group. Lengths in metres, ratios unitless."""

    bins: int = param(3, 1, 6)
    """Bins per row, in [1, 6]."""
    rows: int = param(1, choices=(1, 1, 2))
    """Rows of bins, 1 or 2."""
    diameter: float = param(8.0, 4.0, 12.0)
    """Bin diameter, metres, in [4, 12]."""
    height: float = param(3.0, 2.0, 4.5)
    """Bin wall height over the diameter, in [2.0, 4.5] (capped at 40 m)."""
    roof: str = param("cone", choices=("cone", "dome", "flat"))
    """Bin roofs: 'cone', 'dome' or 'flat'."""
    headhouse: bool = param(True, choices=(True, True, False))
    """A headhouse (elevator tower) at the +x end with a conveyor gallery over the bins."""
    headhouse_height: float = param(1.25, 1.1, 1.5)
    """Headhouse height over the bins' wall height, in [1.1, 1.5]."""


PARAMS = SiloParams


def sample_params(rng: np.random.Generator) -> SiloParams:
    """Draw silo parameters uniformly from their ranges."""
    return _params.sample(SiloParams, rng)


def _bins(p: SiloParams, h: float) -> tuple[list[Part], np.ndarray]:
    """The bins and their roofs; returns the parts and the bin centres (N, 3) at z = 0."""
    r = 0.5 * p.diameter
    x = (np.arange(p.bins) - 0.5 * (p.bins - 1)) * 1.02 * p.diameter
    y = (np.arange(p.rows) - 0.5 * (p.rows - 1)) * 1.02 * p.diameter
    xx, yy = np.meshgrid(x, y, indexing="ij")
    centres = np.stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)], -1)
    parts = [struts(centres, centres + [0, 0, h], r, sides=20)]
    if p.roof == "cone":
        parts.append(struts(centres + [0, 0, h], centres + [0, 0, h + 0.6 * r], 1.02 * r, 0.0, sides=20))
    elif p.roof == "dome":
        parts.append(ellipsoids(centres + [0, 0, h], np.tile([1.0 * r, 1.0 * r, 0.5 * r], (len(centres), 1)),
                                m=20, k=8))
    else:
        parts.append(struts(centres + [0, 0, h], centres + [0, 0, h + 0.3], 1.02 * r, sides=20))
    return parts, centres


def _headhouse(p: SiloParams, h: float, centres: np.ndarray) -> list[Part]:
    """The headhouse beside the last bin, its top storey and the gallery to the first bin."""
    width = max(0.8 * p.diameter, 4.0)
    hh = p.headhouse_height * h
    x = centres[:, 0].max() + 0.5 * p.diameter + 0.5 * width
    parts = [boxes([[x, 0, 0.5 * hh]], [[width, 0.8 * width * p.rows, hh]]),
             boxes([[x, 0, hh + 1.5]], [[0.7 * width, 0.5 * width, 3.0]])]
    x0 = centres[:, 0].min()
    top = h + (0.6 if p.roof == "cone" else 0.5 if p.roof == "dome" else 0.05) * 0.5 * p.diameter
    parts.append(boxes([[0.5 * (x0 + x), 0, top + 1.2]], [[x - x0, 2.2, 2.4]]))
    return parts


def build(params: SiloParams) -> trimesh.Trimesh:
    """Build the silos standing on z = 0, centred at x = y = 0."""
    h = min(params.height * params.diameter, 40.0)
    parts, centres = _bins(params, h)
    if params.headhouse:
        parts += _headhouse(params, h, centres)
    return MeshBuilder().add(*parts).mesh()
