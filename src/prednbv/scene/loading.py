"""Loading target meshes from files: OBJ, PLY, STL, OFF, GLB/GLTF and ShapeNetCore model folders.

Every mesh is brought into the world convention: metres, Z up, resting on z = 0 and centred over the origin.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from prednbv.errors import InputFileError, InvalidMesh, InvalidSceneConfig, check_choice
from prednbv.io import display

MESH_FORMATS = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
SHAPENET_MODEL = Path("models") / "model_normalized.obj"
UP_AXES = ("x", "y", "z")


def load_mesh(path, size: float | None = None, up: str = "z") -> trimesh.Trimesh:
    """Load a mesh file or a ShapeNetCore model folder into the world frame.

    path : a mesh file, or a folder holding ``models/model_normalized.obj`` (``<synset>/<model_id>``).
    size : if given, rescale so the largest side of the bounding box is ``size`` metres.
    up : which axis of the file points up; ShapeNet models are Y-up (``up="y"``).
    Returns a mesh with (V, 3) float64 vertices, Z up, min z = 0, x-y bounding-box centre at the origin.
    """
    path = _resolve(Path(path))
    shown = display(path)
    try:
        loaded = _read(path)
    except Exception as exc:  # trimesh raises many exception types for corrupt files
        raise InputFileError(f"{shown}: cannot read the mesh ({type(exc).__name__}: {display(exc)})") from None
    if not isinstance(loaded, trimesh.Trimesh):
        raise InvalidMesh(f"{shown}: the file holds no triangles")
    return normalize_mesh(loaded, size=size, up=up, name=shown)


def _read(path: Path):
    """trimesh's reading of ``path``'s bytes, so the file name never reaches trimesh (it encodes names as UTF-8
    and fails on one that is not); files beside it (OBJ materials, glTF buffers) come through a resolver."""
    import io

    from trimesh.resolvers import FilePathResolver

    resolver = FilePathResolver(path.parent)
    resolver.file_name = display(path.name)  # what an OBJ's geometry is named after; only a label
    return trimesh.load(io.BytesIO(path.read_bytes()), file_type=path.suffix.lower().lstrip("."), force="mesh",
                        process=False, resolver=resolver)


def normalize_mesh(mesh: trimesh.Trimesh, size: float | None = None, up: str = "z", name: str = "mesh"):
    """Validate ``mesh``, rotate ``up`` onto +Z, rescale to ``size`` and place it on the ground at the origin."""
    validate_mesh(mesh, name)
    check_choice("up axis", up, UP_AXES, InvalidSceneConfig)
    if size is not None and not (np.isfinite(size) and size > 0):
        raise InvalidSceneConfig(f"--size must be a positive number of metres, got {size}")
    mesh = mesh.copy()
    mesh.apply_transform(_up_to_z(up))
    extent = mesh.extents.max()
    if size is not None:
        mesh.apply_scale(size / extent)
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return mesh


def validate_mesh(mesh: trimesh.Trimesh, name: str = "mesh") -> None:
    """Raise InvalidMesh if ``mesh`` has no faces, non-finite vertices or zero extent."""
    if len(mesh.faces) == 0 or len(mesh.vertices) == 0:
        raise InvalidMesh(f"{name}: the mesh is empty (no triangles)")
    if not np.isfinite(mesh.vertices).all():
        raise InvalidMesh(f"{name}: the mesh has NaN or inf vertices; every vertex must be finite")
    if mesh.faces.max() >= len(mesh.vertices):
        raise InvalidMesh(f"{name}: faces index vertices that do not exist")
    if not mesh.extents.max() > 0:
        raise InvalidMesh(f"{name}: the mesh has zero size (all vertices in one spot)")


def _resolve(path: Path) -> Path:
    if path.is_dir():
        model = path / SHAPENET_MODEL
        if not model.is_file():
            raise InputFileError(f"{path}: a folder must be a ShapeNetCore model holding {SHAPENET_MODEL}")
        return model
    if not path.is_file():
        raise InputFileError(f"{path}: no such file")
    if path.suffix.lower() not in MESH_FORMATS:
        raise InputFileError(f"{path}: unknown mesh extension {path.suffix!r}; use one of {', '.join(MESH_FORMATS)}")
    return path


def _up_to_z(up: str) -> np.ndarray:
    """Rotation (4, 4) taking the file's ``up`` axis to +Z, keeping the frame right-handed."""
    T = np.eye(4)
    if up == "y":  # (x, y, z) -> (x, -z, y): a Y-up file's +Y becomes +Z
        T[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    elif up == "x":  # +X becomes +Z
        T[:3, :3] = [[0, 0, -1], [0, 1, 0], [1, 0, 0]]
    return T
