"""The map's gain: the voxels of the occupancy map that each view has in sight and that may hold target surface
not seen yet (``measure``): the unknown voxels of the target's box, or the frontier voxels weighted toward the
target (as the frontier baseline counts them); and the frontier voxels next to the observed target in sight, the
consensus stop's count. Stale voxels, which several chosen views had in sight and did not resolve (inside the
object, behind gaps finer than the map), are left out."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.observation import pack_voxel_keys, voxel_keys
from prednbv.planning.base import PlannerState
from prednbv.planning.baselines.frontier import FrontierPlanner
from prednbv.planning.prednbv.options import MapGainOptions


class MapScores(NamedTuple):
    """The map's view of K candidates."""

    gains: np.ndarray
    """(K,) the map's gain of each view (``measure``; stale voxels count 0)."""
    target: np.ndarray
    """(K,) frontier voxels next to the observed target each view sees (stale ones left out): what the consensus
    stop weighs, the unfinished edges of the surface seen."""
    check: np.ndarray
    """(K,) what a check view ranks by: the gain ('volume') or ``target`` ('frontier')."""
    view: np.ndarray
    """(S,) the candidate of every (view, voxel) pair in sight."""
    voxel: np.ndarray
    """(S,) the packed voxel key of every pair in sight."""
    targets: np.ndarray
    """(S,) bool whether each pair's voxel is a frontier voxel next to the target and not stale."""
    crossed: np.ndarray
    """(S,) bool whether a ray of the view crosses each pair's voxel (``stale_crossed``; else all True): only then
    does its capture, not resolving the voxel, count toward making it stale."""


class MapGain:
    """Scores views against the map and remembers which of its voxels the chosen views had in sight."""

    def __init__(self, options: MapGainOptions):
        self.options = options
        self.frontier = FrontierPlanner(hpr_points=options.hpr_points, visibility=options.visibility,
                                        floor=options.floor)
        self.reset()

    def reset(self) -> None:
        self._looked = np.zeros(0, dtype=np.int64)

    def score(self, state: PlannerState, poses: np.ndarray) -> MapScores:
        """The :class:`MapScores` of (K, 4, 4) ``poses``: the frontier's, with ``measure='volume'`` the gain and
        the check view's ranking from the unknown voxels of the inspection box (of the frontier search box
        without one)."""
        centres, weights = self.frontier.frontiers(state)
        frontier = self.in_sight(state, poses, centres, weights, weights > 1)
        if self.options.measure_for(state.sensor) == "frontier":
            return frontier
        box = state.inspection_box if state.inspection_box is not None else self.frontier.search_box(state)
        unknown = state.occupancy.unknown_voxels(box)
        volume = self.in_sight(state, poses, unknown, np.ones(len(unknown)), np.zeros(len(unknown), dtype=bool))
        return MapScores(volume.gains, frontier.target, volume.gains, *(np.concatenate([f, v]) for f, v in
                                                                         zip(frontier[3:], volume[3:], strict=True)))

    def in_sight(self, state: PlannerState, poses: np.ndarray, centres: np.ndarray, weights: np.ndarray,
                 target: np.ndarray) -> MapScores:
        """The :class:`MapScores` of (F, 3) voxel ``centres`` with (F,) ``weights`` in the gain, the (F,) bool
        ``target`` ones counted in ``target`` and ``check``."""
        if len(centres) == 0:
            empty = np.zeros(0, dtype=np.int64)
            return MapScores(np.zeros(len(poses)), np.zeros(len(poses)), np.zeros(len(poses)), empty, empty,
                             np.zeros(0, dtype=bool), np.zeros(0, dtype=bool))
        keys = pack_voxel_keys(voxel_keys(centres, state.occupancy.resolution))
        fresh = ~self.stale(keys)
        counted = (target & fresh).astype(np.float64)
        view, voxel = self.frontier.sight(state, poses, centres)
        targets = np.bincount(view, weights=counted[voxel], minlength=len(poses))
        crossed = self.crossed(state, poses, centres, view, voxel) if self.options.stale_crossed else \
            np.ones(len(view), dtype=bool)
        return MapScores(np.bincount(view, weights=np.where(fresh, weights, 0.0)[voxel], minlength=len(poses)),
                         targets, targets, view, keys[voxel], counted[voxel] > 0, crossed)

    @staticmethod
    def crossed(state: PlannerState, poses: np.ndarray, centres: np.ndarray, view: np.ndarray,
                voxel: np.ndarray) -> np.ndarray:
        """(S,) bool whether a ray of (K, 4, 4) ``poses[view]`` passes within half a voxel edge of (F, 3)
        ``centres[voxel]``: crosses it (a LiDAR's laser; a camera's dense pixels cross every voxel in view)."""
        frames = state.sensor.ray_frames(poses)[view]
        local = np.einsum("sj,sji->si", centres[voxel] - frames[:, :3, 3], frames[:, :3, :3])
        return state.sensor.in_view(local, 0.5 * state.occupancy.resolution)

    def stale(self, keys: np.ndarray) -> np.ndarray:
        """(F,) bool the voxels of packed ``keys`` that ``stale_after`` chosen views had in sight."""
        return stale_keys(self._looked, keys, self.options.stale_after)

    def looked(self, scores: MapScores, index: int) -> None:
        """Count the voxels the chosen view ``index`` of ``scores`` has in sight (with ``stale_crossed``: those its
        rays cross)."""
        self._looked = np.concatenate([self._looked, scores.voxel[(scores.view == index) & scores.crossed]])


def stale_keys(looked: np.ndarray, keys: np.ndarray, after: int) -> np.ndarray:
    """(F,) bool which of the packed voxel ``keys`` occur at least ``after`` times in ``looked`` (packed keys, one
    per chosen view that had the voxel in sight); all False when ``after`` is 0 (off)."""
    if after == 0 or len(looked) == 0:
        return np.zeros(len(keys), dtype=bool)
    unique, times = np.unique(looked, return_counts=True)
    at = np.minimum(np.searchsorted(unique, keys), len(unique) - 1)
    return (unique[at] == keys) & (times[at] >= after)
