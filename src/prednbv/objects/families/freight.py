"""Diesel freight trains: one or two hood-unit diesel locomotives (walkway deck, long hood, cab, short nose, fuel
tank, three-axle bogies) hauling 2-7 freight cars, each a hopper, boxcar, tank car, gondola or container flat;
40-170 m long.

Runs along x, the leading cab at +x; standing on its wheels on z = 0. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _rolling as rl


@dataclasses.dataclass(frozen=True)
class FreightParams(_params.Params):
    """Parameters of a freight train. Lengths in metres."""

    locomotives: int = param(1, 1, 2)
    """Locomotives at the head, in [1, 2]."""
    loco_length: float = param(21.0, 17.0, 23.0)
    """Locomotive length, metres, in [17, 23]."""
    cars: int = param(4, 2, 7)
    """Freight cars, in [2, 7]."""
    car_length: float = param(16.0, 13.0, 20.0)
    """Freight car length, metres, in [13, 20]."""
    mix: str = param("mixed", choices=("mixed", "hopper", "boxcar", "tank", "gondola", "container"))
    """Car kinds: one kind for the whole train, or 'mixed' (each car drawn from ``detail_seed``)."""
    load: float = param(0.7, 0.0, 1.0)
    """Gondola and container loads (how full), in [0, 1]."""
    detail_seed: int = param(0, 0, 2**31 - 1)
    """Seed of the mixed car kinds and loads, in [0, 2**31 - 1]."""


PARAMS = FreightParams
_KINDS = ("hopper", "boxcar", "tank", "gondola", "container")
_FLOOR = 1.25


def sample_params(rng: np.random.Generator) -> FreightParams:
    """Draw freight-train parameters uniformly from their ranges."""
    return _params.sample(FreightParams, rng)


def _locomotive(x0: float, length: float) -> list[Part]:
    """A hood unit from ``x0`` (rear) to ``x0 + length`` (front): deck, long hood, cab, nose, tank, stacks."""
    deck = boxes([[x0 + 0.5 * length, 0, _FLOOR - 0.2]], [[length, 3.1, 0.4]])
    cab_x = x0 + length - 4.0
    hood = boxes([[x0 + 0.5 * (length - 5.0) + 0.3, 0, _FLOOR + 1.45]], [[length - 5.4, 2.2, 2.9]])
    cab = boxes([[cab_x, 0, _FLOOR + 1.6]], [[3.0, 3.0, 3.2]])
    nose = boxes([[x0 + length - 1.3, 0, _FLOOR + 0.7]], [[2.0, 2.4, 1.4]])
    tank = sections("x", [x0 + 0.35 * length, x0 + 0.6 * length], 1.2, 0.55, 0.0, _FLOOR - 0.9, m=16, power=4.0)
    stacks = struts([[x0 + 0.45 * length, 0, _FLOOR + 2.9]], [[x0 + 0.45 * length, 0, _FLOOR + 3.3]], 0.35, sides=8)
    return [deck, hood, cab, nose, tank, stacks]


def _car(kind: str, x0: float, length: float, load: float) -> list[Part]:
    """One freight car from ``x0`` to ``x0 + length`` on a frame."""
    frame = boxes([[x0 + 0.5 * length, 0, _FLOOR]], [[length, 2.8, 0.3]])
    mid = x0 + 0.5 * length
    if kind == "boxcar":
        return [frame, rl.body(x0, length, 1.5, _FLOOR + 0.15, 3.3, power=10.0)]
    if kind == "tank":
        r = 1.4
        x = x0 + np.array([0.03, 0.08, 0.92, 0.97]) * length
        rad = r * np.array([0.6, 1.0, 1.0, 0.6])
        return [frame, sections("x", x, rad, rad, 0.0, _FLOOR + 0.2 + r, m=18)]
    if kind == "hopper":
        x = x0 + np.array([0.02, 0.15, 0.85, 0.98]) * length
        profile = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -0.2], [-0.35, -1.0], [0.35, -1.0], [1.0, -0.2]])
        return [frame, sections("x", x, 1.5, [1.2, 1.7, 1.7, 1.2], 0.0, _FLOOR + 1.9, profile=profile)]
    if kind == "gondola":
        parts = [frame, boxes([[mid, 0, _FLOOR + 0.9]], [[length - 0.4, 3.0, 1.5]])]
        if load > 0.2:
            parts.append(boxes([[mid, 0, _FLOOR + 1.6]], [[length - 1.6, 2.4, 1.4 * load]]))
        return parts
    n = 1 if length < 15.0 or load < 0.4 else 2
    c_len = (length - 0.8) / n
    centres = mid + (np.arange(n) - 0.5 * (n - 1)) * c_len
    heights = 2.6 * (1 + (np.arange(n) < round(load * 2 * n) - n))
    return [frame, boxes(np.stack([centres, 0 * centres, _FLOOR + 0.15 + 0.5 * heights], -1),
                         np.stack([np.full(n, c_len - 0.2), np.full(n, 2.44), heights], -1))]


def build(params: FreightParams) -> trimesh.Trimesh:
    """Build the train standing on its wheels on z = 0, centred at x = y = 0."""
    rng = np.random.default_rng(params.detail_seed)
    gap = 1.0
    lengths = [params.loco_length] * params.locomotives + [params.car_length] * params.cars
    starts = -np.concatenate([[0.0], np.cumsum(np.array(lengths[1:]) + gap)])
    starts = starts - np.array(lengths[0]) + lengths[0]
    parts = []
    for i, (x0, length) in enumerate(zip(starts, lengths, strict=True)):
        if i < params.locomotives:
            parts += _locomotive(float(x0), length)
            parts += rl.bogies(x0 + length * np.array([0.2, 0.8]), 3, 0.5)
        else:
            kind = params.mix if params.mix != "mixed" else _KINDS[int(rng.integers(len(_KINDS)))]
            parts += _car(kind, float(x0), length, params.load)
            parts += rl.bogies(x0 + length * np.array([0.13, 0.87]), 2, 0.42)
    parts.append(rl.couplers(starts[:-1] - 0.5 * gap, _FLOOR - 0.1, gap))
    return MeshBuilder().add(*parts).mesh()
