"""Information gain of candidate views against a predicted cloud, for all candidates at once (paper §III-B).

I(view) = the number of predicted points that are not yet observed (no observed point within
``unobserved_radius``), survive hidden-point removal from the view (Katz et al. 2007) and fall inside the
camera image. The authors' release counts instead the distinct pixels those points hit on a 480×480, 90° camera
(``gain='pixels'``).

Hidden-point removal flips the cloud about a sphere of radius R centred on the camera (p -> p + 2 (R - |p|) p/|p|)
and keeps the points on the convex hull of the flipped cloud and the camera centre. The hull per candidate is the
one step that cannot be vectorised (scipy's Qhull, about as fast as Open3D's); everything else is numpy over
(K, N). ``hpr_points`` draws fewer points per hull (the rest take the visibility of their nearest drawn point):
faster, but HPR is density-sensitive and gains then come out too high (see benchmarks/RESULTS.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from prednbv.errors import ConfigError
from prednbv.sensors.camera import DepthCamera

GAINS = ("points", "pixels")
HPR_RADII = ("katz", "release")


class Scores(NamedTuple):
    """Scores of K candidates against N predicted points.

    gains : (K,) float64 information gain per candidate.
    counted : (K, N) bool points counted for each candidate (unobserved, visible, inside the image).
    unobserved : (N,) bool predicted points with no observed point within the radius.
    """

    gains: np.ndarray
    counted: np.ndarray
    unobserved: np.ndarray


def unobserved_mask(prediction: np.ndarray, observed: np.ndarray, radius: float) -> np.ndarray:
    """(N,) bool: no (M, 3) observed point lies within ``radius`` of each (N, 3) predicted point."""
    if len(observed) == 0:
        return np.ones(len(prediction), dtype=bool)
    distance, _ = cKDTree(observed).query(prediction, k=1, distance_upper_bound=radius)
    return ~(distance <= radius)


def to_camera(points: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """(K, N, 3) camera-frame coordinates of (N, 3) world points for (K, 4, 4) T_world_camera poses."""
    R, t = poses[:, :3, :3], poses[:, :3, 3]
    d = points[None] - t[:, None, :]
    # camera_i = sum_j R_ji d_j, written elementwise: far faster than a BLAS call on (K*N, 3) @ (3, 3).
    return d[..., 0:1] * R[:, None, 0, :] + d[..., 1:2] * R[:, None, 1, :] + d[..., 2:3] * R[:, None, 2, :]


def in_image(camera: DepthCamera, points_camera: np.ndarray) -> np.ndarray:
    """``camera.in_image`` for (..., 3) camera-frame points of any leading shape, elementwise."""
    K = camera.intrinsics
    x, y, z = points_camera[..., 0], points_camera[..., 1], points_camera[..., 2]
    front = (z >= camera.min_range) & (z <= camera.max_range)
    z = np.where(front, z, 1.0)
    u, v = K[0, 0] * x / z + K[0, 2], K[1, 1] * y / z + K[1, 2]
    return front & (u >= 0) & (u < camera.width) & (v >= 0) & (v < camera.height)


def pixels(camera: DepthCamera, points_camera: np.ndarray) -> np.ndarray:
    """(N, 2) int64 pixel [column, row] of (N, 3) camera-frame points in front of the camera."""
    K = camera.intrinsics
    z = points_camera[:, 2]
    u, v = K[0, 0] * points_camera[:, 0] / z + K[0, 2], K[1, 1] * points_camera[:, 1] / z + K[1, 2]
    return np.floor(np.stack([u, v], axis=1)).astype(np.int64)


def spherical_flip(points_camera: np.ndarray, radius: float) -> np.ndarray:
    """(N, 3) points flipped about the sphere of ``radius`` centred on the camera (Katz et al. 2007, eq. 1)."""
    norm = np.linalg.norm(points_camera, axis=-1, keepdims=True)
    return points_camera * ((2 * radius - norm) / np.maximum(norm, 1e-12))


def hpr_visible(points_camera: np.ndarray, radius: float) -> np.ndarray:
    """(N,) bool: which of (N, 3) camera-centred points are visible from the origin by hidden-point removal."""
    visible = np.zeros(len(points_camera), dtype=bool)
    if len(points_camera) < 4:
        visible[:] = True
        return visible
    flipped = np.vstack([spherical_flip(points_camera, radius), np.zeros((1, 3))])
    try:
        vertices = ConvexHull(flipped).vertices
    except QhullError:  # all points coplanar with the camera: every one is on the silhouette
        visible[:] = True
        return visible
    visible[vertices[vertices < len(points_camera)]] = True
    return visible


class ViewScorer:
    """Scores candidate views against a predicted cloud.

    camera : the camera model of the views (image bounds and depth range); None: 480×480, 90°.
    gain : 'points' (paper: count) or 'pixels' (release: distinct pixels hit on a 480×480, 90° image).
    unobserved_radius : metres; a predicted point is unobserved if no observed point is this near (release: 1 cm).
    hpr_radius : 'katz' (R = farthest point × 10**hpr_exponent) or 'release' (R = 100 × the cloud's diameter).
    hpr_points : points drawn for the convex hull per candidate (None, the default: all, exact).
    seed : for drawing those points (fixed, so scores are deterministic).
    """

    def __init__(self, camera: DepthCamera | None = None, gain: str = "points", unobserved_radius: float = 0.01,
                 hpr_radius: str = "katz", hpr_exponent: float = 2.0, hpr_points: int | None = None,
                 seed: int = 0):
        if gain not in GAINS:
            raise ConfigError(f"gain must be one of {GAINS}, got {gain!r}")
        if hpr_radius not in HPR_RADII:
            raise ConfigError(f"hpr_radius must be one of {HPR_RADII}, got {hpr_radius!r}")
        if not (np.isfinite(unobserved_radius) and unobserved_radius > 0):
            raise ConfigError(f"unobserved_radius must be positive metres, got {unobserved_radius}")
        if not (np.isfinite(hpr_exponent) and hpr_exponent > 0):
            raise ConfigError(f"hpr_exponent must be positive, got {hpr_exponent}")
        if hpr_points is not None and hpr_points < 4:
            raise ConfigError(f"hpr_points must be >= 4 or None, got {hpr_points}")
        pixel_camera = DepthCamera(480, 480, 90.0, 0.1, 1000.0)
        self.camera = camera if camera is not None and gain == "points" else pixel_camera
        if camera is not None and gain == "pixels":
            self.camera = DepthCamera(480, 480, 90.0, camera.min_range, camera.max_range)
        self.gain, self.unobserved_radius = gain, float(unobserved_radius)
        self.hpr_radius, self.hpr_exponent, self.hpr_points, self.seed = hpr_radius, hpr_exponent, hpr_points, seed

    def score(self, prediction: np.ndarray, observed: np.ndarray, poses: np.ndarray) -> Scores:
        """Gains of (K, 4, 4) candidate ``poses`` for an (N, 3) ``prediction`` given (M, 3) ``observed`` points."""
        prediction = np.asarray(prediction, dtype=np.float64)
        unobserved = unobserved_mask(prediction, np.asarray(observed, np.float64).reshape(-1, 3),
                                     self.unobserved_radius)
        cam = to_camera(prediction, np.asarray(poses, dtype=np.float64))
        inside = in_image(self.camera, cam)
        counted = self.visible(prediction, cam, inside & unobserved) & inside & unobserved
        return Scores(self.gains_of(cam, counted), counted, unobserved)

    def visible(self, prediction: np.ndarray, cam: np.ndarray, wanted: np.ndarray) -> np.ndarray:
        """(K, N) bool hidden-point-removal visibility (computed only for candidates with a wanted point)."""
        drawn, owner = self.hpr_subset(prediction)
        visible = np.zeros(cam.shape[:2], dtype=bool)
        for k in np.flatnonzero(wanted.any(axis=1)):
            radius = self.radius(cam[k], prediction)
            visible[k] = hpr_visible(cam[k, drawn], radius)[owner]
        return visible

    def hpr_subset(self, prediction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices (D,) of the points drawn for the hulls, and (N,) the drawn point each point takes after."""
        n = len(prediction)
        if self.hpr_points is None or n <= self.hpr_points:
            return np.arange(n), np.arange(n)
        drawn = np.sort(np.random.default_rng(self.seed).choice(n, self.hpr_points, replace=False))
        _, nearest = cKDTree(prediction[drawn]).query(prediction, k=1)
        return drawn, nearest

    def radius(self, points_camera: np.ndarray, prediction: np.ndarray) -> float:
        """The flip radius R for one candidate."""
        if self.hpr_radius == "release":
            return 100.0 * float(np.linalg.norm(np.ptp(prediction, axis=0)))
        return float(np.linalg.norm(points_camera, axis=1).max()) * 10.0 ** self.hpr_exponent

    def gains_of(self, cam: np.ndarray, counted: np.ndarray) -> np.ndarray:
        """(K,) gain from the (K, N) counted mask: a count, or the distinct pixels hit."""
        if self.gain == "points":
            return counted.sum(axis=1).astype(np.float64)
        k, n = np.nonzero(counted)
        if len(k) == 0:
            return np.zeros(len(cam))
        uv = pixels(self.camera, cam[k, n])
        pixel = (k * self.camera.height + uv[:, 1]) * self.camera.width + uv[:, 0]
        return np.bincount(np.unique(pixel) // (self.camera.height * self.camera.width),
                           minlength=len(cam)).astype(np.float64)
