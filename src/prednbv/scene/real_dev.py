"""The ``real-dev`` suite: real meshes from the pinned ``robosuite`` and ``dm-control`` wheels.

For development and evaluation only: never train on these meshes. Every other mesh shipped inside a third-party
package stays held out from training, tuning and tests.

The manifest ``real_dev.yaml`` beside this file names each mesh, its source wheel (``package==version``), the mesh
files inside the wheel (several files are merged: a model split by material), its licence, the axis of the files
that points up, and the size (largest bounding-box side, metres) it is scaled to. :func:`fetch` downloads each wheel
once with ``pip download`` into the cache, reads the mesh files straight out of the wheel zip and writes one PLY per
mesh; :func:`load` brings a cached mesh into the world frame with :func:`prednbv.scene.loading.load_mesh`.

The cache is ``$PREDNBV_CACHE/real-dev`` (default ``~/.cache/prednbv/real-dev``) or the ``cache`` argument; it
holds ``wheels/`` (the downloaded wheels: copy them there to fill a cache offline) and ``meshes/`` (the PLYs).

    python -m prednbv.scene.real_dev                       # fill the cache
    python -m prednbv.scene.real_dev --gallery docs/real_dev.png
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import zipfile
from pathlib import Path
from typing import NamedTuple

import numpy as np
import trimesh
import yaml

from prednbv.errors import PredNBVError, check_choice
from prednbv.scene.loading import UP_AXES, load_mesh
from prednbv.scene.mjcf import InvalidManifest, pose_mjcf, read_entry, read_mesh

MANIFEST = Path(__file__).with_name("real_dev.yaml")
CACHE_ENV = "PREDNBV_CACHE"
SIZE_RANGE = (2.0, 40.0)
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".off", ".msh", ".skn", ".xml")
FIELDS = ("name", "kind", "source", "files", "licence", "up", "size")
OPTIONAL_FIELDS = ("joints",)


class RealDevFetchError(PredNBVError):
    """A wheel of the real-dev suite cannot be downloaded (offline, or the version is gone)."""


class RealDevMesh(NamedTuple):
    """One mesh of the suite, as the manifest describes it.

    name : unique id. kind : what it is (``legged robot``, ``bottle``, ...). source : the wheel, ``package==version``.
    files : paths inside the wheel, merged into one mesh; an MJCF file (``.xml``) stands for its visual mesh geoms,
    posed at ``joints``. licence : the wheel's licence (SPDX id). up : axis of the files that points up (``x``, ``y``
    or ``z``). size : largest bounding-box side, metres. joints : ((joint name, angle in radians or metres), ...) for
    an MJCF; joints not named stay at 0.
    """

    name: str
    kind: str
    source: str
    files: tuple[str, ...]
    licence: str
    up: str
    size: float
    joints: tuple[tuple[str, float], ...] = ()

    @property
    def package(self) -> str:
        return self.source.split("==")[0]

    @property
    def version(self) -> str:
        return self.source.split("==")[1]

    @property
    def key(self) -> str:
        """Short hash of the source and files: a cached PLY is stale when the manifest changes them."""
        text = "\n".join((self.source, *self.files, *(f"{joint}={angle!r}" for joint, angle in self.joints)))
        return hashlib.sha1(text.encode()).hexdigest()[:8]


class RealDevCase(NamedTuple):
    """What a benchmark needs of one fetched mesh: ``load_mesh(path, size=size, up=up)`` gives the target.

    name : the manifest name. kind : what it is. path : the cached PLY. size : metres. up : ``x``, ``y`` or ``z``.
    """

    name: str
    kind: str
    path: Path
    size: float
    up: str


# ---------------------------------------------------------------------------------------------------------- manifest
def parse_manifest(text: str, origin: str = "manifest") -> tuple[RealDevMesh, ...]:
    """Parse and validate the YAML manifest ``text`` (a list under ``meshes:``). Raises InvalidManifest."""
    data = yaml.safe_load(text)
    if not isinstance(data, dict) or not isinstance(data.get("meshes"), list):
        raise InvalidManifest(f"{origin}: expected a mapping with a 'meshes:' list")
    meshes = tuple(_entry(item, origin) for item in data["meshes"])
    validate_manifest(meshes, origin)
    return meshes


def validate_manifest(meshes, origin: str = "manifest") -> None:
    """Raise InvalidManifest unless names are unique and every entry has a licence, an up axis and a size in range."""
    names = [mesh.name for mesh in meshes]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise InvalidManifest(f"{origin}: names must be unique, {', '.join(duplicates)} appear more than once")
    for mesh in meshes:
        _validate_entry(mesh, origin)


def _entry(item, origin: str) -> RealDevMesh:
    keys = set(item) if isinstance(item, dict) else set()
    if not keys >= set(FIELDS) or keys - set(FIELDS) - set(OPTIONAL_FIELDS):
        got = sorted(keys) if isinstance(item, dict) else type(item).__name__
        raise InvalidManifest(f"{origin}: each entry needs the fields {', '.join(FIELDS)} (and may have "
                              f"{', '.join(OPTIONAL_FIELDS)}); got {got}")
    files = item["files"]
    files = (files,) if isinstance(files, str) else tuple(files or ())
    try:
        size = float(item["size"])
        joints = tuple(sorted((str(k), float(v)) for k, v in (item.get("joints") or {}).items()))
    except (TypeError, ValueError, AttributeError):
        raise InvalidManifest(f"{origin}: {item['name']}: size and joint angles must be numbers") from None
    return RealDevMesh(str(item["name"]), str(item["kind"]), str(item["source"]), files,
                       str(item["licence"] or ""), str(item["up"]), size, joints)


def _validate_entry(mesh: RealDevMesh, origin: str) -> None:
    where = f"{origin}: {mesh.name}"
    lo, hi = SIZE_RANGE
    if not lo <= mesh.size <= hi:
        raise InvalidManifest(f"{where}: size must be {lo:g} to {hi:g} m (an inspection size), got {mesh.size:g}")
    check_choice(f"{where}: up", mesh.up, UP_AXES, InvalidManifest)
    if not mesh.licence.strip():
        raise InvalidManifest(f"{where}: the licence is empty; give the source wheel's licence (e.g. MIT)")
    if mesh.source.count("==") != 1 or not all(mesh.source.split("==")):
        raise InvalidManifest(f"{where}: source must be 'package==version', got {mesh.source!r}")
    if not mesh.files or any(Path(f).suffix.lower() not in MESH_SUFFIXES for f in mesh.files):
        raise InvalidManifest(f"{where}: files must be mesh files ({', '.join(MESH_SUFFIXES)}), got {mesh.files}")
    if mesh.joints and not any(f.lower().endswith(".xml") for f in mesh.files):
        raise InvalidManifest(f"{where}: joints pose an MJCF, so files must hold an .xml; got {mesh.files}")


def load_manifest(path=MANIFEST) -> tuple[RealDevMesh, ...]:
    """The manifest at ``path`` (default: the shipped ``real_dev.yaml``), parsed and validated."""
    return parse_manifest(Path(path).read_text(), origin=Path(path).name)


REAL_DEV: tuple[RealDevMesh, ...] = load_manifest()


def entry(name: str, meshes=REAL_DEV) -> RealDevMesh:
    """The manifest entry called ``name``. Raises InvalidManifest for an unknown name."""
    for mesh in meshes:
        if mesh.name == name:
            return mesh
    raise InvalidManifest(f"unknown real-dev mesh {name!r}; choose one of {', '.join(m.name for m in meshes)}")


# ------------------------------------------------------------------------------------------------------------- cache
def cache_dir(cache=None) -> Path:
    """The cache folder: ``cache`` if given, else ``$PREDNBV_CACHE/real-dev``, else ``~/.cache/prednbv/real-dev``."""
    if cache is not None:
        return Path(cache).expanduser()
    root = os.environ.get(CACHE_ENV) or "~/.cache/prednbv"
    return Path(root).expanduser() / "real-dev"


def mesh_path(name: str, cache=None, meshes=REAL_DEV) -> Path:
    """Where the PLY of mesh ``name`` lies in the cache (it may not be fetched yet: see :func:`fetch`)."""
    mesh = entry(name, meshes)
    return cache_dir(cache) / "meshes" / f"{mesh.name}-{mesh.key}.ply"


def wheel_filename(source: str) -> str:
    """The wheel pip downloads for ``package==version``: ``dm_control-1.0.53-py3-none-any.whl`` for dm-control."""
    package, version = source.split("==")
    return f"{package.replace('-', '_').replace('.', '_')}-{version}-py3-none-any.whl"


# ------------------------------------------------------------------------------------------------------------- fetch
def fetch(names=None, cache=None, progress: bool = True, meshes=REAL_DEV) -> dict[str, Path]:
    """Make sure the PLYs of ``names`` (default: all) are in the cache; download each needed wheel once.

    Returns {name: path of the PLY}. A second call finds every PLY and does no work.
    Raises RealDevFetchError when a wheel is neither in ``<cache>/wheels`` nor downloadable.
    """
    chosen = [entry(name, meshes) for name in names] if names is not None else list(meshes)
    root = cache_dir(cache)
    paths = {mesh.name: mesh_path(mesh.name, root, meshes) for mesh in chosen}
    todo = [mesh for mesh in chosen if not paths[mesh.name].is_file()]
    if not todo:
        return paths
    from tqdm import tqdm

    wheels = {source: wheel(source, root, progress) for source in sorted({mesh.source for mesh in todo})}
    for mesh in tqdm(todo, desc="real-dev meshes", unit="mesh", disable=not progress):
        extract(mesh, wheels[mesh.source], paths[mesh.name])
    return paths


def suite(names=None, cache=None, progress: bool = True, meshes=REAL_DEV) -> tuple[RealDevCase, ...]:
    """The suite's meshes, fetched (see :func:`fetch`), in manifest order: one RealDevCase per mesh."""
    paths = fetch(names, cache, progress, meshes)
    return tuple(RealDevCase(m.name, m.kind, paths[m.name], m.size, m.up) for m in meshes if m.name in paths)


def wheel(source: str, cache=None, progress: bool = True) -> Path:
    """Path of the wheel ``package==version`` in ``<cache>/wheels``, downloaded with pip if it is not there yet."""
    folder = cache_dir(cache) / "wheels"
    path = folder / wheel_filename(source)
    if not path.is_file():
        _pip_download(source, folder, progress)
    if not path.is_file():
        raise RealDevFetchError(f"pip downloaded {source} but {path} is missing; {_fill_hint(source, folder)}")
    return path


def _pip_download(source: str, folder: Path, progress: bool) -> None:
    """``pip download`` into a private folder, then move the wheel in: parallel fetches never see half a wheel."""
    import tempfile

    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=folder, prefix=".download-") as private:
        command = [sys.executable, "-m", "pip", "download", source, "--no-deps", "--only-binary=:all:",
                   "--disable-pip-version-check", "--retries", "2", "-d", private]
        done = subprocess.run(command, stdout=None if progress else subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True)
        if done.returncode != 0:
            reason = _last_line(done.stderr) or f"exit status {done.returncode}"
            raise RealDevFetchError(f"cannot download {source} ({reason}); {_fill_hint(source, folder)}")
        for downloaded in Path(private).glob("*.whl"):
            downloaded.replace(folder / downloaded.name)


def _fill_hint(source: str, folder: Path) -> str:
    return (f"put {wheel_filename(source)} into {folder} (on a machine online: pip download {source} --no-deps "
            f"--only-binary=:all: -d {folder}) or set {CACHE_ENV} to a filled cache")


def _last_line(text: str) -> str:
    lines = [line.strip() for line in (text or "").splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("ERROR")]
    return (errors or lines or [""])[-1]


# ----------------------------------------------------------------------------------------------------------- extract
def extract(mesh: RealDevMesh, wheel_path, out) -> Path:
    """Read ``mesh.files`` out of the wheel zip, merge them, and write a binary PLY to ``out`` (atomically)."""
    out = Path(out)
    with zipfile.ZipFile(wheel_path) as archive:
        parts = [part for name in mesh.files for part in _parts(archive, name, mesh, wheel_path)]
    merged = trimesh.util.concatenate(parts)
    merged = trimesh.Trimesh(merged.vertices, merged.faces, process=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f"{out.name}.{os.getpid()}.part")  # one per process; the rename is atomic
    merged.export(partial, file_type="ply")
    partial.replace(out)
    return out


def _parts(archive: zipfile.ZipFile, name: str, mesh: RealDevMesh, wheel_path) -> list[trimesh.Trimesh]:
    if not name.lower().endswith(".xml"):
        return [read_mesh(archive, name, wheel_path)]
    placed = pose_mjcf(read_entry(archive, name, wheel_path), name, dict(mesh.joints))
    return [_placed(read_mesh(archive, path, wheel_path), T, scale) for path, T, scale in placed]


def _placed(part: trimesh.Trimesh, T_root_geom: np.ndarray, scale: np.ndarray) -> trimesh.Trimesh:
    """``part`` scaled per axis by ``scale`` (3,) then moved by ``T_root_geom`` (4, 4); faces flipped if mirrored."""
    faces = part.faces[:, ::-1] if np.prod(scale) < 0 else part.faces
    vertices = part.vertices * scale @ T_root_geom[:3, :3].T + T_root_geom[:3, 3]
    return trimesh.Trimesh(vertices, faces, process=False)


# -------------------------------------------------------------------------------------------------------------- load
def load(name: str, cache=None, progress: bool = True, meshes=REAL_DEV) -> trimesh.Trimesh:
    """Mesh ``name`` in the world frame (Z up, on z = 0, centred, scaled to its size), fetched if needed."""
    mesh = entry(name, meshes)
    path = fetch([name], cache, progress, meshes)[name]
    return load_mesh(path, size=mesh.size, up=mesh.up)


# ----------------------------------------------------------------------------------------------------------- gallery
def gallery_png(path, names=None, cache=None, cols: int = 5, dpi: int = 70, meshes=REAL_DEV) -> Path:
    """Render every mesh of the suite (upright, world frame, shaded) into one PNG, titled with names and sizes."""
    from prednbv.io import pyplot, save_figure

    plt = pyplot()

    names = list(names) if names is not None else [mesh.name for mesh in meshes]
    rows = -(-len(names) // cols)
    fig = plt.figure(figsize=(4.0 * cols, 3.8 * rows))
    for k, name in enumerate(names):
        _panel(fig.add_subplot(rows, cols, k + 1, projection="3d"), name, load(name, cache, meshes=meshes))
    fig.subplots_adjust(left=0, right=1, bottom=0, top=0.97, wspace=0, hspace=0.08)
    return save_figure(fig, path, dpi=dpi)


def _panel(ax, name: str, mesh: trimesh.Trimesh, max_faces: int = 40_000) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    light = np.array([0.4, -0.6, 0.7]) / np.linalg.norm([0.4, -0.6, 0.7])
    drawn = _decimated(mesh, max_faces)
    shade = 0.3 + 0.7 * np.abs(drawn.face_normals @ light)
    ax.add_collection3d(Poly3DCollection(drawn.triangles, facecolors=shade[:, None] * [[0.55, 0.65, 0.8]],
                                         edgecolors="none"))
    lo, hi = mesh.bounds
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
    ax.set_box_aspect(np.maximum(hi - lo, 0.02 * (hi - lo).max()), zoom=0.95)
    ax.view_init(elev=20, azim=-60)
    ax.set_axis_off()
    ext = mesh.extents
    ax.set_title(f"{name}: {ext[0]:.1f} x {ext[1]:.1f} x {ext[2]:.1f} m", fontsize=11, y=1.0)


def _decimated(mesh: trimesh.Trimesh, max_faces: int) -> trimesh.Trimesh:
    """At most ``max_faces`` faces (Open3D quadric decimation), for drawing only."""
    if len(mesh.faces) <= max_faces:
        return mesh
    import open3d as o3d

    o3d_mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.vertices),
                                         o3d.utility.Vector3iVector(mesh.faces))
    small = o3d_mesh.simplify_quadric_decimation(max_faces)
    return trimesh.Trimesh(np.asarray(small.vertices), np.asarray(small.triangles), process=False)


def main(argv=None) -> int:
    """Fill the cache (``--cache``), optionally render the gallery (``--gallery PATH``)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m prednbv.scene.real_dev", description=main.__doc__)
    parser.add_argument("--cache", default=None, help=f"cache folder (default ${CACHE_ENV}/real-dev)")
    parser.add_argument("--gallery", default=None, help="also write a PNG of every mesh here")
    parser.add_argument("names", nargs="*", help="meshes to fetch (default: all)")
    args = parser.parse_args(argv)
    try:
        paths = fetch(args.names or None, args.cache)
        if args.gallery:
            gallery_png(args.gallery, args.names or None, args.cache)
    except PredNBVError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(paths)} meshes in {cache_dir(args.cache) / 'meshes'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
