"""Trains: a locomotive (streamlined high-speed nose or blunt diesel cab) and 1-4 coupled cars, each on two bogies
of two wheelsets. Cars are passenger coaches (rounded-box loft), box wagons or tank wagons; an optional second
locomotive closes the rear (a push-pull set). Runs along x, the leading nose at +x.

The mesh is closed parts (each part watertight and wound outward), not a single watertight solid: parts overlap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _family, _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, rotation_z, sections, struts, transform
from prednbv.objects._params import param
from prednbv.objects.families import freight, steam

FAMILIES = {"classic": None, "diesel_freight": freight, "steam": steam}
"""Sub-families: 'classic' (the fields of :class:`TrainParams`), then modules of :mod:`prednbv.objects.families`."""


@dataclasses.dataclass(frozen=True)
class TrainParams(_params.Params):
    """Parameters of a train. Lengths in metres, ratios unitless."""

    cars: int = param(3, 2, 5)
    """Vehicles in the train, locomotive(s) included, in [2, 5]."""
    car_length: float = param(20.0, 14.0, 26.0)
    """Length of one vehicle body, metres, in [14, 26]."""
    width: float = param(3.0, 2.8, 3.3)
    """Body width, metres, in [2.8, 3.3]."""
    height: float = param(3.8, 3.3, 4.3)
    """Body height (floor to roof), metres, in [3.3, 4.3]."""
    roundness: float = param(4.0, 2.6, 8.0)
    """Superellipse exponent of the body section (low: rounded, high: boxy), in [2.6, 8]."""
    nose: str = param("streamlined", choices=("streamlined", "blunt"))
    """Locomotive front: 'streamlined' (high-speed) or 'blunt' (diesel cab)."""
    nose_length: float = param(0.3, 0.15, 0.45)
    """Streamlined nose length over car length, in [0.15, 0.45]."""
    wagons: str = param("passenger", choices=("passenger", "passenger", "boxcar", "tanker"))
    """Kind of the cars behind the locomotive."""
    wheel_radius: float = param(0.46, 0.4, 0.55)
    """Wheel radius, metres, in [0.4, 0.55]."""
    bogie_spacing: float = param(0.7, 0.55, 0.78)
    """Distance between a car's bogie centres over its length, in [0.55, 0.78]."""
    gap: float = param(0.9, 0.6, 1.4)
    """Gap between vehicle bodies, metres, in [0.6, 1.4]."""
    rear_locomotive: bool = param(False, choices=(True, False, False))
    """A second locomotive at the rear, facing backwards."""
    pantograph: bool = param(True, choices=(True, False))
    """A pantograph on the locomotive roof."""
    family: str = param("classic", choices=tuple(FAMILIES))
    """Sub-family: 'classic' (a high-speed or diesel passenger set from the fields above), 'diesel_freight' or
    'steam' (from ``variant``)."""
    variant: _params.Params | None = None
    """The family's own parameters (None for 'classic'; the family's defaults if None otherwise)."""


def sample_params(rng: np.random.Generator, family: str | None = None) -> TrainParams:
    """Draw train parameters uniformly from their ranges; ``family`` pins the sub-family."""
    return _family.attach(_params.sample(TrainParams, rng, **_family.fixed(family)), FAMILIES, rng)


def _floor(p: TrainParams) -> float:
    """Height of the body floor above the rail, metres."""
    return 2.0 * p.wheel_radius + 0.35


def _locomotive(p: TrainParams, x0: float) -> list[Part]:
    """A locomotive body from ``x0`` (rear end) to ``x0 + car_length`` (the nose, +x)."""
    w, h, floor = 0.5 * p.width, p.height, _floor(p)
    length = p.car_length
    if p.nose == "streamlined":
        t = np.linspace(0.0, 1.0, 10)
        x = x0 + length * (1.0 - p.nose_length) + t * length * p.nose_length
        half_w = w * np.sqrt(np.clip(1.0 - t**2.2, 0.02, 1.0))
        top = floor + h * (1.0 - 0.8 * t**1.3)
        bottom = floor + 0.25 * h * t**3
        x = np.concatenate([[x0, x0 + 0.3], x])
        half_w = np.concatenate([[0.92 * w, w], half_w])
        top, bottom = np.concatenate([[floor + 0.97 * h, floor + h], top]), np.concatenate([[floor, floor], bottom])
    else:
        x = x0 + np.array([0.0, 0.3, 0.8 * length, 0.8 * length + 0.01, length - 0.2, length])
        half_w = w * np.array([0.92, 1.0, 1.0, 1.0, 1.0, 0.9])
        top = floor + h * np.array([0.97, 1.0, 1.0, 1.05, 1.05, 0.95])
        bottom = np.full(6, floor)
    body = sections("x", x, half_w, 0.5 * (top - bottom), 0.0, 0.5 * (top + bottom), m=24, power=p.roundness)
    parts = [body]
    if p.pantograph:
        base = np.array([x0 + 0.4 * length, 0.0, floor + h])
        arms = np.array([[-1.2, 0, 0], [1.2, 0, 0]]) + base
        knee = base + [0.3, 0.0, 1.2]
        parts.append(struts(arms, np.stack([knee, knee]), 0.05, sides=4))
        parts.append(boxes([knee + [0, 0, 0.05]], [[0.3, 1.8, 0.08]]))
    return parts


def _coach(p: TrainParams, x0: float) -> list[Part]:
    """A car body from ``x0`` to ``x0 + car_length``: a coach, a box wagon or a tank wagon on a frame."""
    w, h, floor, length = 0.5 * p.width, p.height, _floor(p), p.car_length
    if p.wagons == "tanker":
        frame = boxes([[x0 + 0.5 * length, 0.0, floor + 0.15]], [[length, 2 * w * 0.95, 0.3]])
        r = 0.45 * h
        x = x0 + np.array([0.02, 0.06, 0.94, 0.98]) * length
        rad = r * np.array([0.7, 1.0, 1.0, 0.7])
        tank = sections("x", x, rad, rad, 0.0, floor + 0.3 + r, m=20)
        dome = struts([[x0 + 0.5 * length, 0, floor + 0.3 + 1.9 * r]], [[x0 + 0.5 * length, 0, floor + 0.5 + 2 * r]],
                      0.5, sides=12)
        return [frame, tank, dome]
    power = max(p.roundness, 7.0) if p.wagons == "boxcar" else p.roundness
    height = 0.95 * h if p.wagons == "boxcar" else h
    x = x0 + np.array([0.0, 0.3, length - 0.3, length])
    half_w = w * np.array([0.92, 1.0, 1.0, 0.92])
    return [sections("x", x, half_w, 0.5 * height, 0.0, floor + 0.5 * height, m=24, power=power)]


def _running_gear(p: TrainParams, starts: np.ndarray) -> list[Part]:
    """Two bogies per vehicle (frames and four wheels each), and couplers between the vehicles."""
    r, length = p.wheel_radius, p.car_length
    centres = (starts[:, None] + 0.5 * length + np.array([-0.5, 0.5]) * p.bogie_spacing * length).ravel()
    frame_c = np.stack([centres, np.zeros_like(centres), np.full_like(centres, r + 0.1)], -1)
    frames = boxes(frame_c + [0, 0, 0.15], (4.2 * r + 0.6, 1.95, 0.5))
    axles = (centres[:, None] + np.array([-1.05, 1.05]) * r * 1.1).ravel()
    track = 0.5 * 1.435
    left = np.stack([axles, np.full_like(axles, track - 0.07), np.full_like(axles, r)], -1)
    wheels = struts(np.concatenate([left, left * [1, -1, 1]]),
                    np.concatenate([left + [0, 0.14, 0], (left + [0, 0.14, 0]) * [1, -1, 1]]), r, sides=14)
    couple_x = starts[1:] - 0.5 * p.gap
    couplers = boxes(np.stack([couple_x, 0 * couple_x, np.full_like(couple_x, _floor(p) + 0.1)], -1),
                     (p.gap + 0.8, 0.3, 0.3))
    return [frames, wheels, couplers]


def build(params: TrainParams) -> trimesh.Trimesh:
    """Build the train mesh standing on its wheels on z = 0, centred at x = y = 0."""
    if params.family != "classic":
        return _family.build_variant(params, FAMILIES)
    starts = -np.arange(params.cars) * (params.car_length + params.gap)
    builder = MeshBuilder().add(*_locomotive(params, float(starts[0])))
    middle = starts[1:-1] if params.rear_locomotive else starts[1:]
    for x0 in middle:
        builder.add(*_coach(params, float(x0)))
    if params.rear_locomotive:
        flip = rotation_z(np.pi)
        x_rear = float(starts[-1])
        for part in _locomotive(params, -x_rear - params.car_length):
            builder.add(transform(part, flip))
    return builder.add(*_running_gear(params, starts)).mesh()
