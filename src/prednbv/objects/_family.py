"""Sub-families of a class: a ``family`` field chooses one, and a family's own parameters ride in ``variant``.

A class module keeps its original fields (they describe its ``classic`` family, which builds exactly what the class
built before families existed) and appends ``family`` and ``variant``. Every family other than ``classic`` is a
module of :mod:`prednbv.objects.families` with its own ``PARAMS`` dataclass, ``sample_params(rng)`` and
``build(params)``. Sampling draws the classic fields first, then the family, then the family's parameters, so
``family='classic'`` reproduces the pre-family objects bit for bit.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import ModuleType

import numpy as np
import trimesh

from prednbv.errors import InvalidSceneConfig
from prednbv.objects._params import Params

Families = Mapping[str, ModuleType | None]


def fixed(family: str | None) -> dict:
    """Keyword arguments of :func:`prednbv.objects._params.sample` that pin the family (none when ``None``)."""
    return {} if family is None else {"family": family}


def attach(params: Params, families: Families, rng: np.random.Generator) -> Params:
    """``params`` with its family's own parameters drawn from ``rng`` (unchanged for ``classic``)."""
    module = families[params.family]
    if module is None or params.variant is not None:
        return params
    return dataclasses.replace(params, variant=module.sample_params(rng))


def build_variant(params: Params, families: Families) -> trimesh.Trimesh:
    """Build a non-classic family's mesh from ``params.variant`` (the family's defaults when it is None)."""
    module = families[params.family]
    variant = module.PARAMS() if params.variant is None else params.variant
    if not isinstance(variant, module.PARAMS):
        raise InvalidSceneConfig(f"family {params.family!r} needs variant parameters of type "
                                 f"{module.PARAMS.__name__}, got {type(variant).__name__}")
    return module.build(variant)
