"""A completion dataset rendered from meshes with the project's own sensors, written in the PCN layout.

Per object: a complete cloud of ``complete_points`` (16384, as PCN) samples drawn uniformly by area on the surface,
``camera_views`` partial clouds seen by a :class:`~prednbv.sensors.DepthCamera` from random viewpoints around it (PCN
renders 8 views at 160x120) and ``lidar_views`` sparse partial clouds seen by a 16-channel
:class:`~prednbv.sensors.Lidar` (the paper's real-data sensor is a Velodyne).

Layout (the PCN dataset's, read unchanged by :class:`~prednbv.training.datasets.PCNDataset`)::

    root/PCN.json                                   [{taxonomy_id, taxonomy_name, train: [...], val, test}, ...]
    root/{split}/complete/{taxonomy_id}/{model}.pcd              (16384, 3)
    root/{split}/partial/{taxonomy_id}/{model}/00.pcd ... 07.pcd     depth camera
    root/{split}/partial_lidar/{taxonomy_id}/{model}/00.pcd ...      LiDAR
    root/families.json                              {model_id: family} of procedural objects with sub-families
    root/dataspec.json                              the DataSpec (generation parameters, sensor noise included)

Every split holds all views (PCN's own val/test hold only ``00.pcd``; the loader reads only that one there, as
the official code does). Splits are drawn by object, never by view. Procedural objects draw their sub-family
(:func:`prednbv.objects.families`) from their own seed unless ``DataSpec.families`` pins the classic ones.

Sensor noise (``camera_noise``, ``lidar_noise``: range standard deviation in metres and dropout probability, the
sensors' own :class:`~prednbv.sensors.Noise` model) is applied at the object's real scale, before normalisation;
the complete cloud is always noise-free (it is the ground truth).

Normalisation (the frame every file is written in): the complete cloud's centroid is moved to the origin and the
cloud is scaled so its farthest point is at distance 1 -- ShapeNet-55's ``pc_norm``, the unit-sphere frame the
paper's Table I was measured in (PCN itself inherits ShapeNetCore v1's bounding-box-diagonal-1 scale, about half
of this). The partial clouds of an object are written in the frame of its complete cloud, so a loader sees
them where they lie on the object, exactly as in PCN.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
import trimesh

from prednbv.errors import ConfigError, DatasetError, check_choice
from prednbv.geometry import look_at_many
from prednbv.io import write_points

SPLITS = ("train", "val", "test")
CAMERA_DIR = "partial"
LIDAR_DIR = "partial_lidar"
#: Synthetic 8-digit taxonomy ids (ShapeNet synsets start with 0 or 1 and never with 9).
TAXONOMY_BASE = 90000000


# ------------------------------------------------------------------------------------------------------------------
# Specification
# ------------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DataSpec:
    """What to generate.

    The shipped v1 dataset (``scripts/train_pointr_c.sh``) is the eight original classes with
    ``families='classic'`` and the script's counts; the defaults draw every class and family.
    """

    classes: tuple[str, ...] = ()
    """Object classes (names of :data:`prednbv.objects.CLASSES`); empty means all of them."""
    families: str = "all"
    """'all': each procedural object draws its sub-family from its seed; 'classic': the original eight classes keep
    their pre-family generators (family 'classic'; classes without one still draw theirs)."""
    objects_per_class: int = 150
    """Objects generated per class, split by object into train/val/test."""
    split_fractions: tuple[float, float, float] = (0.8, 0.1, 0.1)
    """Fractions of each class's objects in train, val and test (at least one val and one test object)."""
    complete_points: int = 16384
    """Points in each complete cloud (PCN: 16384; the loader asserts this number)."""
    camera_views: int = 8
    """Depth-camera partial views per object (PCN: 8)."""
    lidar_views: int = 4
    """LiDAR partial views per object, written under ``partial_lidar`` (0 for none)."""
    width: int = 160
    """Depth-image width in pixels (PCN renders 160x120)."""
    height: int = 120
    """Depth-image height in pixels."""
    fov_deg: float = 90.0
    """Horizontal field of view of the depth camera, degrees."""
    camera_distance: tuple[float, float] = (1.8, 3.0)
    """Camera distance from the object centre, in multiples of the object's bounding radius (uniform draw)."""
    lidar_distance: tuple[float, float] = (1.5, 3.0)
    """LiDAR distance from the object centre, in bounding radii."""
    elevation_deg: tuple[float, float] = (-20.0, 60.0)
    """Viewpoint elevation above the object centre's horizontal plane, degrees (uniform draw; azimuth uniform)."""
    lidar_channels: int = 16
    """LiDAR channels (VLP-16)."""
    lidar_azimuth_step_deg: float = 0.2
    """LiDAR azimuth resolution, degrees (VLP-16 at 10 Hz: 0.2)."""
    min_partial_points: int = 128
    """A camera view with fewer target points is redrawn (up to ``max_view_tries`` times in all)."""
    min_lidar_points: int = 48
    """A LiDAR view with fewer target points is redrawn (thin objects cross few of its 16 scan lines)."""
    max_view_tries: int = 40
    """Viewpoints drawn per object before it is rejected as unobservable."""
    seed: int = 0
    """Root seed: each (class, object) gets its own child of ``SeedSequence(seed)``."""
    binary: bool = True
    """Write ``DATA binary`` PCD (else ascii)."""
    camera_noise: tuple[float, float] = (0.0, 0.0)
    """Depth-camera noise: (range standard deviation in metres along each ray, dropout probability in [0, 1));
    (0, 0) for none. A RealSense-like camera at a few metres: about (0.01, 0.02)."""
    lidar_noise: tuple[float, float] = (0.0, 0.0)
    """LiDAR noise: (range standard deviation in metres, dropout probability); (0, 0) for none. VLP-16: about
    (0.03, 0.05)."""

    def __post_init__(self):
        from prednbv.limits import MAX_OBJECTS_PER_CLASS, MAX_POINTS, check_count, check_rays, check_seed

        check_count("objects_per_class (--objects-per-class)", self.objects_per_class, MAX_OBJECTS_PER_CLASS, low=3,
                    why="at least one per split")
        check_seed("seed (--data-seed)", self.seed)
        check_count("min_partial_points (--min-view-points)", self.min_partial_points, MAX_POINTS, low=0)
        check_count("complete_points", self.complete_points, MAX_POINTS)
        for name in ("camera_views", "lidar_views"):
            check_count(f"{name} (--{name.replace('_', '-')})", getattr(self, name), self.max_view_tries,
                        low=0, why=f"views are drawn from max_view_tries {self.max_view_tries}")
        check_rays("resolution (--resolution)", self.width, self.height)
        if self.complete_points < 1 or self.camera_views < 1 or self.lidar_views < 0:
            raise ConfigError("need complete_points >= 1, camera_views >= 1 and lidar_views >= 0, got "
                              f"{self.complete_points}, {self.camera_views}, {self.lidar_views}")
        if len(self.split_fractions) != 3 or min(self.split_fractions) < 0 or sum(self.split_fractions) <= 0:
            raise ConfigError(f"split_fractions must be three non-negative numbers, got {self.split_fractions}")
        for name in ("camera_distance", "lidar_distance"):
            lo, hi = getattr(self, name)
            if not 1.0 < lo <= hi:
                raise ConfigError(f"{name} must satisfy 1 < low <= high (bounding radii), got {(lo, hi)}")
        check_choice("families", self.families, ("all", "classic"))
        for name in ("camera_noise", "lidar_noise"):
            noise = getattr(self, name)
            if len(noise) != 2 or not (np.isfinite(noise[0]) and noise[0] >= 0 and 0 <= noise[1] < 1):
                raise ConfigError(f"{name} must be (range_std >= 0 metres, 0 <= dropout < 1), got {tuple(noise)}")

    def noise(self, sensor: str):
        """The :class:`~prednbv.sensors.Noise` of ``sensor`` ('camera' or 'lidar')."""
        from prednbv.sensors import Noise

        std, dropout = self.camera_noise if sensor == "camera" else self.lidar_noise
        return Noise(range_std=float(std), dropout=float(dropout))

    def sensor(self, kind: str):
        """The data's depth camera or LiDAR (``kind`` 'camera' or 'lidar'): resolution, field of view and noise."""
        from prednbv.sensors import DepthCamera, Lidar

        if kind == "camera":
            return DepthCamera(self.width, self.height, self.fov_deg, min_range=1e-3, max_range=1e9,
                               noise=self.noise("camera"))
        if kind == "lidar":
            return Lidar(self.lidar_channels, azimuth_step_deg=self.lidar_azimuth_step_deg, min_range=1e-3,
                         max_range=1e9, noise=self.noise("lidar"))
        raise ConfigError(f"unknown sensor {kind!r}; choose from camera, lidar")


class ObjectRecord(NamedTuple):
    """One generated object: where it went and how many points each view kept."""

    split: str
    taxonomy_id: str
    model_id: str
    camera_points: tuple[int, ...]
    lidar_points: tuple[int, ...]
    family: str = ""
    """The procedural object's sub-family ('' for loaded meshes and classes without families)."""


# ------------------------------------------------------------------------------------------------------------------
# Geometry of one object
# ------------------------------------------------------------------------------------------------------------------


def pc_norm(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """ShapeNet-55's normalisation: subtract the centroid, divide by the largest norm.

    Parameters
    ----------
    points : (N, 3) float

    Returns
    -------
    normalised : (N, 3) float64, inside the unit sphere
    centre : (3,) float64, the centroid
    scale : float, the largest distance from the centroid (1.0 for a single point)
    """
    points = np.asarray(points, dtype=np.float64)
    centre = points.mean(axis=0)
    scale = float(np.linalg.norm(points - centre, axis=1).max())
    scale = scale if scale > 0 else 1.0
    return (points - centre) / scale, centre, scale


def random_eyes(rng: np.random.Generator, count: int, center: np.ndarray, radius: float,
                distance: tuple[float, float], elevation_deg: tuple[float, float]) -> np.ndarray:
    """(count, 3) viewpoints around ``center``: uniform azimuth, elevation and distance (in bounding radii)."""
    azimuth = rng.uniform(0.0, 2 * np.pi, count)
    elevation = np.radians(rng.uniform(*elevation_deg, count))
    dist = radius * rng.uniform(*distance, count)
    direction = np.stack([np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth),
                          np.sin(elevation)], axis=1)
    return center + dist[:, None] * direction


def render_partials(scene, sensor, rng: np.random.Generator, count: int, distance: tuple[float, float],
                    spec: DataSpec, min_points: int) -> list[np.ndarray]:
    """``count`` partial target clouds (world frame) with at least ``min_points`` points each.

    Raises
    ------
    DatasetError
        The object was seen well from fewer than ``count`` of ``spec.max_view_tries`` viewpoints.
    """
    eyes = random_eyes(rng, spec.max_view_tries, scene.target_center, scene.target_radius, distance,
                       spec.elevation_deg)
    poses = look_at_many(eyes, scene.target_center)
    views = []
    for T_world_sensor in poses:
        points = sensor.capture(scene, T_world_sensor, rng).target_points  # rng is used only by a noisy sensor
        if len(points) >= min_points:
            views.append(points)
        if len(views) == count:
            return views
    raise DatasetError(f"only {len(views)} of {spec.max_view_tries} viewpoints of a {type(sensor).__name__} saw at "
                       f"least {min_points} target points; need {count} (it covers too few pixels: raise the "
                       "resolution or lower min_partial_points)")


def object_clouds(mesh: trimesh.Trimesh, spec: DataSpec, rng: np.random.Generator):
    """Complete and partial clouds of one mesh, all in the complete cloud's ``pc_norm`` frame.

    Returns
    -------
    complete : (complete_points, 3) float64
    camera : list of (P_i, 3) float64, ``spec.camera_views`` of them
    lidar : list of (L_i, 3) float64, ``spec.lidar_views`` of them
    """
    from prednbv.scene.scene import Scene

    scene = Scene(mesh, name="object")
    surface, _ = trimesh.sample.sample_surface(mesh, spec.complete_points, seed=int(rng.integers(2**31)))
    complete, centre, scale = pc_norm(surface)
    camera, lidar = spec.sensor("camera"), spec.sensor("lidar")
    partial = render_partials(scene, camera, rng, spec.camera_views, spec.camera_distance, spec,
                              spec.min_partial_points)
    sparse = (render_partials(scene, lidar, rng, spec.lidar_views, spec.lidar_distance, spec, spec.min_lidar_points)
              if spec.lidar_views else [])
    return complete, [(p - centre) / scale for p in partial], [(p - centre) / scale for p in sparse]


# ------------------------------------------------------------------------------------------------------------------
# Writing
# ------------------------------------------------------------------------------------------------------------------


def partial_path(root: Path, split: str, taxonomy_id: str, model_id: str, view: int, kind: str = CAMERA_DIR) -> Path:
    """``root/{split}/{kind}/{taxonomy_id}/{model_id}/{view:02d}.pcd``."""
    return Path(root) / split / kind / taxonomy_id / model_id / f"{view:02d}.pcd"


def complete_path(root: Path, split: str, taxonomy_id: str, model_id: str) -> Path:
    """``root/{split}/complete/{taxonomy_id}/{model_id}.pcd``."""
    return Path(root) / split / "complete" / taxonomy_id / f"{model_id}.pcd"


def write_object(root: Path, split: str, taxonomy_id: str, model_id: str, complete: np.ndarray,
                 camera: Sequence[np.ndarray], lidar: Sequence[np.ndarray], binary: bool = True,
                 family: str = "") -> ObjectRecord:
    """Write one object's clouds in the PCN layout; the complete cloud last, so its presence marks a whole object."""
    for kind, views in ((CAMERA_DIR, camera), (LIDAR_DIR, lidar)):
        for view, points in enumerate(views):
            write_points(partial_path(root, split, taxonomy_id, model_id, view, kind), points, binary=binary)
    write_points(complete_path(root, split, taxonomy_id, model_id), complete, binary=binary)
    return ObjectRecord(split, taxonomy_id, model_id, tuple(map(len, camera)), tuple(map(len, lidar)), family)


def split_of(index: int, count: int, fractions: Sequence[float]) -> str:
    """Split of object ``index`` of ``count``: the last objects of a class go to test, the ones before to val.

    At least one object goes to val and one to test whenever their fraction is positive.
    """
    total = float(sum(fractions))
    n_test = max(int(round(count * fractions[2] / total)), 1 if fractions[2] > 0 else 0)
    n_val = max(int(round(count * fractions[1] / total)), 1 if fractions[1] > 0 else 0)
    if index >= count - n_test:
        return "test"
    return "val" if index >= count - n_test - n_val else "train"


def write_category_file(root: Path, taxonomies: Sequence[tuple[str, str]],
                        splits: dict[str, dict[str, list[str]]]) -> Path:
    """Write ``root/PCN.json``: ``[{taxonomy_id, taxonomy_name, train, val, test}]`` with sorted model ids."""
    entries = [{"taxonomy_id": tid, "taxonomy_name": name,
                **{split: sorted(splits[tid][split]) for split in SPLITS}} for tid, name in taxonomies]
    path = Path(root) / "PCN.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(".PCN.json.tmp")
    tmp.write_text(json.dumps(entries, indent=1))
    os.replace(tmp, path)
    return path
