r"""URDF visuals as meshcat objects, posed by Pinocchio forward kinematics.

Each ``<visual>`` of a URDF link becomes one meshcat object at the path
``<prefix>/<link>/visual_<i>``.  The link node carries the link's world placement
:math:`{}^0T_{link}(q)` (Pinocchio's BODY frame of that link); the visual node below it carries
the fixed offset

.. math:: T_{visual} = T_{origin} \, T_{shape} \, \mathrm{diag}(s, 1),

with :math:`T_{origin}` the ``<origin>`` of the visual, :math:`T_{shape}` a rotation
:math:`R_x(\pi/2)` for cylinders (URDF cylinders lie along z, three.js cylinders along y) and
:math:`s` the ``scale`` of a mesh.  Primitives (box, cylinder, sphere) and meshes (``.stl``,
``.dae``, ``.obj``; other formats through trimesh) are supported; ``package://`` URIs are resolved
by :mod:`smc_mm.viewer.packages`.  Primitives and STL meshes take the URDF visual's colour; a
Collada or OBJ file with materials of its own is drawn with them and its textures, inline
(:mod:`smc_mm.viewer.mesh_files`).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import ViewerError
from .backend import require_meshcat
from .mesh_files import mesh_file_object
from .packages import resolve_resource

__all__ = [
    "RobotVisuals",
    "VisualShape",
    "load_robot_visuals",
    "node_name",
    "stl_with_normals",
    "urdf_visual_shapes",
]

DEFAULT_RGBA = (0.7, 0.7, 0.72, 1.0)
_CYLINDER_Z_FROM_Y = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


@dataclass(frozen=True)
class VisualShape:
    """One URDF visual, ready for meshcat.

    Attributes:
        link: Name of the URDF link that carries it.
        geometry: The meshcat geometry.
        rgba: Colour and opacity in [0, 1].
        offset: 4 x 4 pose (and scale) of the shape in the link frame, as in the module formula.
        source: The mesh file it was read from, or ``None`` for a primitive.
    """

    link: str
    geometry: object
    rgba: tuple[float, float, float, float]
    offset: np.ndarray
    source: Path | None = None


def stl_with_normals(data: bytes) -> bytes:
    r"""A binary STL whose zero facet normals are replaced by the facets' own normals.

    three.js's STL loader shades with the stored normals; files that store zeros (PR2's arm
    meshes) render black.  A zero normal of the facet :math:`(v_0, v_1, v_2)` becomes
    :math:`n = (v_1 - v_0) \times (v_2 - v_0) / \|\cdot\|` (counter-clockwise winding, as the
    STL format prescribes).  ASCII STL files, and binary ones whose normals are all set, are
    returned unchanged.
    """
    if len(data) < 84:
        return data
    n = int(np.frombuffer(data, dtype="<u4", count=1, offset=80)[0])
    if len(data) != 84 + 50 * n or n == 0:
        return data  # ASCII (or not an STL three.js would read as binary): left as it is
    facet = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec = np.frombuffer(data, dtype=facet, count=n, offset=84).copy()
    zero = np.linalg.norm(rec["n"], axis=1) < 1e-12
    if not zero.any():
        return data
    v = rec["v"][zero].astype(float)
    cross = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    norm = np.linalg.norm(cross, axis=1, keepdims=True)
    rec["n"][zero] = np.where(norm > 0, cross / np.where(norm > 0, norm, 1.0), 0.0)
    return data[:84] + rec.tobytes()


def _mesh_geometry(path: Path):
    mg = require_meshcat().geometry
    ext = path.suffix.lower()
    try:
        if ext == ".stl":
            # (meshcat 0.3.2's StlMeshGeometry(contents) constructor is broken: use from_stream)
            return mg.StlMeshGeometry.from_stream(io.BytesIO(stl_with_normals(path.read_bytes())))
        if ext in (".dae", ".obj"):  # the file's own materials and textures, when it has them
            own = mesh_file_object(path)
            if own is not None:
                return own
        if ext == ".dae":
            return mg.DaeMeshGeometry.from_file(str(path))
        if ext == ".obj":
            return mg.ObjMeshGeometry.from_file(str(path))
        import trimesh

        mesh = trimesh.load(str(path), force="mesh")
        return mg.TriangularMeshGeometry(mesh.vertices, mesh.faces)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ViewerError(f"cannot read mesh {path}: {exc}") from None


def _rgba(material, named: dict) -> tuple[float, float, float, float]:
    if material is None:
        return DEFAULT_RGBA
    color = material.color
    if color is None and material.name in named:
        color = named[material.name].color
    if color is None:
        return DEFAULT_RGBA
    return tuple(float(c) for c in np.asarray(color.rgba, dtype=float)[:4])  # type: ignore[return-value]


def urdf_visual_shapes(urdf_path: str | Path) -> list[VisualShape]:
    """Read every ``<visual>`` of a URDF (meshes loaded, ``package://`` resolved).

    Raises:
        ViewerError: the URDF cannot be parsed, or a mesh file is missing or unreadable.
    """
    import yourdfpy

    urdf_path = Path(urdf_path)
    try:
        urdf = yourdfpy.URDF.load(str(urdf_path), build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises ValueError or lxml errors
        raise ViewerError(f"cannot read the visuals of URDF {urdf_path}: {exc}") from None
    named = {m.name: m for m in urdf.robot.materials}
    shapes: list[VisualShape] = []
    mg = require_meshcat().geometry
    for link in urdf.robot.links:
        for visual in link.visuals:
            geom = visual.geometry
            origin = np.eye(4) if visual.origin is None else np.asarray(visual.origin, dtype=float)
            offset, source = origin, None
            if geom is None:
                continue
            if geom.box is not None:
                shape = mg.Box([float(s) for s in geom.box.size])
            elif geom.cylinder is not None:
                shape = mg.Cylinder(float(geom.cylinder.length), float(geom.cylinder.radius))
                offset = origin @ _CYLINDER_Z_FROM_Y
            elif geom.sphere is not None:
                shape = mg.Sphere(float(geom.sphere.radius))
            elif geom.mesh is not None:
                source = resolve_resource(geom.mesh.filename, urdf_path)
                shape = _mesh_geometry(source)
                scale = np.ones(3) if geom.mesh.scale is None else geom.mesh.scale
                offset = origin @ np.diag([*np.broadcast_to(np.asarray(scale, float), 3), 1.0])
            else:
                continue
            rgba = _rgba(visual.material, named)
            shapes.append(VisualShape(link.name, shape, rgba, offset, source))
    return shapes


def node_name(name: str) -> str:
    """The meshcat node name of a URDF link (``/`` is meshcat's path separator)."""
    return name.replace("/", "_")


class RobotVisuals:
    """The robot drawn in a meshcat viewer, posed from Pinocchio configurations.

    Args:
        viewer: A ``meshcat.Visualizer`` (served live, or recording into a
            :class:`~smc_mm.viewer.recorder.SceneRecorder`).
        robot: The :class:`smc_mm.robot.RobotModel` whose URDF is drawn.
        prefix: Path of the robot below the viewer's root.

    Attributes:
        links: Names of the links that carry visuals, in URDF order.
        shapes: The visuals drawn.

    Raises:
        ViewerError: a visual cannot be read, or a link with visuals has no Pinocchio frame.
    """

    def __init__(self, viewer, robot, prefix: str = "robot") -> None:
        mg = require_meshcat().geometry
        self.viewer = viewer
        self.robot = robot
        self.prefix = prefix
        self.shapes = urdf_visual_shapes(robot.urdf_path)
        self.links: tuple[str, ...] = tuple(dict.fromkeys(s.link for s in self.shapes))
        model = robot.model
        self._frame_ids = []
        for link in self.links:
            if not model.existFrame(link, pin.BODY):
                raise ViewerError(f"URDF link {link!r} has visuals but no Pinocchio body frame")
            self._frame_ids.append(model.getFrameId(link, pin.BODY))
        self._data = model.createData()
        counts: dict[str, int] = {}
        for shape in self.shapes:
            i = counts.get(shape.link, 0)
            counts[shape.link] = i + 1
            r, g, b, a = shape.rgba
            color = (int(round(r * 255)) << 16) + (int(round(g * 255)) << 8) + int(round(b * 255))
            material = mg.MeshPhongMaterial(color=color, opacity=a, transparent=a < 1.0)
            node = viewer[prefix][node_name(shape.link)][f"visual_{i}"]
            if isinstance(shape.geometry, mg.Object):  # a mesh file with its own materials
                node.set_object(shape.geometry)
            else:
                node.set_object(shape.geometry, material)
            node.set_transform(shape.offset)

    def node_path(self, link: str) -> str:
        """Viewer-relative path of a link node (``"<prefix>/<link>"``)."""
        return f"{self.prefix}/{node_name(link)}"

    def placements(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World pose (4 x 4 homogeneous) of every drawn link at configuration q (nq,)."""
        model, data = self.robot.model, self._data
        pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
        out = {}
        for link, fid in zip(self.links, self._frame_ids):
            out[link] = pin.updateFramePlacement(model, data, fid).homogeneous.copy()
        return out

    def display(self, q: np.ndarray) -> None:
        """Pose the drawn robot at configuration q (nq,) in the viewer."""
        for link, pose in self.placements(q).items():
            self.viewer[self.prefix][node_name(link)].set_transform(pose)

    def keyframe(self, frame, q: np.ndarray) -> None:
        """Record the robot's pose at q into an animation frame (``Animation.at_frame(...)``)."""
        for link, pose in self.placements(q).items():
            frame[self.prefix][node_name(link)].set_transform(pose)


def load_robot_visuals(viewer, robot, prefix: str = "robot") -> RobotVisuals:
    """Draw ``robot`` from its URDF visuals in ``viewer`` at its neutral configuration.

    Returns:
        The :class:`RobotVisuals`, whose :meth:`~RobotVisuals.display` poses it at any q.
    """
    visuals = RobotVisuals(viewer, robot, prefix)
    visuals.display(robot.neutral())
    return visuals
