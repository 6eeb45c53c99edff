"""Capturing a scene from a set of views: the ``prednbv scan`` workflow."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from prednbv.errors import InvalidSceneConfig
from prednbv.geometry import look_at_many
from prednbv.scene.scene import Scene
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


def orbit_poses(scene: Scene, views: int, rng: np.random.Generator, distance_factor: float = 1.6,
                elevation_deg: float = 20.0) -> np.ndarray:
    """``views`` poses evenly spaced on a circle around the target, aimed at its centre.

    The circle has radius ``distance_factor`` × the target's bounding radius and sits ``elevation_deg`` above the
    target centre as seen from it; the first azimuth is drawn from ``rng``. Returns (views, 4, 4) T_world_sensor.
    """
    if int(views) != views or views < 1:
        raise InvalidSceneConfig(f"need at least 1 view, got {views}")
    radius = distance_factor * scene.target_radius
    azimuth = rng.uniform(0, 2 * np.pi) + np.arange(views) * 2 * np.pi / views
    elevation = np.radians(elevation_deg)
    eyes = scene.target_center + radius * np.column_stack([np.cos(elevation) * np.cos(azimuth),
                                                           np.cos(elevation) * np.sin(azimuth),
                                                           np.full(views, np.sin(elevation))])
    eyes[:, 2] = np.maximum(eyes[:, 2], 0.5)
    return look_at_many(eyes, scene.target_center)


def scan(scene: Scene, sensor: Sensor, poses: np.ndarray, voxel_size: float,
         rng: np.random.Generator | None = None) -> ScanResult:
    """Capture ``scene`` from every pose in (V, 4, 4) ``poses`` and voxel-filter what was seen."""
    frames = [sensor.capture(scene, T, rng) for T in poses]
    points = np.concatenate([f.points for f in frames])
    labels = np.concatenate([f.labels for f in frames])
    order = np.argsort(labels, kind="stable")
    keep = _voxel_filter_per_label(points[order], labels[order], voxel_size)
    scene_points, scene_labels = points[order][keep], labels[order][keep]
    return ScanResult(scene_points[scene_labels == 0], scene_points, scene_labels, np.asarray(poses))


def _voxel_filter_per_label(points, labels, voxel_size) -> np.ndarray:
    """Indices keeping one point per (label, voxel)."""
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    keys = np.column_stack([labels, np.floor(points / voxel_size).astype(np.int64)])
    _, first = np.unique(keys, axis=0, return_index=True)
    return np.sort(first)

