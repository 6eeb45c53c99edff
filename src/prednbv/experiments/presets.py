"""Named suites: sets of object instances, the planners compared on them and the settings they share.

One registry, :data:`SUITES`: ``demo`` (the airplane at the airport: Pred-NBV, its tour, frontier and the paper's
Pred-NBV), ``paper20`` (the paper's 20 objects, of the classes' ``classic`` families, as before families
existed), ``real-dev`` (real meshes from the robosuite and dm-control wheels, for development and evaluation: never
trained on) and ``tiny`` (two small objects, for tests), and paper20 and real-dev with a LiDAR (``-lidar``), a noisy
camera (``-noisy``) and a noisy LiDAR (``-lidar-noisy``). :func:`mesh_folder_suite` makes one from a folder of mesh
files.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable

from prednbv.errors import ConfigError, InputFileError
from prednbv.experiments.config import Experiment, PlannerConfig, SceneConfig, SensorConfig, planner_takes
from prednbv.limits import MAX_SEEDS, check_count, check_seed
from prednbv.planning import SUITE_PLANNERS
from prednbv.planning.episode import EpisodeConfig


@dataclass(frozen=True)
class Suite:
    """Object instances × planners × seeds, and the settings they share."""

    scenes: Callable[[], tuple[SceneConfig, ...]]
    """Returns the object instances (a function, so that a suite of downloaded meshes fetches them on first use)."""
    planners: tuple[str, ...] = SUITE_PLANNERS
    """The planners compared by default."""
    sensor: SensorConfig = SensorConfig()
    """The sensor (a depth camera by default; a LiDAR, noise and pose error in the ``-lidar`` and ``-noisy``
    suites)."""
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    """The episode settings (its seed is replaced by each run's)."""
    description: str = ""
    """One line for help texts and reports."""

    def experiments(self, planners=None, seeds=1, options=(), checkpoint=None, camera=None,
                    max_steps=None, scene_changes=None, sensor=None, team=None) -> list[Experiment]:
        """Every episode to run, object instances outermost (a partial run covers whole objects), then seeds,
        then planners. ``seeds``: a count (seeds 0..N-1) or the seeds themselves. Each of ``options`` (and a
        ``checkpoint``) goes to the planners that take it (:func:`~prednbv.experiments.config.planner_takes`), as
        ``prednbv run`` would give it them; one no chosen planner takes is a ConfigError. ``scene_changes`` (e.g.
        ``{"obstacles": 0}``) go to every scene. ``sensor``: a :class:`SensorConfig` instead of the suite's (its
        ``camera`` still set by ``camera``). ``team``: the :class:`~prednbv.planning.episode.EpisodeConfig` team
        fields (and ``look_ahead``) of every episode (``{"agents": 2, "selection": "independent"}``; None: a single
        agent)."""
        from prednbv.planning import planner_spec

        sensor = self.sensor if sensor is None else sensor
        sensor = sensor if camera is None else replace(sensor, camera=tuple(camera))
        episode = self.episode if max_steps is None else replace(self.episode, max_steps=max_steps)
        episode = replace(episode, **(team or {}))
        planners = list(dict.fromkeys(planners or self.planners))
        for key, _ in options:
            if not any(planner_takes(p, key) for p in planners):
                raise ConfigError(f"no chosen planner ({', '.join(planners)}) takes option {key!r}")
        predicting = [p for p in planners if planner_spec(p).needs == "completer"]
        if checkpoint is not None and not predicting:
            raise ConfigError(f"no chosen planner ({', '.join(planners)}) predicts with a completer: --checkpoint "
                              "is read by prednbv and prednbv-paper only")
        configs = {p: PlannerConfig(p, tuple((k, v) for k, v in options if planner_takes(p, k)),
                                    checkpoint if p in predicting else None) for p in planners}
        scenes = [replace(scene, **(scene_changes or {})) for scene in self.scenes()]
        seeds = range(check_count("seeds", seeds, MAX_SEEDS)) if isinstance(seeds, numbers.Integral) else \
            [check_seed("seed", s) for s in seeds]
        return [Experiment(scene, configs[p], sensor, replace(episode, seed=seed))
                for scene in scenes for seed in seeds for p in planners]


def _paper20() -> tuple[SceneConfig, ...]:
    counts = {"airplane": 5, "rocket": 5, "tower": 5, "train": 2, "watercraft": 3}
    return tuple(SceneConfig(object_class=cls, obstacles="airport" if cls == "airplane" else 2, seed=k,
                             family="classic") for cls, n in counts.items() for k in range(n))


def _real_dev() -> tuple[SceneConfig, ...]:
    from prednbv.scene import real_dev

    paths = real_dev.fetch()
    return tuple(SceneConfig(mesh=str(paths[m.name]), size=m.size, up=m.up, obstacles=0, name=m.name,
                             category=m.kind) for m in real_dev.REAL_DEV)


_TINY_EPISODE = EpisodeConfig(max_steps=2, surface_samples=500, map_resolution=0.5, max_free_range=6.0, plan_time=0.2)

SUITES: dict[str, Suite] = {
    "demo": Suite(lambda: (SceneConfig(object_class="airplane", obstacles="airport", seed=0, family="classic",
                                       name="airplane-0-airport"),),
                  planners=("prednbv", "prednbv-tour", "frontier", "prednbv-paper"),
                  episode=EpisodeConfig(max_steps=15),
                  description="an airplane beside a hangar and a control tower (the paper's Fig. 1)"),
    "paper20": Suite(_paper20, description="the paper's 20 objects: 5 airplanes (airport), 5 rockets, 5 towers, "
                                           "2 trains, 3 watercraft, two obstacles each"),
    "real-dev": Suite(_real_dev, description="real meshes from the robosuite and dm-control wheels (development "
                                             "and evaluation only, never training)"),
    "tiny": Suite(lambda: (SceneConfig(object_class="rocket", size=10.0, seed=0, family="classic"),
                           SceneConfig(object_class="tower", size=10.0, obstacles=1, seed=1, family="classic")),
                  sensor=SensorConfig((32, 24)), episode=_TINY_EPISODE, description="two small objects, for tests"),
}
"""Every named suite."""

LIDAR = SensorConfig(kind="lidar")
"""A Velodyne VLP-16 held level: 16 channels over ±15°, 0.2° azimuth steps, 0.5 to 100 m."""
NOISY = dict(range_noise=0.01, dropout=0.05, pose_error=(0.1, 1.0))
"""A real UAV's captures: 1 % range noise, 5 % dropout, 0.1 m and 1° pose error (standard deviations)."""


def _sensor_variants(name: str) -> dict[str, Suite]:
    """Suite ``name`` with a LiDAR, a noisy camera and a noisy LiDAR."""
    base, noise = SUITES[name], "1 % range noise, 5 % dropout, 0.1 m and 1° pose error"
    return {f"{name}-lidar": replace(base, sensor=LIDAR, description=f"{base.description}; a VLP-16 LiDAR"),
            f"{name}-noisy": replace(base, sensor=replace(base.sensor, **NOISY),
                                     description=f"{base.description}; a camera with {noise}"),
            f"{name}-lidar-noisy": replace(base, sensor=replace(LIDAR, **NOISY),
                                           description=f"{base.description}; a VLP-16 LiDAR with {noise}")}


SUITES.update(_sensor_variants("paper20"))
SUITES.update(_sensor_variants("real-dev"))


def suite(name: str) -> Suite:
    """The suite called ``name``; ConfigError naming the known ones otherwise."""
    if name not in SUITES:
        raise ConfigError(f"unknown suite {name!r}; choose one of {', '.join(SUITES)} or pass --meshes DIR")
    return SUITES[name]


def mesh_folder_suite(folder, size: float | None = None, up: str = "z", obstacles: int | str = 0) -> Suite:
    """A suite of every mesh file under ``folder``; a sub-folder's name is its files' class ('mesh' at the top)."""
    meshes = mesh_folder(Path(folder))
    scenes = tuple(SceneConfig(mesh=str(path), size=size, up=up, obstacles=obstacles, name=name, category=cls)
                   for cls, path, name in meshes)
    return Suite(lambda: scenes, description=f"meshes in {folder}")


def mesh_folder(folder: Path) -> list[tuple[str, Path, str]]:
    """(class, path, object name) of every mesh file under ``folder``."""
    from prednbv.scene.loading import MESH_FORMATS

    if not folder.is_dir():
        raise InputFileError(f"{folder}: no such folder; --meshes needs a folder of mesh files")
    paths = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in MESH_FORMATS)
    if not paths:
        raise InputFileError(f"{folder}: holds no mesh files ({', '.join(MESH_FORMATS)})")
    out = []
    for p in paths:
        rel = p.relative_to(folder)
        cls = rel.parts[0] if len(rel.parts) > 1 else "mesh"
        out.append((cls, p, "_".join(rel.with_suffix("").parts)))
    return out
