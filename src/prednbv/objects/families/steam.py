"""Steam trains: a steam locomotive (boiler with smokebox, chimney, steam and sand domes, cab, cylinders, large
driving wheels with leading and trailing trucks, an optional cowcatcher), its tender with a coal heap, and 0-5
coaches with clerestory roofs; 20-150 m long.

Runs along x, the smokebox at +x; standing on its wheels on z = 0. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, ellipsoids, gables, pyramids, sections, struts
from prednbv.objects._params import param
from prednbv.objects.families import _rolling as rl


@dataclasses.dataclass(frozen=True)
class SteamParams(_params.Params):
    """Parameters of a steam train. Lengths in metres."""

    drivers: int = param(3, 2, 5)
    """Coupled driving axles, in [2, 5]."""
    driver_radius: float = param(0.85, 0.65, 1.05)
    """Driving wheel radius, metres, in [0.65, 1.05]."""
    leading: int = param(1, 0, 2)
    """Leading truck axles, in [0, 2]."""
    trailing: int = param(1, 0, 1)
    """Trailing truck axles, in [0, 1]."""
    boiler_radius: float = param(0.85, 0.7, 1.0)
    """Boiler radius, metres, in [0.7, 1.0]."""
    cowcatcher: bool = param(False, choices=(True, False))
    """A pilot (cowcatcher) wedge at the front."""
    tender_length: float = param(8.0, 6.0, 11.0)
    """Tender length, metres, in [6, 11]."""
    coaches: int = param(3, 0, 5)
    """Coaches behind the tender, in [0, 5]."""
    coach_length: float = param(18.0, 12.0, 22.0)
    """Coach length, metres, in [12, 22]."""


PARAMS = SteamParams


def sample_params(rng: np.random.Generator) -> SteamParams:
    """Draw steam-train parameters uniformly from their ranges."""
    return _params.sample(SteamParams, rng)


def _axles(p: SteamParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axle positions (from the locomotive's rear, metres) of the trailing, driving and leading wheels."""
    pitch = 2.0 * p.driver_radius + 0.3
    trailing = np.array([0.9]) if p.trailing else np.zeros(0)
    first = 0.9 + (1.6 if p.trailing else 0.6) + p.driver_radius
    drivers = first + pitch * np.arange(p.drivers)
    leading = drivers[-1] + p.driver_radius + 0.9 + 1.3 * np.arange(p.leading)
    return trailing, drivers, leading


def _locomotive(p: SteamParams, x0: float) -> tuple[list[Part], float]:
    """The engine from ``x0`` (cab rear) forward; returns its parts and its front x."""
    trailing, drivers, leading = (x0 + a for a in _axles(p))
    front = (leading[-1] if len(leading) else drivers[-1] + p.driver_radius) + 1.3
    rb = p.boiler_radius
    zb = 2.0 * p.driver_radius + 0.45 + rb
    cab_len = 3.0
    parts = [boxes([[0.5 * (x0 + front), 0, 1.2]], [[front - x0, 2.6, 0.45]]),
             sections("x", [x0 + cab_len - 0.2, front - 1.6], rb, rb, 0.0, zb, m=18),
             sections("x", [front - 1.7, front - 0.2], 1.08 * rb, 1.08 * rb, 0.0, zb - 0.04, m=18),
             boxes([[x0 + 0.5 * cab_len, 0, zb + 0.05]], [[cab_len, 2.9, 2.6]]),
             boxes([[x0 + 0.5 * cab_len, 0, zb + 1.45]], [[cab_len + 0.4, 3.1, 0.2]]),
             boxes([[x0 + cab_len + 0.9, 0, zb - 0.6]], [[1.8, 2.2, 1.4]])]
    top = zb + rb
    chimney_x = front - 0.95
    parts.append(struts([[chimney_x, 0, top - 0.2]], [[chimney_x, 0, top + 0.9]], 0.32, 0.4, sides=12))
    domes = np.array([[0.5 * (x0 + cab_len + front), 0, top - 0.1], [0.5 * (x0 + cab_len + front) + 1.8, 0, top - 0.1]])
    parts.append(ellipsoids(domes, np.array([[0.55, 0.5, 0.55], [0.45, 0.42, 0.45]]), m=12, k=6))
    cyl_x = front - 1.6
    parts.append(struts([[cyl_x - 1.0, 1.05, 0.95], [cyl_x - 1.0, -1.05, 0.95]],
                        [[cyl_x + 0.4, 1.05, 0.95], [cyl_x + 0.4, -1.05, 0.95]], 0.38, sides=12))
    parts.append(rl.wheelsets(drivers, p.driver_radius))
    small = np.concatenate([trailing, leading])
    if len(small):
        parts.append(rl.wheelsets(small, 0.45))
    if p.cowcatcher:
        wedge = pyramids([[front + 0.3, 0, 0.1]], [[0.5, 1.3]], 1.0)
        parts.append(wedge)
    else:
        parts.append(boxes([[front, 0, 1.2]], [[0.3, 2.8, 0.6]]))
    return parts, front


def _tender(p: SteamParams, x0: float, zb: float) -> list[Part]:
    """The tender from ``x0`` to ``x0 + tender_length``: tank body, coal heap, two bogies."""
    length = p.tender_length
    body = rl.body(x0, length, 1.4, 1.05, min(zb + 0.8, 3.8) - 1.05, power=8.0)
    coal = gables([[x0 + 0.62 * length, 0, min(zb + 0.8, 3.8)]], [[0.6 * length, 2.3]], 0.6)
    return [body, coal] + rl.bogies(x0 + length * np.array([0.25, 0.75]), 2, 0.45)


def _coach(x0: float, length: float) -> list[Part]:
    """A coach with a clerestory roof on two bogies."""
    floor = 1.25
    parts = [rl.body(x0, length, 1.45, floor, 2.8, power=7.0),
             boxes([[x0 + 0.5 * length, 0, floor + 3.05]], [[length - 2.0, 1.4, 0.5]])]
    return parts + rl.bogies(x0 + length * np.array([0.15, 0.85]), 2, 0.45)


def build(params: SteamParams) -> trimesh.Trimesh:
    """Build the train standing on its wheels on z = 0, centred at x = y = 0."""
    gap = 1.0
    loco, _ = _locomotive(params, 0.0)
    zb = 2.0 * params.driver_radius + 0.45 + params.boiler_radius
    x = -gap - params.tender_length
    parts = loco + _tender(params, x, zb)
    joints = [-0.5 * gap]
    for _ in range(params.coaches):
        joints.append(x - 0.5 * gap)
        x -= gap + params.coach_length
        parts += _coach(x, params.coach_length)
    parts.append(rl.couplers(np.array(joints), 1.0, gap))
    return MeshBuilder().add(*parts).mesh()
