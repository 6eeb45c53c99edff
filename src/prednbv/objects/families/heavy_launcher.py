"""Heavy launchers: a core with two or four strap-on side cores of the same diameter (Falcon Heavy, Delta IV
Heavy, Angara A5), the side cores shorter with nose cones, a clustered or single engine under each core, an
upper stage and a payload fairing on the centre core, optional grid fins and folded landing legs; 45-80 m tall.

Axis along z, standing on its engine bells. Closed parts, not a single solid.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import trimesh

from prednbv.objects import _params
from prednbv.objects._mesh import MeshBuilder, Part, boxes, struts
from prednbv.objects._params import param
from prednbv.objects.families import _rocketry as rk


@dataclasses.dataclass(frozen=True)
class HeavyLauncherParams(_params.Params):
    """Parameters of a heavy launcher. Lengths in metres, ratios unitless."""

    height: float = param(65.0, 45.0, 80.0)
    """Overall height, metres, in [45, 80]."""
    diameter: float = param(0.06, 0.05, 0.075)
    """Core diameter over height, in [0.05, 0.075]."""
    side_cores: int = param(2, choices=(2, 2, 4))
    """Strap-on cores around the centre one, 2 or 4."""
    side_length: float = param(0.65, 0.55, 0.75)
    """Side-core length (with its nose) over the overall height, in [0.55, 0.75]."""
    side_nose: float = param(1.6, 1.0, 2.5)
    """Side-core nose length over its diameter, in [1.0, 2.5]."""
    fairing: float = param(1.2, 1.0, 1.4)
    """Payload fairing diameter over core diameter, in [1.0, 1.4]."""
    engines: int = param(9, choices=(1, 3, 9))
    """Engine bells under each core, in {1, 3, 9}."""
    grid_fins: bool = param(True, choices=(True, False))
    """Grid fins at the top of each side core and the centre core's first stage."""
    legs: bool = param(True, choices=(True, False))
    """Folded landing legs along the base of each core."""


PARAMS = HeavyLauncherParams


def sample_params(rng: np.random.Generator) -> HeavyLauncherParams:
    """Draw heavy-launcher parameters uniformly from their ranges."""
    return _params.sample(HeavyLauncherParams, rng)


def _engine_ring(n: int, r: float) -> np.ndarray:
    """Horizontal offsets of ``n`` engines under a core of radius ``r``: one, three, or eight around one."""
    if n == 1:
        return np.zeros((1, 3))
    if n == 3:
        return rk.ring(3, 0.5 * r)
    return np.concatenate([np.zeros((1, 3)), rk.ring(8, 0.66 * r)])


def _core(p: HeavyLauncherParams, bell: float, r: float) -> list[Part]:
    """The centre core: first stage, upper stage and the fairing with its nose."""
    fr = p.fairing * r
    fairing_len = 0.13 * p.height
    nose = 1.5 * fr
    top = p.height - nose
    z = [bell, top - fairing_len - 1.2 * (fr - r) - 0.2, top - fairing_len, top]
    return [rk.body(z, [r, r, fr, fr], nose=nose, bluntness=0.55, m=24)]


def _side_cores(p: HeavyLauncherParams, bell: float, r: float) -> tuple[list[Part], np.ndarray]:
    """The strap-on cores and their centres (S, 3)."""
    centres = rk.ring(p.side_cores, 2.05 * r, 0.0 if p.side_cores == 2 else np.pi / 4)
    nose = p.side_nose * 2.0 * r
    top = p.side_length * p.height - nose
    parts = [rk.body([bell, top], [r, r], c[0], c[1], nose=nose, bluntness=0.5, m=20) for c in centres]
    return parts, centres


def _fittings(p: HeavyLauncherParams, centres: np.ndarray, r: float, bell: float) -> list[Part]:
    """Grid fins near the cores' tops and folded landing legs along their bases."""
    parts = []
    if p.grid_fins:
        tops = np.concatenate([centres + [0, 0, p.side_length * p.height - p.side_nose * 2 * r - 1.0],
                               [[0, 0, 0.55 * p.height]]])
        dirs = rk.ring(4, 1.0, np.pi / 4)
        c = (tops[:, None] + 1.05 * r * dirs[None]).reshape(-1, 3)
        parts.append(boxes(c, (0.25 * r + 0.3, 0.25 * r + 0.3, 0.08 * r + 0.2)))
    if p.legs:
        bases = np.concatenate([centres, [[0.0, 0.0, 0.0]]])
        dirs = rk.ring(4, 1.0)
        foot = (bases[:, None] + 1.02 * r * dirs[None] + [0, 0, bell]).reshape(-1, 3)
        parts.append(struts(foot, foot + [0, 0, 0.12 * p.height], 0.12 * r, 0.08 * r, sides=4))
    return parts


def build(params: HeavyLauncherParams) -> trimesh.Trimesh:
    """Build the launcher standing on its bells on z = 0, centred at x = y = 0."""
    r = 0.5 * params.diameter * params.height
    bell = 0.35 * r + 0.3
    sides, centres = _side_cores(params, bell, r)
    offsets = _engine_ring(params.engines, r)
    engine_r = (0.8 if params.engines == 1 else 0.42 if params.engines == 3 else 0.26) * r
    all_centres = np.concatenate([[[0.0, 0.0, 0.0]], centres])
    engines = rk.bells((all_centres[:, None] + offsets[None]).reshape(-1, 3), engine_r, bell)
    builder = MeshBuilder().add(*_core(params, bell, r), *sides, engines)
    return builder.add(*_fittings(params, centres, r, bell)).mesh()
