"""Buildings: 1-4 stacked blocks with setbacks (a podium and towers), floor slabs projecting from the facades,
a parapet, and a roof: flat with rooftop plant (HVAC boxes, a water tank), a spire, or a gable roof on low ones.

The mesh is closed parts (each part watertight and wound outward), not a single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, loft, struts
from prednbv.objects._params import param


@dataclasses.dataclass(frozen=True)
class BuildingParams(_params.Params):
    """Parameters of a building. Lengths in metres, ratios unitless."""

    width: float = param(30.0, 12.0, 60.0)
    """Footprint side along x, metres, in [12, 60]."""
    aspect: float = param(0.7, 0.4, 1.0)
    """Footprint side along y over the side along x, in [0.4, 1.0]."""
    height: float = param(40.0, 10.0, 120.0)
    """Height of the blocks (roof features excluded), metres, in [10, 120]."""
    tiers: int = param(2, 1, 4)
    """Stacked blocks, in [1, 4]."""
    setback: float = param(0.2, 0.08, 0.3)
    """Each block's footprint shrinks by this fraction per side, in [0.08, 0.3]."""
    offset: float = param(0.0, -1.0, 1.0)
    """Where upper blocks sit across x within the one below (-1: flush left, 1: flush right), in [-1, 1]."""
    storey: float = param(3.6, 3.0, 4.5)
    """Storey height (floor slab spacing), metres, in [3.0, 4.5]."""
    roof: str = param("flat", choices=("flat", "flat", "spire", "gable"))
    """Roof: 'flat' (with plant), 'spire', or 'gable' (used only when the building is under 20 m)."""
    plant: int = param(3, 0, 6)
    """Rooftop HVAC boxes on a flat roof, in [0, 6]."""
    water_tank: bool = param(False, choices=(True, False))
    """A cylindrical water tank on a flat roof."""


def sample_params(rng: np.random.Generator) -> BuildingParams:
    """Draw building parameters uniformly from their ranges (fewer tiers on low buildings)."""
    p = _params.sample(BuildingParams, rng)
    return dataclasses.replace(p, tiers=min(p.tiers, 1 + int(p.height // 20)))


def _blocks(p: BuildingParams) -> tuple[np.ndarray, np.ndarray]:
    """Centres and extents of the stacked blocks. Returns two (tiers, 3)."""
    k = np.arange(p.tiers)
    share = np.array([1.0, 0.6, 0.4, 0.3])[: p.tiers]
    heights = p.height * share / share.sum() if p.tiers > 1 else np.array([p.height])
    shrink = (1.0 - 2 * p.setback) ** k
    sx, sy = p.width * shrink, p.width * p.aspect * shrink
    cx = p.offset * 0.5 * (p.width - sx)
    z0 = np.concatenate([[0.0], np.cumsum(heights)[:-1]])
    return np.stack([cx, 0 * cx, z0 + 0.5 * heights], -1), np.stack([sx, sy, heights], -1)


def _slabs(centres: np.ndarray, extents: np.ndarray, storey: float) -> Part:
    """Thin floor slabs projecting 0.3 m from each block's facades every storey."""
    z0, z1 = centres[:, 2] - 0.5 * extents[:, 2], centres[:, 2] + 0.5 * extents[:, 2]
    counts = np.maximum(((z1 - z0) // storey).astype(int) - 1, 0)
    block = np.repeat(np.arange(len(centres)), counts)
    level = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts) + 1
    c = centres[block].copy()
    c[:, 2] = z0[block] + level * storey
    e = extents[block] + [0.6, 0.6, 0.0]
    e[:, 2] = 0.3
    return boxes(c, e)


def _roof(p: BuildingParams, centre: np.ndarray, extent: np.ndarray) -> list[Part]:
    """Roof features on the top block: parapet, plant and tank, a spire, or a gable."""
    top = centre[2] + 0.5 * extent[2]
    if p.roof == "gable" and p.height < 20.0:
        hx, hy = 0.5 * extent[0] + 0.5, 0.5 * extent[1] + 0.5
        tri = np.array([[0, -hy, top], [0, hy, top], [0, 0, top + 0.6 * hy]])
        rings = np.stack([tri + [centre[0] - hx, 0, 0], tri + [centre[0] + hx, 0, 0]])
        return [loft(rings)]
    sx, sy = extent[0], extent[1]
    rim = np.array([[0, 0.5 * sy - 0.2, 0], [0, -0.5 * sy + 0.2, 0], [0.5 * sx - 0.2, 0, 0], [-0.5 * sx + 0.2, 0, 0]])
    rim_ext = np.array([[sx, 0.4, 1.1], [sx, 0.4, 1.1], [0.4, sy, 1.1], [0.4, sy, 1.1]])
    parts = [boxes(centre * [1, 1, 0] + rim + [0, 0, top + 0.55], rim_ext)]
    if p.roof == "spire":
        base = centre * [1, 1, 0] + [0, 0, top]
        parts.append(struts(base, base + [0, 0, 0.25 * p.height + 5.0], 0.08 * min(sx, sy), 0.0, sides=8))
        return parts
    if p.plant:
        k = np.arange(p.plant)
        grid = np.stack([((k % 3) - 1) * 0.25 * sx, ((k // 3) - 0.5) * 0.3 * sy, np.full(p.plant, top + 1.0)], -1)
        parts.append(boxes(grid + centre * [1, 1, 0], (0.12 * sx + 1.0, 0.12 * sy + 1.0, 2.0)))
    if p.water_tank:
        base = centre * [1, 1, 0] + [0.3 * sx, 0.3 * sy, top]
        parts.append(struts(base, base + [0, 0, 4.0], 1.8, sides=16))
    return parts


def build(params: BuildingParams) -> trimesh.Trimesh:
    """Build the building mesh standing on z = 0, centred at x = y = 0."""
    centres, extents = _blocks(params)
    builder = MeshBuilder().add(boxes(centres, extents), _slabs(centres, extents, params.storey))
    return builder.add(*_roof(params, centres[-1], extents[-1])).mesh()
