"""Information gain of candidate views against a predicted cloud, for all candidates at once (paper §III-B).

I(view) = the number of predicted points that are not yet observed (no observed point within
``unobserved_radius``), survive hidden-point removal from the view (Katz et al. 2007) and fall inside the
sensor's field of view (a camera's image; a LiDAR's channels and 360° of azimuth). Hidden-point removal runs on
the whole prediction (``hpr_set='prediction'``, the default), so the predicted object occludes itself, observed
parts included; the paper's sentence ("identifies the predicted points distinct from the observed point cloud,
then apply a hidden point removal operator on them") can also be read as HPR on the unobserved points only
(``hpr_set='unobserved'``), where surfaces already seen hide nothing. On paper20 that reading counts points behind
observed surfaces, picks views that see little, and stops early: the oracle saw 11 % fewer points than the
frontier baseline with it and 0.1 % more with the default (benchmarks/HISTORY.md).
The authors' release counts instead the distinct pixels those points hit on a 480×480, 90° camera
(``gain='pixels'``).

Hidden-point removal flips the cloud about a sphere of radius R centred on the camera (p -> p + 2 (R - |p|) p/|p|)
and keeps the points on the convex hull of the flipped cloud and the camera centre. The hull per candidate is the
one step that cannot be vectorised (scipy's Qhull, about as fast as Open3D's); everything else is numpy over
(K, N); the hulls run in threads (Qhull releases the GIL for part of its work: 1.3-1.7x on 2 cores, the same
hulls). ``hpr_points`` draws fewer points per hull (the rest take the visibility of their nearest drawn point):
faster, but HPR is density-sensitive and gains then come out too high (see benchmarks/HISTORY.md).

``visibility='zbuffer'`` replaces hidden-point removal by a point z-buffer for all candidates at once (not the
paper's operator, an approximation ~10x faster): each in-image point is splatted into a cell of about
``zbuffer_splat`` point spacings, and is visible if its depth is within ``zbuffer_tolerance`` point spacings of
the nearest depth in its cell. Its gains differ from HPR's (benchmarks/HISTORY.md, 'Planner speed').
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np
from scipy.spatial import ConvexHull, QhullError, cKDTree

from prednbv.errors import ConfigError, check_choice
from prednbv.sensors.camera import DepthCamera

GAINS = ("points", "pixels")
HPR_RADII = ("katz", "release")
HPR_SETS = ("unobserved", "prediction")
VISIBILITIES = ("hpr", "zbuffer")
HULL_THREADS = min(4, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
"""Threads computing the candidates' hulls (a pool per call, so forked workers never inherit a dead one)."""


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
    # camera = R^T (p - t) = p R - t R per candidate (row vectors): one batched matmul, then the offset
    return np.matmul(points[None], R) - np.einsum("kj,kji->ki", t, R)[:, None, :]


def pixels(camera, points_camera: np.ndarray) -> np.ndarray:
    """(N, 2) int64 pixel [column, row] of (N, 3) sensor-frame points in the sensor's image (a camera's, in front
    of it; a LiDAR's range image)."""
    return camera.pixels(points_camera)


def spherical_flip(points_camera: np.ndarray, radius: float) -> np.ndarray:
    """(N, 3) points flipped about the sphere of ``radius`` centred on the camera (Katz et al. 2007, eq. 1)."""
    norm = np.maximum(np.linalg.norm(points_camera, axis=-1, keepdims=True), 1e-12)
    return points_camera + 2 * (radius - norm) * points_camera / norm  # Open3D's formula, to the last bit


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


def point_spacing(points: np.ndarray, queries: int = 4096) -> float:
    """Median distance from (N, 3) points to their nearest other point (metres), over at most ``queries`` of them
    (every ceil(N / queries)-th point)."""
    if len(points) < 2:
        return 1.0
    step = -(-len(points) // queries)
    distance, _ = cKDTree(points).query(points[::step], k=2)
    return float(max(np.median(distance[:, 1]), 1e-12))


def zbuffer_visible(camera: DepthCamera, points_camera: np.ndarray, inside: np.ndarray, spacing: float,
                    splat: float = 4.0, tolerance: float = 8.0) -> np.ndarray:
    """(K, N) bool point z-buffer visibility of (K, N, 3) camera-frame points, all candidates at once.

    Only ``inside`` (K, N) points take part. Candidate k's image is cut into square cells of
    ``splat · spacing · f / mean depth`` pixels; a point is visible if its depth is at most the nearest depth in
    its cell plus ``tolerance · spacing``.
    """
    K = camera.intrinsics
    k = np.nonzero(inside)[0]
    visible = np.zeros(inside.shape, dtype=bool)
    if len(k) == 0:
        return visible
    p = points_camera[inside]  # row-major, as k
    z = p[:, 2]
    count = np.maximum(np.bincount(k, minlength=len(inside)), 1)
    mean = np.bincount(k, weights=z, minlength=len(inside)) / count
    cell = np.maximum(splat * spacing * K[0, 0] / np.maximum(mean, 1e-9), 1.0)
    cols = np.floor(camera.width / cell).astype(np.int64) + 1
    rows = np.floor(camera.height / cell).astype(np.int64) + 1
    first = np.concatenate([[0], np.cumsum(cols * rows)[:-1]])  # each candidate's cells, one after another
    u = np.floor((K[0, 0] * p[:, 0] / z + K[0, 2]) / cell[k]).astype(np.int64)
    v = np.floor((K[1, 1] * p[:, 1] / z + K[1, 2]) / cell[k]).astype(np.int64)
    key = first[k] + v * cols[k] + u
    nearest = np.full(int((cols * rows).sum()), np.inf)
    np.minimum.at(nearest, key, z)
    visible[inside] = z <= nearest[key] + tolerance * spacing
    return visible


class ViewScorer:
    """Scores candidate views against a predicted cloud.

    camera : the sensor of the views (its field of view and range, :meth:`~prednbv.sensors.Sensor.in_view`, in
        the frames of its ``ray_frames``: a camera's image, a LiDAR's channels and 360° of azimuth, a laser passing
        within ``unobserved_radius`` of a point); None: a 480×480, 90° camera.
    gain : 'points' (paper: count) or 'pixels' (release: distinct pixels hit on a 480×480, 90° image; with a
        LiDAR, distinct cells of its range image).
    unobserved_radius : metres; a predicted point is unobserved if no observed point is this near (release: 1 cm).
    hpr_radius : 'katz' (R = farthest point × 10**hpr_exponent) or 'release' (R = 100 × the cloud's diameter).
    hpr_points : points drawn for the convex hull per candidate (None, the default: all, exact).
    seed : for drawing those points (fixed, so scores are deterministic).
    hpr_set : 'prediction' (hidden-point removal on the whole prediction; observed parts occlude too) or
        'unobserved' (on the unobserved predicted points only: a literal reading of the paper's sentence).
    visibility : 'hpr' (paper: hidden-point removal, exact) or 'zbuffer' (a point z-buffer, approximate, fast).
    zbuffer_splat, zbuffer_tolerance : z-buffer cell size and depth tolerance, in point spacings.
    """

    def __init__(self, camera: DepthCamera | None = None, gain: str = "points", unobserved_radius: float = 0.01,
                 hpr_radius: str = "katz", hpr_exponent: float = 2.0, hpr_points: int | None = None,
                 seed: int = 0, hpr_set: str = "prediction", visibility: str = "hpr", zbuffer_splat: float = 4.0,
                 zbuffer_tolerance: float = 8.0):
        check_choice("gain", gain, GAINS)
        check_choice("hpr_radius", hpr_radius, HPR_RADII)
        check_choice("hpr_set", hpr_set, HPR_SETS)
        check_choice("visibility", visibility, VISIBILITIES)
        if not (np.isfinite(unobserved_radius) and unobserved_radius > 0):
            raise ConfigError(f"unobserved_radius must be positive metres, got {unobserved_radius}")
        if not (np.isfinite(hpr_exponent) and hpr_exponent > 0):
            raise ConfigError(f"hpr_exponent must be positive, got {hpr_exponent}")
        if hpr_points is not None and hpr_points < 4:
            raise ConfigError(f"hpr_points must be >= 4 or None, got {hpr_points}")
        if not (zbuffer_splat > 0 and zbuffer_tolerance >= 0):
            raise ConfigError(f"need zbuffer_splat > 0 and zbuffer_tolerance >= 0 point spacings, got "
                              f"{zbuffer_splat} and {zbuffer_tolerance}")
        pixel_camera = DepthCamera(480, 480, 90.0, 0.1, 1000.0)
        self.camera = camera if camera is not None and gain == "points" else pixel_camera
        if isinstance(camera, DepthCamera) and gain == "pixels":
            self.camera = DepthCamera(480, 480, 90.0, camera.min_range, camera.max_range)
        elif camera is not None and gain == "pixels":
            self.camera = camera  # a LiDAR's own range image
        if visibility == "zbuffer" and not isinstance(self.camera, DepthCamera):
            raise ConfigError(f"visibility='zbuffer' projects into a camera image; with a "
                              f"{type(self.camera).__name__} use visibility='hpr'")
        self.gain, self.unobserved_radius = gain, float(unobserved_radius)
        self.hpr_radius, self.hpr_exponent, self.hpr_points, self.seed = hpr_radius, hpr_exponent, hpr_points, seed
        self.hpr_set, self.visibility = hpr_set, visibility
        self.zbuffer_splat, self.zbuffer_tolerance = float(zbuffer_splat), float(zbuffer_tolerance)

    def score(self, prediction: np.ndarray, observed: np.ndarray, poses: np.ndarray) -> Scores:
        """Gains of (K, 4, 4) candidate ``poses`` for an (N, 3) ``prediction`` given (M, 3) ``observed`` points."""
        prediction = np.asarray(prediction, dtype=np.float64)
        poses = np.asarray(poses, dtype=np.float64)
        unobserved = unobserved_mask(prediction, np.asarray(observed, np.float64).reshape(-1, 3),
                                     self.unobserved_radius)
        counted = np.zeros((len(poses), len(prediction)), dtype=bool)
        used = np.flatnonzero(unobserved) if self.hpr_set == "unobserved" else np.arange(len(prediction))
        if len(used) == 0:
            return Scores(np.zeros(len(poses)), counted, unobserved)
        points = prediction[used]
        cam = to_camera(points, self.camera.ray_frames(poses))
        inside = self.in_view(cam)
        wanted = inside & unobserved[used]
        diameter = float(np.linalg.norm(np.ptp(prediction, axis=0)))
        counted[:, used] = self.visible(points, cam, wanted, poses[:, :3, 3], diameter, inside) & wanted
        return Scores(self.gains_of(cam, counted[:, used]), counted, unobserved)

    def visible(self, prediction: np.ndarray, cam: np.ndarray, wanted: np.ndarray,
                eyes: np.ndarray | None = None, diameter: float | None = None,
                inside: np.ndarray | None = None) -> np.ndarray:
        """(K, N) bool visibility of (N, 3) ``prediction`` points from each candidate, ``cam`` (K, N, 3) being
        their sensor-frame coordinates (:meth:`in_view`'s; computed only for candidates with a ``wanted`` (K, N)
        point).

        eyes : (K, 3) the candidates' positions, world frame; when given, each hull is built on
        ``prediction - eye`` (rotation-free, as Open3D does, so the visible sets agree to the last bit).
        diameter : metres, for ``hpr_radius='release'`` (None: that of ``prediction``).
        inside : (K, N) bool ``self.in_view(cam)`` when the caller has it (None: computed here).
        """
        if self.visibility == "zbuffer":
            inside = (self.in_view(cam) if inside is None else inside) & wanted.any(axis=1, keepdims=True)
            return zbuffer_visible(self.camera, cam, inside, point_spacing(prediction), self.zbuffer_splat,
                                   self.zbuffer_tolerance)
        drawn, owner = self.hpr_subset(prediction)

        def hull(k: int) -> np.ndarray:
            radius = self.radius(cam[k], prediction if diameter is None else diameter)
            centred = cam[k, drawn] if eyes is None else prediction[drawn] - eyes[k]
            return hpr_visible(centred, radius)[owner]

        visible = np.zeros(cam.shape[:2], dtype=bool)
        scored = np.flatnonzero(wanted.any(axis=1))
        with ThreadPoolExecutor(HULL_THREADS) as pool:
            for k, seen in zip(scored, pool.map(hull, scored), strict=True):
                visible[k] = seen
        return visible

    def in_view(self, points_sensor: np.ndarray) -> np.ndarray:
        """(K, N) bool: which (K, N, 3) sensor-frame points the sensor measures (a LiDAR's laser within
        ``unobserved_radius``: a capture then observes a point that near)."""
        return self.camera.in_view(points_sensor, self.unobserved_radius)

    def hpr_subset(self, prediction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Indices (D,) of the points drawn for the hulls, and (N,) the drawn point each point takes after."""
        n = len(prediction)
        if self.hpr_points is None or n <= self.hpr_points:
            return np.arange(n), np.arange(n)
        drawn = np.sort(np.random.default_rng(self.seed).choice(n, self.hpr_points, replace=False))
        _, nearest = cKDTree(prediction[drawn]).query(prediction, k=1)
        return drawn, nearest

    def radius(self, points_camera: np.ndarray, cloud: np.ndarray | float) -> float:
        """The flip radius R for one candidate; ``cloud`` is the (N, 3) cloud or its diameter (metres)."""
        if self.hpr_radius == "release":
            diameter = cloud if np.isscalar(cloud) else np.linalg.norm(np.ptp(cloud, axis=0))
            return 100.0 * float(diameter)
        return float(np.linalg.norm(points_camera, axis=1).max()) * 10.0 ** self.hpr_exponent

    def gains_of(self, cam: np.ndarray, counted: np.ndarray) -> np.ndarray:
        """(K,) gain from the (K, N) counted mask: a count, or the distinct pixels hit."""
        if self.gain == "points":
            return counted.sum(axis=1).astype(np.float64)
        k, n = np.nonzero(counted)
        if len(k) == 0:
            return np.zeros(len(cam))
        uv = pixels(self.camera, cam[k, n])
        height, width = self.camera.image_shape
        pixel = (k * height + uv[:, 1]) * width + uv[:, 0]
        return np.bincount(np.unique(pixel) // (height * width), minlength=len(cam)).astype(np.float64)
