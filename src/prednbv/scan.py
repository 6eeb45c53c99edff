"""Capturing a scene from a set of views: the ``prednbv scan`` workflow."""

from __future__ import annotations

import numbers
from typing import NamedTuple

import numpy as np

from prednbv.errors import InvalidSceneConfig
from prednbv.geometry import look_at_many
from prednbv.observation import voxel_keys
from prednbv.scene.scene import TARGET, Scene
from prednbv.sensors.base import Sensor


class ScanResult(NamedTuple):
    """Points captured from all views.

    target_points : (T, 3) float64, world frame, voxel-filtered points on the target.
    scene_points : (S, 3) float64, world frame, voxel-filtered points on every mesh.
    scene_labels : (S,) int32 labels of ``scene_points`` (0 target, k obstacle k).
    poses : (V, 4, 4) T_world_sensor of each view.
    """

    target_points: np.ndarray
    scene_points: np.ndarray
    scene_labels: np.ndarray
    poses: np.ndarray


MAX_VIEWS = 3600
"""Most views on one orbit: 0.1 degrees apart, closer than any sensor here resolves; more only cost time."""

_CHUNK = 8
"""Views captured before their points are merged into the voxel-filtered result (bounds the memory)."""


def check_views(views, what: str = "views") -> int:
    """``views`` as an int in 1..MAX_VIEWS, or InvalidSceneConfig."""
    if isinstance(views, bool) or not isinstance(views, numbers.Real) or not float(views).is_integer() or not (
            1 <= views <= MAX_VIEWS):
        raise InvalidSceneConfig(f"{what} must be a whole number from 1 to {MAX_VIEWS} ({MAX_VIEWS} views are "
                                 f"{360 / MAX_VIEWS:g} degrees apart on the orbit; more add only time), got {views}")
    return int(views)


def check_voxel_size(voxel_size, what: str = "voxel size") -> float:
    """``voxel_size`` as a positive finite float (metres), or InvalidSceneConfig."""
    if isinstance(voxel_size, bool) or not isinstance(voxel_size, numbers.Real) or not (
            np.isfinite(voxel_size) and voxel_size > 0):
        raise InvalidSceneConfig(f"{what} must be a positive number of metres, got {voxel_size!r}")
    return float(voxel_size)


def orbit_poses(scene: Scene, views: int, rng: np.random.Generator, distance_factor: float = 1.6,
                elevation_deg: float = 20.0) -> np.ndarray:
    """``views`` poses evenly spaced on a circle around the target, aimed at its centre.

    The circle has radius ``distance_factor`` × the target's bounding radius and sits ``elevation_deg`` above the
    target centre as seen from it; the first azimuth is drawn from ``rng``. Returns (views, 4, 4) T_world_sensor.
    """
    views = check_views(views)
    radius = distance_factor * scene.target_radius
    azimuth = rng.uniform(0, 2 * np.pi) + np.arange(views) * 2 * np.pi / views
    elevation = np.radians(elevation_deg)
    eyes = scene.target_center + radius * np.column_stack([np.cos(elevation) * np.cos(azimuth),
                                                           np.cos(elevation) * np.sin(azimuth),
                                                           np.full(views, np.sin(elevation))])
    eyes[:, 2] = np.maximum(eyes[:, 2], 0.5)
    return look_at_many(eyes, scene.target_center)


def scan(scene: Scene, sensor: Sensor, poses: np.ndarray, voxel_size: float,
         rng: np.random.Generator | None = None, progress: bool = False) -> ScanResult:
    """Capture ``scene`` from every pose in (V, 4, 4) ``poses`` and voxel-filter what was seen.

    Points are merged every few views, so memory follows the voxels seen, not the views. progress : show a tqdm
    bar on stderr.
    """
    from tqdm import tqdm

    from prednbv.limits import check_type

    check_type("scene", scene, Scene, "build one with prednbv.scene.build.make_scene")
    check_type("sensor", sensor, Sensor, "e.g. prednbv.sensors.DepthCamera(320, 240)")
    voxel_size = check_voxel_size(voxel_size)
    points, labels = np.zeros((0, 3)), np.zeros(0, dtype=np.int32)
    batch = []
    for k, T_world_sensor in enumerate(tqdm(poses, desc="views", unit="view", disable=not progress)):
        batch.append(sensor.capture(scene, T_world_sensor, rng))
        if len(batch) == _CHUNK or k == len(poses) - 1:
            points, labels = _merge(points, labels, batch, voxel_size)
            batch = []
    return ScanResult(points[labels == TARGET], points, labels, np.asarray(poses))


def _merge(points, labels, frames, voxel_size):
    """One point per (label, voxel) of ``points`` followed by the frames' points: the first seen, by label.

    The result is the same however the views are batched: earlier points come first and win their voxel.
    """
    points = np.concatenate([points, *(f.points for f in frames)])
    labels = np.concatenate([labels, *(f.labels for f in frames)])
    order = np.argsort(labels, kind="stable")
    points, labels = points[order], labels[order]
    keys = np.column_stack([labels, voxel_keys(points, voxel_size)])
    _, first = np.unique(keys, axis=0, return_index=True)
    keep = np.sort(first)
    return points[keep], labels[keep]
