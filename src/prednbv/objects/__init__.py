"""Seeded procedural objects: the project's stand-in for ShapeNet.

Each class is a module with a frozen dataclass of parameters (every field documents its range), a
``sample_params(rng)`` drawing them, and a ``build(params)`` returning a ``trimesh.Trimesh`` in metres, Z up,
resting on z = 0 and centred at x = y = 0. The same seed gives the same mesh bit for bit.

>>> from prednbv import objects
>>> mesh = objects.generate("airplane", seed=0)
>>> mesh, params = objects.generate_with_params("tower", seed=3, size=40.0)
>>> fighter = objects.generate("airplane", seed=0, family="fighter")

The paper's five classes come first in :data:`CLASSES` (and are :data:`PAPER_CLASSES`). Most classes have
sub-families (:func:`families`), drawn by ``sample_params`` unless one is pinned; for the eight original classes
the family ``classic`` is what the class built before families existed, bit for bit (same seed, same mesh).
"""

from __future__ import annotations

import numbers
from types import ModuleType

import numpy as np
import trimesh

from prednbv.errors import InvalidSceneConfig
from prednbv.objects import (
    airplane,
    bridge,
    building,
    composite,
    crane,
    house,
    radar,
    rocket,
    storage_tank,
    tower,
    train,
    watercraft,
    wind_turbine,
)
from prednbv.objects._params import Params

_MODULES: dict[str, ModuleType] = {
    "airplane": airplane,
    "rocket": rocket,
    "tower": tower,
    "train": train,
    "watercraft": watercraft,
    "bridge": bridge,
    "building": building,
    "wind_turbine": wind_turbine,
    "crane": crane,
    "storage_tank": storage_tank,
    "radar": radar,
    "house": house,
    "composite": composite,
}

CLASSES: tuple[str, ...] = tuple(_MODULES)
"""Names of every object class: the paper's five first, then bridge, building, wind_turbine (the order of the
original eight is fixed: data taxonomy ids are indices into it), then crane, storage_tank, radar, house and
composite (random unions of primitives with a symmetry)."""

PAPER_CLASSES: tuple[str, ...] = CLASSES[:5]
"""The five classes of the paper: airplane, rocket, tower, train, watercraft."""

__all__ = ["CLASSES", "PAPER_CLASSES", "Params", "families", "generate", "generate_with_params", "module",
           "rescale"]


def module(name: str) -> ModuleType:
    """The generator module of class ``name`` (its ``sample_params`` and ``build``)."""
    if name not in _MODULES:
        raise InvalidSceneConfig(f"unknown object class {name!r}; known classes: {', '.join(CLASSES)}")
    return _MODULES[name]


def families(name: str) -> tuple[str, ...]:
    """The sub-families of class ``name`` (empty for a class without any)."""
    return tuple(getattr(module(name), "FAMILIES", ()))


def _check_family(name: str, family: str | None) -> None:
    """Raise InvalidSceneConfig unless ``family`` is None or one of the class's families."""
    if family is not None and family not in families(name):
        known = ", ".join(families(name)) or "none"
        raise InvalidSceneConfig(f"unknown family {family!r} of object class {name!r}; its families: {known}")


def _generator(seed: int | np.random.Generator) -> np.random.Generator:
    """A Generator from a non-negative integer seed, or the Generator itself."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InvalidSceneConfig(f"seed must be a non-negative integer or a numpy Generator, got {seed!r}")
    return np.random.default_rng(int(seed))


def _check_size(size: float) -> None:
    """Raise InvalidSceneConfig unless ``size`` is a positive, finite number."""
    if isinstance(size, bool) or not isinstance(size, numbers.Real) or not np.isfinite(size) or size <= 0:
        raise InvalidSceneConfig(f"size must be a positive, finite number of metres, got {size!r}")


def rescale(mesh: trimesh.Trimesh, size: float) -> trimesh.Trimesh:
    """Scale a grounded, centred mesh about the origin so its largest bounding-box side is ``size`` metres."""
    _check_size(size)
    factor = float(size) / float(np.max(mesh.extents))
    return trimesh.Trimesh(mesh.vertices * factor, mesh.faces, process=False)


def generate_with_params(name: str, seed: int | np.random.Generator, size: float | None = None,
                         family: str | None = None) -> tuple[trimesh.Trimesh, Params]:
    """Generate an object of class ``name`` and return it with the parameters it was built from.

    Parameters
    ----------
    name : str
        One of :data:`CLASSES`.
    seed : int or numpy.random.Generator
        A non-negative integer seed, or a Generator to draw from (it is advanced).
    size : float, optional
        Rescale so the largest bounding-box side is this many metres; default keep the class's realistic scale.
    family : str, optional
        One of :func:`families` of the class; default draw the family from ``seed`` too. Pinning a family
        leaves every other draw unchanged (``family='classic'`` gives the original classes' objects).

    Returns
    -------
    mesh : trimesh.Trimesh
        Metres, Z up, resting on z = 0, centred at x = y = 0 (closed parts, see each class's docstring).
    params : Params
        The class's parameter dataclass.

    Raises
    ------
    InvalidSceneConfig
        Unknown class or family (the message lists the known ones), a bad seed, or a non-positive size.
    """
    gen = module(name)
    _check_family(name, family)
    rng = _generator(seed)
    if size is not None:
        _check_size(size)
    params = gen.sample_params(rng) if family is None else gen.sample_params(rng, family=family)
    mesh = gen.build(params)
    return (mesh if size is None else rescale(mesh, size)), params


def generate(name: str, seed: int | np.random.Generator, size: float | None = None,
             family: str | None = None) -> trimesh.Trimesh:
    """Generate an object of class ``name``; see :func:`generate_with_params`."""
    return generate_with_params(name, seed, size, family)[0]
