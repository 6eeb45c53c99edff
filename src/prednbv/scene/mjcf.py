"""MuJoCo models read without MuJoCo: the binary .msh and .skn mesh formats and an MJCF body tree posed into world-
frame geoms (defaults, joints at the manifest's angles)."""

from __future__ import annotations

import io
import struct
import zipfile
from pathlib import Path

import numpy as np
import trimesh

from prednbv.errors import ConfigError, InputFileError

VISUAL_GROUPS = ("1", "2")


class InvalidManifest(ConfigError):
    """The real-dev manifest has a missing field, a bad value or a duplicate name."""


def read_entry(archive: zipfile.ZipFile, name: str, wheel_path) -> bytes:
    try:
        return archive.read(name)
    except KeyError:
        raise InputFileError(f"{wheel_path}: no file {name}; the manifest must name a path inside the wheel") from None


def read_mesh(archive: zipfile.ZipFile, name: str, wheel_path="wheel") -> trimesh.Trimesh:
    """One mesh file inside ``archive``: STL/OBJ/PLY/OFF through trimesh, MuJoCo ``.msh`` and ``.skn`` here."""
    data = read_entry(archive, name, wheel_path)
    suffix = Path(name).suffix.lower()
    if suffix == ".msh":
        return _mujoco_msh(data, name)
    if suffix == ".skn":
        return _mujoco_skn(data, name)
    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=suffix[1:], force="mesh", process=False)
    except Exception as exc:  # trimesh raises many exception types for corrupt files
        raise InputFileError(f"{wheel_path}:{name}: cannot read the mesh ({type(exc).__name__}: {exc})") from None
    return trimesh.Trimesh(loaded.vertices, loaded.faces, process=False)


def _mujoco_msh(data: bytes, name: str) -> trimesh.Trimesh:
    """MuJoCo's binary MSH: int32 counts (vertices, normals, texcoords, faces), then float32 and int32 arrays."""
    nv, nn, nt, nf = _header(data, name)
    vertices = np.frombuffer(data, np.float32, 3 * nv, 16).reshape(nv, 3)
    faces = np.frombuffer(data, np.int32, 3 * nf, 16 + 4 * (3 * nv + 3 * nn + 2 * nt)).reshape(nf, 3)
    return trimesh.Trimesh(vertices.astype(np.float64), faces, process=False)


def _mujoco_skn(data: bytes, name: str) -> trimesh.Trimesh:
    """MuJoCo's binary SKN (a skin in its bind pose): int32 counts (vertices, texcoords, faces, bones), arrays."""
    nv, nt, nf, _ = _header(data, name)
    vertices = np.frombuffer(data, np.float32, 3 * nv, 16).reshape(nv, 3)
    faces = np.frombuffer(data, np.int32, 3 * nf, 16 + 4 * (3 * nv + 2 * nt)).reshape(nf, 3)
    return trimesh.Trimesh(vertices.astype(np.float64), faces, process=False)


def _header(data: bytes, name: str) -> tuple[int, int, int, int]:
    if len(data) < 16:
        raise InputFileError(f"{name}: {len(data)} bytes is too short for a MuJoCo mesh header (16 bytes)")
    return struct.unpack("<4i", data[:16])


# -------------------------------------------------------------------------------------------------------------- MJCF
def pose_mjcf(xml: bytes, xml_path: str, joints=None) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The visual mesh geoms of an MJCF model posed at ``joints`` ({name: angle}; others at 0).

    Handles bodies and frames with pos/quat/euler/axisangle, hinge and slide joints, class defaults, compiler
    ``angle``/``eulerseq``/``meshdir`` and mesh ``scale``; ``<include>`` is not followed. Visual geoms are the mesh
    geoms in group 1 or 2 (MuJoCo's convention), or all mesh geoms where no geom is in those groups.
    Returns [(mesh path inside the wheel, T_root_geom (4, 4), scale (3,))]. Raises InvalidManifest.
    """
    import xml.etree.ElementTree as ET

    root = ET.fromstring(xml)
    model = _Model(root, xml_path)
    joints = dict(joints or {})
    unknown = sorted(set(joints) - {j.get("name") for j in root.iter("joint")})
    if unknown:
        raise InvalidManifest(f"{xml_path}: no joint {', '.join(unknown)}; name joints the MJCF defines")
    if any(world.find(".//include") is not None for world in root.iter("worldbody")):
        raise InvalidManifest(f"{xml_path}: an <include> inside <worldbody> is not followed; name the included file")
    placed: list = []
    for world in root.iter("worldbody"):
        _walk(world, np.eye(4), "main", model, joints, placed)
    if not placed:
        raise InvalidManifest(f"{xml_path}: the MJCF has no mesh geoms; name a mesh file instead")
    visual = [(path, T, scale) for path, T, scale, group in placed if group in VISUAL_GROUPS]
    return visual or [(path, T, scale) for path, T, scale, _ in placed]


class _Model:
    """What the walk needs from an MJCF: compiler settings, class defaults and mesh assets."""

    def __init__(self, root, xml_path: str):
        import posixpath

        compiler = root.find("compiler")
        compiler = compiler.attrib if compiler is not None else {}
        self.degrees = compiler.get("angle", "degree") == "degree"
        self.eulerseq = compiler.get("eulerseq", "xyz")
        self.defaults = _defaults(root)
        folder = posixpath.join(posixpath.dirname(xml_path), compiler.get("meshdir", ""))
        self.meshes = {}
        for mesh in root.iter("mesh"):
            if "file" in mesh.attrib:
                attrs = {**self.defaults.get(mesh.get("class", "main"), {}).get("mesh", {}), **mesh.attrib}
                name = attrs.get("name") or posixpath.splitext(posixpath.basename(attrs["file"]))[0]
                scale = np.array(attrs.get("scale", "1 1 1").split(), float)
                self.meshes[name] = (posixpath.normpath(posixpath.join(folder, attrs["file"])), scale)

    def attrs(self, element, cls: str) -> dict:
        """``element``'s attributes over the defaults of its class (its own ``class`` or the inherited one)."""
        return {**self.defaults.get(element.get("class", cls), {}).get(element.tag, {}), **element.attrib}

    def offset(self, attrs: dict) -> np.ndarray:
        """T_parent_child (4, 4) from pos and one of quat / euler / axisangle."""
        from scipy.spatial.transform import Rotation

        T = np.eye(4)
        T[:3, 3] = np.array(attrs.get("pos", "0 0 0").split(), float)
        unit = np.pi / 180 if self.degrees else 1.0
        if "quat" in attrs:
            w, x, y, z = np.array(attrs["quat"].split(), float)
            T[:3, :3] = Rotation.from_quat([x, y, z, w]).as_matrix()
        elif "euler" in attrs:  # MuJoCo: lower case intrinsic; scipy: upper case intrinsic
            T[:3, :3] = Rotation.from_euler(self.eulerseq.swapcase(), np.array(attrs["euler"].split(), float)
                                            * unit).as_matrix()
        elif "axisangle" in attrs:
            *axis, angle = np.array(attrs["axisangle"].split(), float)
            T[:3, :3] = Rotation.from_rotvec(np.asarray(axis) / np.linalg.norm(axis) * angle * unit).as_matrix()
        elif {"xyaxes", "zaxis"} & set(attrs):
            raise InvalidManifest("MJCF orientation by xyaxes/zaxis is not supported; use quat, euler or axisangle")
        return T


def _defaults(root) -> dict[str, dict[str, dict]]:
    """{class: {tag: attributes}}, each class holding its parents' defaults under its own."""
    found: dict = {}

    def visit(node, inherited, name):
        own = {tag: dict(attrs) for tag, attrs in inherited.items()}
        for child in node:
            if child.tag != "default":
                own[child.tag] = {**own.get(child.tag, {}), **child.attrib}
        found[name] = own
        for child in node.findall("default"):
            visit(child, own, child.get("class", "main"))

    for top in root.findall("default"):
        visit(top, {}, top.get("class", "main"))
    return found


def _walk(node, T_root_node: np.ndarray, cls: str, model: _Model, joints: dict, placed: list) -> None:
    """Append (path, T_root_geom, scale, group) of each mesh geom under ``node`` (body, frame, worldbody)."""
    for child in node:
        attrs = model.attrs(child, cls)
        if child.tag in ("body", "frame"):
            T = T_root_node @ model.offset(attrs)
            for joint in child.findall("joint"):
                T = T @ _joint_motion(model.attrs(joint, child.get("childclass", cls)), joints)
            _walk(child, T, child.get("childclass", cls), model, joints, placed)
        elif child.tag == "geom" and "mesh" in attrs and attrs.get("type", "mesh") == "mesh":
            if attrs["mesh"] not in model.meshes:
                raise InvalidManifest(f"MJCF geom uses mesh {attrs['mesh']!r}, which no <mesh file=...> defines")
            path, scale = model.meshes[attrs["mesh"]]
            placed.append((path, T_root_node @ model.offset(attrs), scale, attrs.get("group", "0")))


def _joint_motion(attrs: dict, joints: dict) -> np.ndarray:
    """T_body_moved (4, 4) of a hinge (rotation about ``axis`` through ``pos``) or slide joint at its angle."""
    from scipy.spatial.transform import Rotation

    q = joints.get(attrs.get("name"), 0.0)
    T = np.eye(4)
    if q == 0.0 or attrs.get("type", "hinge") not in ("hinge", "slide"):
        return T
    axis = np.array(attrs.get("axis", "0 0 1").split(), float)
    axis = axis / np.linalg.norm(axis)
    if attrs.get("type", "hinge") == "slide":
        T[:3, 3] = q * axis
        return T
    pivot = np.array(attrs.get("pos", "0 0 0").split(), float)
    T[:3, :3] = Rotation.from_rotvec(q * axis).as_matrix()
    T[:3, 3] = pivot - T[:3, :3] @ pivot
    return T
