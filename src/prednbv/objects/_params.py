"""Parameter fields with their sampling ranges, one source for documentation, sampling and validation.

A generator's parameters are a frozen dataclass whose fields are made with :func:`param` (a float or int range, or a
tuple of choices). :func:`sample` draws every field from its range in declaration order (so one seed gives one
object), and :class:`Params` checks in its constructor that hand-made values lie in the documented ranges.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from prednbv.errors import InvalidSceneConfig, check_choice


def param(default: Any, lo: float | None = None, hi: float | None = None, choices: tuple | None = None):
    """A dataclass field sampled uniformly from ``[lo, hi]`` (ints inclusive) or from ``choices`` (repeats weight)."""
    meta = {"choices": tuple(choices)} if choices is not None else {"range": (lo, hi)}
    return dataclasses.field(default=default, metadata=meta)


@dataclasses.dataclass(frozen=True)
class Params:
    """Base of every generator's parameters: validates each field against its range or choices."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            where = f"{type(self).__module__}.{type(self).__name__}.{f.name}"
            if "choices" in f.metadata:
                check_choice(where, value, f.metadata["choices"], InvalidSceneConfig)
            if "range" in f.metadata:
                lo, hi = f.metadata["range"]
                if not (isinstance(value, (int, float)) and np.isfinite(value) and lo <= value <= hi):
                    raise InvalidSceneConfig(
                        f"{type(self).__module__}.{type(self).__name__}.{f.name} must be in [{lo}, {hi}], "
                        f"got {value!r}")


def sample(cls: type[Params], rng: np.random.Generator, **fixed: Any) -> Params:
    """Draw every field of ``cls`` from its range (in declaration order), except those given in ``fixed``.

    A fixed field is still drawn (and the draw discarded), so fixing one field never changes the others.
    Fields made without :func:`param` are not drawn; they keep their default unless given in ``fixed``.
    """
    values = {}
    for f in dataclasses.fields(cls):
        if not f.metadata:  # not a sampled field (a family's nested parameters): keep what was given
            if f.name in fixed:
                values[f.name] = fixed[f.name]
            continue
        if "choices" in f.metadata:
            choices = f.metadata["choices"]
            drawn = choices[int(rng.integers(len(choices)))]
        else:
            lo, hi = f.metadata["range"]
            drawn = int(rng.integers(lo, hi + 1)) if isinstance(f.default, int) else float(rng.uniform(lo, hi))
        values[f.name] = fixed.get(f.name, drawn)
    return cls(**values)
