"""URDF visuals -> meshcat: shapes, colours, offsets, package:// resolution, link poses."""

from __future__ import annotations

import importlib.metadata
import struct
from pathlib import Path

import numpy as np
import pytest
from test_viewer_scene import planar_link_poses

from smc_mm.errors import ViewerError
from smc_mm.resources import packaged_urdf
from smc_mm.robot import RobotModel

pytest.importorskip("meshcat")


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def write_binary_stl(path: Path, triangles: np.ndarray) -> None:
    """A binary STL of the given (T, 3, 3) triangles."""
    with open(path, "wb") as fh:
        fh.write(b"\0" * 80 + struct.pack("<I", len(triangles)))
        for tri in triangles:
            fh.write(struct.pack("<12fH", 0, 0, 0, *tri.ravel(), 0))


TETRA = np.array(
    [
        [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
        [[0, 0, 0], [0, 0, 1], [1, 0, 0]],
        [[0, 0, 0], [0, 1, 0], [0, 0, 1]],
        [[1, 0, 0], [0, 0, 1], [0, 1, 0]],
    ],
    dtype=float,
)

MESH_URDF = """<?xml version="1.0"?>
<robot name="tet">
  <link name="base_link">
    <visual>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="{filename}" scale="2 3 4"/></geometry>
      <material name="red"><color rgba="1 0 0 0.5"/></material>
    </visual>
  </link>
</robot>
"""


def make_package(root: Path, name: str = "tet_description") -> Path:
    """A minimal ROS package ``root/name`` with a mesh and a URDF naming it by package://."""
    pkg = root / name
    (pkg / "meshes").mkdir(parents=True)
    (pkg / "urdf").mkdir()
    (pkg / "package.xml").write_text(f"<package><name>{name}</name></package>")
    write_binary_stl(pkg / "meshes" / "tet.stl", TETRA)
    urdf = pkg / "urdf" / "tet.urdf"
    urdf.write_text(MESH_URDF.format(filename=f"package://{name}/meshes/tet.stl"))
    return urdf


def test_paper_robot_visuals_are_its_urdf_primitives():
    """mm2link draws 7 primitives with the colours of its named materials."""
    from smc_mm.viewer.geometry import urdf_visual_shapes

    shapes = urdf_visual_shapes(packaged_urdf())
    kinds = [(s.link, type(s.geometry).__name__) for s in shapes]
    assert kinds == [
        ("base_link", "Box"),
        ("base_link", "Cylinder"),
        ("wheel_left", "Cylinder"),
        ("wheel_right", "Cylinder"),
        ("link_1", "Cylinder"),
        ("link_2", "Cylinder"),
        ("ee", "Sphere"),
    ]
    assert shapes[0].rgba == (0.55, 0.57, 0.60, 1.0)
    assert shapes[4].rgba == (0.95, 0.55, 0.15, 1.0)
    assert shapes[0].geometry.lengths == [0.7, 0.5, 0.2]


def test_cylinder_axes_follow_the_urdf():
    """three.js cylinders lie along y: the offset turns that into the URDF's axis.

    link_1's rod lies along the link's x (origin rpy = (0, pi/2, 0) turns the URDF z axis to x);
    the wheels' axles lie along the base's y (rpy = (pi/2, 0, 0)).
    """
    from smc_mm.viewer.geometry import urdf_visual_shapes

    shapes = {s.link: s for s in urdf_visual_shapes(packaged_urdf())}
    axis = lambda s: s.offset[:3, :3] @ np.array([0.0, 1.0, 0.0])  # noqa: E731
    assert abs(axis(shapes["link_1"]) @ [1, 0, 0]) == pytest.approx(1.0)
    assert abs(axis(shapes["wheel_left"]) @ [0, 1, 0]) == pytest.approx(1.0)
    np.testing.assert_allclose(shapes["link_1"].offset[:3, 3], [0.25, 0.0, 0.0])


def test_link_placements_match_closed_form_planar_kinematics():
    """Drawn link poses equal the closed-form kinematics of mm2link at random configurations."""
    from smc_mm.viewer.geometry import load_robot_visuals
    from smc_mm.viewer.recorder import recording_visualizer

    robot = RobotModel()
    visuals = load_robot_visuals(recording_visualizer(), robot)
    rng = np.random.default_rng(3)
    for x, y, yaw, q1, q2 in rng.uniform(-np.pi, np.pi, size=(5, 5)):
        q = np.array([x, y, np.cos(yaw), np.sin(yaw), q1, q2])
        poses = visuals.placements(q)
        for link, (pos, angle) in planar_link_poses(x, y, yaw, q1, q2).items():
            np.testing.assert_allclose(poses[link][:3, 3], pos, atol=1e-12)
            np.testing.assert_allclose(poses[link][:3, :3], rot_z(angle), atol=1e-12)
        wheel = np.array([x, y, 0.0]) + rot_z(yaw) @ [0.0, 0.3, 0.0]
        np.testing.assert_allclose(poses["wheel_left"][:3, 3], wheel, atol=1e-12)


def test_visuals_are_recorded_under_their_link_nodes():
    """Each link node holds its visuals (object + fixed offset) and a pose."""
    from smc_mm.viewer.geometry import load_robot_visuals
    from smc_mm.viewer.recorder import recording_visualizer

    vis = recording_visualizer()
    load_robot_visuals(vis, RobotModel())
    robot_node = vis.window.tree["meshcat"]["robot"]
    assert sorted(robot_node) == sorted(
        ["base_link", "wheel_left", "wheel_right", "link_1", "link_2", "ee"]
    )
    assert robot_node["base_link"]["visual_1"].object is not None
    assert robot_node["link_1"].transform is not None


def test_package_uri_is_found_on_ros_package_path(tmp_path, monkeypatch):
    """package://PKG/... resolves under a ROS_PACKAGE_PATH entry; scale and colour are kept."""
    from smc_mm.viewer.geometry import urdf_visual_shapes

    urdf = make_package(tmp_path / "ws")
    moved = tmp_path / "elsewhere.urdf"  # away from the package: only the env var can help
    moved.write_text(urdf.read_text())
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ws"))
    (shape,) = urdf_visual_shapes(moved)
    assert shape.source == tmp_path / "ws" / "tet_description" / "meshes" / "tet.stl"
    np.testing.assert_allclose(
        shape.offset, [[2, 0, 0, 0.1], [0, 3, 0, 0], [0, 0, 4, 0], [0, 0, 0, 1]]
    )
    assert shape.rgba == (1.0, 0.0, 0.0, 0.5)
    assert shape.geometry.mesh_format == "stl"


def test_package_uri_is_found_from_the_urdf_location(tmp_path, monkeypatch):
    """Without any environment, a URDF inside its package finds the package by its ancestors."""
    from smc_mm.viewer.geometry import urdf_visual_shapes

    for var in ("ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"):
        monkeypatch.delenv(var, raising=False)
    urdf = make_package(tmp_path)
    (shape,) = urdf_visual_shapes(urdf)
    assert shape.source == urdf.parents[1] / "meshes" / "tet.stl"


@pytest.mark.parametrize("form", ["relative", "absolute", "file"])
def test_plain_mesh_paths_resolve(tmp_path, form):
    """Relative (to the URDF), absolute and file:// mesh names resolve to the file."""
    from smc_mm.viewer.packages import resolve_resource

    write_binary_stl(tmp_path / "tet.stl", TETRA)
    urdf = tmp_path / "robot.urdf"
    name = {
        "relative": "tet.stl",
        "absolute": str(tmp_path / "tet.stl"),
        "file": f"file://{tmp_path / 'tet.stl'}",
    }[form]
    assert resolve_resource(name, urdf) == tmp_path / "tet.stl"


def test_missing_package_is_one_clear_error(tmp_path, monkeypatch):
    """An unknown package names the URI and the package, on one line."""
    from smc_mm.viewer.geometry import urdf_visual_shapes

    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    urdf = tmp_path / "r.urdf"
    urdf.write_text(MESH_URDF.format(filename="package://no_such_pkg/meshes/x.stl"))
    with pytest.raises(ViewerError, match="package 'no_such_pkg'") as err:
        urdf_visual_shapes(urdf)
    assert "\n" not in str(err.value)


def example_robot_data_share() -> Path:
    """The example-robot-data share directory, from the wheel's own file list."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    (xml,) = [f for f in dist.files or [] if str(f).endswith("example-robot-data/package.xml")]
    return Path(dist.locate_file(xml)).parent


def test_example_robot_data_meshes_resolve():
    """UR5's visual DAE meshes (package://example-robot-data/...) resolve into the wheel."""
    from smc_mm.viewer.geometry import urdf_visual_shapes

    share = example_robot_data_share()
    urdf = share / "robots" / "ur_description" / "urdf" / "ur5_robot.urdf"
    shapes = urdf_visual_shapes(urdf)
    assert len(shapes) == 7
    for shape in shapes:
        assert shape.source.is_file()
        assert shape.source.is_relative_to(share / "robots" / "ur_description" / "meshes")
        assert shape.source.suffix == ".dae"


def test_example_robot_data_robot_is_drawn_and_posed():
    """A fixed-base example-robot-data arm is drawn; its tool link sits where Pinocchio says."""
    from smc_mm.viewer.geometry import load_robot_visuals
    from smc_mm.viewer.recorder import recording_visualizer

    share = example_robot_data_share()
    urdf = share / "robots" / "double_pendulum_description" / "urdf" / "double_pendulum.urdf"
    robot = RobotModel(urdf, base="fixed", ee_frame="link2")
    visuals = load_robot_visuals(recording_visualizer(), robot)
    assert set(visuals.links) == {"base_link", "link1", "link2"}
    q = np.array([0.4, -0.9])
    np.testing.assert_allclose(visuals.placements(q)["link2"][:3, 3], robot.frame_position(q))


def test_mesh_files_with_own_materials_carry_their_images_inline(tmp_path):
    """OBJ + MTL: the map_Kd image as a data URI of its bytes; no mtllib or no effect: None."""
    import base64

    from smc_mm.viewer.mesh_files import mesh_file_object

    png = b"\x89PNG\r\n\x1a\n" + bytes(range(40))
    (tmp_path / "skin.png").write_bytes(png)
    (tmp_path / "m.mtl").write_text(
        "newmtl a\nKd 1 1 1\nmap_Kd -s 1 1 1 skin.png\nmap_Ks gone.png\n"
    )
    (tmp_path / "a.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    lowered = mesh_file_object(tmp_path / "a.obj").lower()["object"]
    assert lowered["type"] == "_meshfile_object" and lowered["format"] == "obj"
    assert set(lowered["resources"]) == {"skin.png"}  # the missing image is left out
    uri = lowered["resources"]["skin.png"]
    assert uri.startswith("data:image/png;base64,") and base64.b64decode(uri[22:]) == png
    assert "map_Kd" in lowered["mtl_library"]
    (tmp_path / "b.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert mesh_file_object(tmp_path / "b.obj") is None
    (tmp_path / "c.dae").write_text("<COLLADA><library_geometries/></COLLADA>")
    assert mesh_file_object(tmp_path / "c.dae") is None


def test_a_fully_transparent_collada_material_is_made_opaque():
    """transparency 0 under A_ONE (opacity 0, an exporter's 'opaque') loses its transparency;
    a half-transparent material and an RGB_ZERO one at opacity 1 are kept as written."""
    from smc_mm.viewer.mesh_files import opaque_dae

    def effect(mode, color, amount):
        return (
            f'<effect id="e"><transparent opaque="{mode}"><color>{color}</color></transparent>'
            f"<transparency><float>{amount}</float></transparency></effect>"
        )

    gone = effect("A_ONE", "1 1 1 1", 0)
    assert "<transparency>" not in opaque_dae(gone) and "<transparent" in opaque_dae(gone)
    for kept in (effect("A_ONE", "1 1 1 1", 0.5), effect("RGB_ZERO", "0 0 0 1", 1.0)):
        assert opaque_dae(kept) == kept
    assert "<transparency>" not in opaque_dae(effect("RGB_ZERO", "1 1 1 1", 1.0))
