"""Generating a dataset: one job per object (a procedural seed or a mesh file), run in processes, written in the PCN
layout with its category file, families and spec."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np
import trimesh

from prednbv.errors import DatasetError
from prednbv.training.data import (
    SPLITS,
    TAXONOMY_BASE,
    DataSpec,
    ObjectRecord,
    object_clouds,
    split_of,
    write_category_file,
    write_object,
)


@dataclass(frozen=True)
class Job:
    """One object to generate: a mesh source and where the object goes."""

    root: str
    split: str
    taxonomy_id: str
    model_id: str
    seed: np.random.SeedSequence
    spec: DataSpec
    mesh_class: str | None = None
    """Procedural class to generate (with :func:`prednbv.objects.generate`), or None to load ``mesh_path``."""
    mesh_path: str | None = None
    """A mesh file or ShapeNetCore model folder, loaded with ``up``."""
    up: str = "z"
    extra: dict = field(default_factory=dict)
    family: str | None = None
    """Sub-family to pin (``'classic'``), or None to draw it from the object's seed."""


def job_mesh(job: Job, rng: np.random.Generator) -> tuple[trimesh.Trimesh, str]:
    """The mesh of a job and its sub-family ('' if none): a procedural object drawn from ``rng`` or a loaded file."""
    if job.mesh_class is not None:
        from prednbv import objects

        mesh, params = objects.generate_with_params(job.mesh_class, rng, family=job.family)
        return mesh, getattr(params, "family", "")
    from prednbv.scene.loading import load_mesh

    return load_mesh(job.mesh_path, up=job.up), ""


def run_job(job: Job) -> ObjectRecord | str:
    """Generate and write one object. Returns its record, or an error message when it cannot be observed."""
    try:
        mesh_rng, view_rng = (np.random.default_rng(s) for s in job.seed.spawn(2))
        mesh, family = job_mesh(job, mesh_rng)
        complete, camera, lidar = object_clouds(mesh, job.spec, view_rng)
    except DatasetError as exc:
        return f"{job.taxonomy_id}/{job.model_id}: {exc}"
    return write_object(Path(job.root), job.split, job.taxonomy_id, job.model_id, complete, camera, lidar,
                        job.spec.binary, family)


def procedural_jobs(root, spec: DataSpec) -> tuple[list[Job], list[tuple[str, str]]]:
    """One job per procedural object, and the (taxonomy_id, class name) list, in class order."""
    from prednbv import objects

    classes = spec.classes or objects.CLASSES
    for name in classes:
        objects.module(name)  # raises InvalidSceneConfig naming the known classes
    jobs, taxonomies = [], []
    class_seeds = np.random.SeedSequence(spec.seed).spawn(len(objects.CLASSES))
    for name in classes:
        tid = f"{TAXONOMY_BASE + objects.CLASSES.index(name)}"
        taxonomies.append((tid, name))
        seeds = class_seeds[objects.CLASSES.index(name)].spawn(spec.objects_per_class)
        family = "classic" if spec.families == "classic" and "classic" in objects.families(name) else None
        for i, seed in enumerate(seeds):
            split = split_of(i, spec.objects_per_class, spec.split_fractions)
            jobs.append(Job(str(root), split, tid, f"{name}_{i:05d}", seed, spec, mesh_class=name, family=family))
    return jobs, taxonomies


def mesh_folder_jobs(root, source, spec: DataSpec, up: str = "y") -> tuple[list[Job], list[tuple[str, str]]]:
    """Jobs for a ShapeNetCore-style tree ``source/<synset>/<model_id>/models/model_normalized.obj``.

    Also accepts ``source/<class>/<name>.(obj|ply|stl|off|glb)``. Objects are split per synset with
    ``spec.split_fractions`` in sorted model order; the synset folder name is the taxonomy id and name.
    """
    source = Path(source)
    if not source.is_dir():
        raise DatasetError(f"{source}: no such folder; expected a ShapeNetCore tree <synset>/<model_id>/models/...")
    jobs, taxonomies = [], []
    synsets = sorted(p for p in source.iterdir() if p.is_dir())
    seeds = np.random.SeedSequence(spec.seed).spawn(max(len(synsets), 1))
    for synset, seed in zip(synsets, seeds, strict=False):
        models = sorted(p for p in synset.iterdir() if p.is_dir() or p.suffix.lower() in MESH_SUFFIXES)
        if not models:
            continue
        taxonomies.append((synset.name, synset.name))
        for i, (model, s) in enumerate(zip(models, seed.spawn(len(models)), strict=True)):
            split = split_of(i, len(models), spec.split_fractions) if len(models) >= 3 else "train"
            jobs.append(Job(str(root), split, synset.name, model.stem, s, spec, mesh_path=str(model), up=up))
    if not jobs:
        raise DatasetError(f"{source}: found no model folders or mesh files under its class folders")
    return jobs, taxonomies


MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")


class GenerationReport(NamedTuple):
    """What :func:`make_dataset` wrote: records of written objects, messages of skipped ones, the category file."""

    records: list[ObjectRecord]
    skipped: list[str]
    category_file: Path
    seconds: float


def run_jobs(jobs: Sequence[Job], processes: int = 1, progress: bool = True) -> list[ObjectRecord | str]:
    """Run jobs in order, over ``processes`` worker processes (spawned) when > 1, with a tqdm bar."""
    from tqdm import tqdm

    bar = tqdm(total=len(jobs), desc="objects", unit="obj", disable=not progress, dynamic_ncols=True)
    results = []
    if processes <= 1:
        for job in jobs:
            results.append(run_job(job))
            bar.update()
    else:
        import multiprocessing as mp

        with mp.get_context("spawn").Pool(processes) as pool:
            for result in pool.imap(run_job, jobs, chunksize=1):
                results.append(result)
                bar.update()
    bar.close()
    return results


def make_dataset(root, spec: DataSpec | None = None, processes: int = 1, progress: bool = True,
                 jobs: tuple[list[Job], list[tuple[str, str]]] | None = None,
                 on_object: Callable[[ObjectRecord | str], None] | None = None) -> GenerationReport:
    """Generate a completion dataset in the PCN layout under ``root``.

    Parameters
    ----------
    root : path
        Output folder (created).
    spec : DataSpec
        What to generate; default ``DataSpec()`` (all procedural classes).
    processes : int
        Worker processes (``spawn``); 1 runs in this process.
    progress : bool
        Show a tqdm bar.
    jobs : (jobs, taxonomies), optional
        Pre-built jobs (e.g. :func:`mesh_folder_jobs`); default :func:`procedural_jobs`.

    Returns
    -------
    GenerationReport
        Objects that could not be observed from enough viewpoints are skipped and listed, not written.
    """
    import time

    spec = spec or DataSpec()
    start = time.perf_counter()
    job_list, taxonomies = jobs if jobs is not None else procedural_jobs(root, spec)
    results = run_jobs(job_list, processes, progress)
    records = [r for r in results if isinstance(r, ObjectRecord)]
    skipped = [r for r in results if isinstance(r, str)]
    splits = {tid: {s: [] for s in SPLITS} for tid, _ in taxonomies}
    for rec in records:
        splits[rec.taxonomy_id][rec.split].append(rec.model_id)
    path = write_category_file(root, taxonomies, splits)
    write_spec(root, spec)
    write_families(root, records)
    return GenerationReport(records, skipped, path, time.perf_counter() - start)


def write_families(root, records: Sequence[ObjectRecord]) -> Path | None:
    """Write ``root/families.json`` ({model_id: family}, sorted) for the objects that have a sub-family."""
    families = {r.model_id: r.family for r in sorted(records, key=lambda r: r.model_id) if r.family}
    if not families:
        return None
    path = Path(root) / "families.json"
    path.write_text(json.dumps(families, indent=0))
    return path


def write_spec(root, spec: DataSpec) -> Path:
    """Record the generation spec beside the data (``root/dataspec.json``) so the data can be regenerated."""
    path = Path(root) / "dataspec.json"
    path.write_text(json.dumps(asdict(spec), indent=1))
    return path
