"""Compositional random shapes: unions of random primitives (boxes, cylinders, ellipsoids, cones, capsules,
wedges, pyramids), each centred on the surface of one placed before it, copied by a mirror or rotational
symmetry -- shape priors (parts, symmetry, support) rather than templates. 3-60 m across.

Built in a unit frame from ``detail_seed`` and scaled so the largest bounding-box side is ``size``. The first
primitive (the core) sits on the symmetry axis and is itself symmetric; every other is copied by the symmetry.
The mesh is closed parts (each part watertight and wound outward), not a single solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import (
    MeshBuilder,
    Part,
    boxes,
    capsules,
    ellipsoids,
    gables,
    grounded,
    pyramids,
    rotation,
    rotation_z,
    struts,
    transform,
    translation,
)
from prednbv.objects._params import param

FAMILIES = ("none", "mirror", "mirror2", "rot3", "rot4", "rot6")
"""Symmetries: none, a mirror plane (y = 0), two mirror planes (x = 0, y = 0), or 3-, 4- or 6-fold about z."""
KINDS = ("box", "cylinder", "ellipsoid", "cone", "capsule", "wedge", "pyramid")
"""Primitive kinds."""
_WEIGHTS = {"mixed": np.ones(7), "boxy": np.array([4.0, 1, 0.3, 0.3, 0.3, 2, 1]),
            "round": np.array([0.3, 3.0, 3, 1.5, 3, 0.3, 0.3])}


@dataclasses.dataclass(frozen=True)
class CompositeParams(_params.Params):
    """Parameters of a composite shape. Lengths in metres."""

    family: str = param("mirror", choices=FAMILIES)
    """Symmetry: 'none', 'mirror', 'mirror2', 'rot3', 'rot4' or 'rot6'."""
    size: float = param(20.0, 3.0, 60.0)
    """Largest bounding-box side, metres, in [3, 60]."""
    primitives: int = param(5, 2, 9)
    """Primitives before the symmetry copies them, in [2, 9]."""
    style: str = param("mixed", choices=("mixed", "boxy", "round"))
    """Which primitives are likely: 'mixed' (all alike), 'boxy' or 'round'."""
    aligned: bool = param(True, choices=(True, False))
    """Primitives axis-aligned (turned about z only) rather than in random orientations."""
    shrink: float = param(0.8, 0.6, 1.0)
    """Each primitive's scale over the one before, in [0.6, 1.0]."""
    detail_seed: int = param(0, 0, 2**31 - 1)
    """Seed of the primitives' kinds, sizes, placements and orientations, in [0, 2**31 - 1]."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> CompositeParams:
    """Draw composite-shape parameters uniformly from their ranges; ``family`` pins the symmetry."""
    return _params.sample(CompositeParams, rng, **({} if family is None else {"family": family}))


def primitive(kind: str, dims: np.ndarray) -> Part:
    """A primitive centred at the origin with half-sizes ``dims`` (3,) along x, y, z (its axis along z)."""
    a, b, c = dims
    if kind == "box":
        return boxes([[0, 0, 0]], [2 * dims])
    if kind == "cylinder":
        return struts([[0, 0, -c]], [[0, 0, c]], 0.5 * (a + b), sides=24)
    if kind == "ellipsoid":
        return ellipsoids([[0, 0, 0]], [dims], m=24, k=10)
    if kind == "cone":
        return struts([[0, 0, -c]], [[0, 0, c]], 0.5 * (a + b), 0.0, sides=24)
    if kind == "capsule":
        r = 0.5 * (a + b)
        return capsules([[0, 0, -max(c - r, 0.05 * c)]], [[0, 0, max(c - r, 0.05 * c)]], r, m=24, k=4)
    if kind == "wedge":
        return gables([[0, 0, -c]], [[2 * a, 2 * b]], 2 * c)
    return pyramids([[0, 0, -c]], [[a, b]], 2 * c)


def _orientation(rng: np.random.Generator, aligned: bool) -> np.ndarray:
    """(4, 4) rotation: a yaw (and for aligned primitives an axis along x, y or z), or uniformly random."""
    if not aligned:
        q = rng.normal(size=4)
        axis = q[1:] if np.linalg.norm(q[1:]) > 1e-9 else np.array([0.0, 0.0, 1.0])
        return rotation(axis, 2.0 * np.arccos(np.clip(abs(q[0]) / np.linalg.norm(q), -1.0, 1.0)))
    tilt = [np.eye(4), rotation([1.0, 0, 0], 0.5 * np.pi), rotation([0, 1.0, 0], 0.5 * np.pi)][int(rng.integers(3))]
    return rotation_z(float(rng.choice([0.0, 0.5 * np.pi, rng.uniform(0, np.pi)]))) @ tilt


def _copies(p: CompositeParams) -> list[np.ndarray]:
    """The symmetry's transforms, identity first."""
    if p.family == "none":
        return [np.eye(4)]
    if p.family.startswith("rot"):
        n = int(p.family[3:])
        return [rotation_z(2 * np.pi * k / n) for k in range(n)]
    flips = [np.eye(4), np.diag([1.0, -1.0, 1.0, 1.0])]
    if p.family == "mirror2":
        flips += [np.diag([-1.0, 1.0, 1.0, 1.0]), np.diag([-1.0, -1.0, 1.0, 1.0])]
    return flips


def _core(p: CompositeParams, kind: str, dims: np.ndarray) -> tuple[str, np.ndarray]:
    """The core's kind and half-sizes made symmetric under a rotational symmetry (round section, or a square one
    for 4-fold symmetry)."""
    if not p.family.startswith("rot"):
        return kind, dims
    dims = np.array([dims[0], dims[0], dims[2]])
    square = {"box": "box", "pyramid": "pyramid", "wedge": "box"}
    if kind in square:
        kind = square[kind] if p.family == "rot4" else "cylinder"
    return kind, dims


def _placed(p: CompositeParams, rng: np.random.Generator) -> list[Part]:
    """The primitives in the unit frame: the core at the origin, every other centred on (or just inside) the
    surface of one placed before it, so that the union is connected."""
    weights = _WEIGHTS[p.style] / _WEIGHTS[p.style].sum()
    parts, centres = [], []
    for i in range(p.primitives):
        kind = KINDS[int(rng.choice(len(KINDS), p=weights))]
        dims = rng.uniform(0.08, 0.5, 3) * p.shrink**i
        if i == 0:
            kind, dims = _core(p, kind, dims)
            centre = np.zeros(3)
            lying = rng.random() < 0.5 and p.family in ("none", "mirror")  # a lying core would break other symmetries
            pose = rotation([0, 1.0, 0], 0.5 * np.pi) if lying else np.eye(4)
        else:
            j = int(rng.integers(i))
            anchor = parts[j].vertices[int(rng.integers(len(parts[j].vertices)))]
            centre = anchor + rng.uniform(0.0, 0.3) * (centres[j] - anchor)
            pose = translation(centre) @ _orientation(rng, p.aligned)
        centres.append(centre)
        parts.append(transform(primitive(kind, dims), pose))
    return parts


def build(params: CompositeParams) -> trimesh.Trimesh:
    """Build the shape resting on z = 0, centred at x = y = 0, its largest side ``size`` metres."""
    rng = np.random.default_rng(params.detail_seed)
    core, *rest = _placed(params, rng)
    copies = [core]
    for m in _copies(params):
        copies += [transform(part, m) for part in rest]  # transform keeps a reflection's winding outward
    v, f = MeshBuilder().add(*copies).arrays()
    lo, hi = v.min(axis=0), v.max(axis=0)
    return grounded(v * (params.size / float(np.max(hi - lo))), f)

