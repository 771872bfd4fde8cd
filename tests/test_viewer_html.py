"""Standalone HTML replays: written atomically, small, and playing in a real (headless) browser."""

from __future__ import annotations

import numpy as np
import pytest
from browser import browser_page, canvas_is_webgl, changed_fraction, hue_pixels, next_frames
from browser import screenshot as take_screenshot
from test_viewer_scene import synthetic_result

from smc_mm.errors import ConfigError, ResultFileError

pytest.importorskip("meshcat")

ORANGE = (242, 140, 38)  # link_1's material, 0.95 0.55 0.15
NODE = "viewer.scene_tree.find(['meshcat', 'smc_mm', {}]).object"


def seek(page, t: float) -> None:
    """Pause meshcat's animation, move it to clip time t [s] and let it render."""
    page.evaluate("(t) => { viewer.animator.pause(); viewer.animator.seek(t); }", t)
    next_frames(page)


def open_replay(page, path) -> None:
    page.goto(path.as_uri())
    page.wait_for_function("() => window.smcMmCommands > 0 && viewer.animator.duration > 0")


@pytest.fixture(scope="module")
def replay_file(tmp_path_factory):
    from smc_mm.viewer import write_html_replay

    path = tmp_path_factory.mktemp("html") / "replay.html"
    return write_html_replay(synthetic_result(), path, fps=30)


@pytest.fixture(scope="module")
def replay_page(replay_file):
    """One headless Chromium page on the replay, shared by the tests that only seek and look."""
    with browser_page() as page:
        open_replay(page, replay_file)
        yield page


def test_paper_length_replay_is_small(tmp_path):
    """A 10 s run sampled at 1 kHz, at the default 30 fps, stays far below 5 MB."""
    from smc_mm.viewer import write_html_replay

    path = write_html_replay(synthetic_result(duration=10.0, dt=1e-3), tmp_path / "r.html")
    assert path == tmp_path / "r.html"
    assert path.stat().st_size < 2.5e6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.html"]  # no temporary left over


def test_fps_sets_the_number_of_keyframes(tmp_path):
    """Halving fps halves the animation payload (keyframes), not the viewer script."""
    from smc_mm.viewer.html import render_html_replay

    r = synthetic_result(duration=10.0, dt=1e-2)
    base = len(render_html_replay(r, fps=1.0))
    sizes = [len(render_html_replay(r, fps=f)) - base for f in (20.0, 40.0)]
    assert sizes[1] == pytest.approx(2 * sizes[0], rel=0.05)


def test_bad_fps_is_rejected_before_writing(tmp_path):
    """fps <= 0 raises ConfigError and writes nothing."""
    from smc_mm.viewer import write_html_replay

    with pytest.raises(ConfigError, match="fps"):
        write_html_replay(synthetic_result(), tmp_path / "r.html", fps=0)
    assert not (tmp_path / "r.html").exists()


def test_robot_that_cannot_be_rebuilt_is_a_result_error(tmp_path):
    """A result whose URDF is gone names the missing file."""
    from smc_mm.viewer import write_html_replay

    r = synthetic_result()
    r.metadata["robot"]["urdf"] = str(tmp_path / "gone.urdf")
    with pytest.raises(ResultFileError, match="gone.urdf"):
        write_html_replay(r, tmp_path / "r.html")


@pytest.mark.browser
def test_html_replay_renders_and_animates(replay_page):
    """WebGL draws the robot (its orange link is on screen); two animation times look different."""
    page = replay_page
    assert canvas_is_webgl(page)
    assert page.evaluate("() => viewer.animator.duration") == pytest.approx(2.0)
    seek(page, 0.0)
    first = take_screenshot(page)
    seek(page, 1.6)
    later = take_screenshot(page)
    assert first.reshape(-1, 3).std(axis=0).max() > 10  # not a blank canvas
    assert hue_pixels(first, ORANGE) > 200
    assert hue_pixels(later, ORANGE) > 200
    assert changed_fraction(first, later) > 0.005
    n_links = page.evaluate(f"() => {NODE.format(repr('robot'))}.children.length")
    assert n_links == 6
    assert page.js_errors == []


@pytest.mark.browser
def test_saturation_marker_shows_only_while_saturated(replay_page):
    """The red marker is visible at t = 1.0 s (inside the saturated window) and hidden outside."""
    page = replay_page
    visible = f"() => {NODE.format(repr('saturation'))}.visible"
    seek(page, 0.5)
    assert page.evaluate(visible) is False
    seek(page, 1.0)
    assert page.evaluate(visible) is True
    seek(page, 1.5)
    assert page.evaluate(visible) is False


@pytest.mark.browser
def test_link_pose_in_the_browser_matches_the_result(replay_page):
    """After seeking to t, link_1 sits at the joint-1 position of the stored configuration."""
    r = synthetic_result()
    page = replay_page
    seek(page, 1.0)
    pos = page.evaluate(
        f"() => {NODE.format(repr('robot'))}.children"
        ".find(c => c.name === 'link_1').position.toArray()"
    )
    x, y, yaw = r.base_pose[100]
    np.testing.assert_allclose(
        pos, [x + 0.25 * np.cos(yaw), y + 0.25 * np.sin(yaw), 0.3], atol=1e-6
    )


@pytest.mark.browser
def test_example_robot_data_meshes_render(tmp_path):
    """An STL-mesh robot of example-robot-data loads in the browser with all its triangles."""
    from test_viewer_geometry import example_robot_data_share

    from smc_mm.robot import RobotModel
    from smc_mm.viewer.html import render_html_replay

    share = example_robot_data_share()
    urdf = share / "robots" / "double_pendulum_description" / "urdf" / "double_pendulum.urdf"
    robot = RobotModel(urdf, base="fixed", ee_frame="link2")
    n = 21
    t = np.linspace(0.0, 1.0, n)
    q = np.column_stack([np.sin(t), np.cos(t)])
    ee = robot.frame_positions(q)
    from smc_mm.result import SimulationResult

    r = SimulationResult(
        t=t,
        q=q,
        v=q,
        z=q,
        zd=q,
        z_ref=q,
        zd_ref=q,
        zdd_ref=q,
        tau_cmd=q * 0,
        tau_applied=q * 0,
        tau_limit=np.full_like(q, np.inf),
        s=q * np.nan,
        ee_pos=ee,
        ee_ref=ee,
        base_pose=np.zeros((n, 3)),
        base_ref=np.zeros((n, 3)),
        coordinate_names=robot.coordinate_names,
        arm_index=robot.arm_v_index,
        metadata={"robot": robot.describe()},
    )
    path = tmp_path / "pendulum.html"
    path.write_text(render_html_replay(r, robot=robot))
    stl = urdf.parents[1] / "meshes" / "link1.stl"
    triangles = int.from_bytes(stl.read_bytes()[80:84], "little")
    with browser_page() as page:
        open_replay(page, path)
        count = page.evaluate(
            "() => viewer.scene_tree.find(['meshcat', 'smc_mm', 'robot', 'link1', 'visual_0',"
            " '<object>']).object.geometry.attributes.position.count"
        )
        assert count == 3 * triangles
        seek(page, 0.0)
        img = take_screenshot(page)
        assert img.reshape(-1, 3).std(axis=0).max() > 10
        assert page.js_errors == []


def test_case_replay_is_titled_by_scenario_and_case(tmp_path):
    """write_case_replay names the scenario and the case label in the page title and legend."""
    from smc_mm.viewer import write_case_replay

    r = synthetic_result()
    r.metadata.update(scenario={"name": "paper"}, case={"label": "lambda=50, k=10"})
    text = write_case_replay(r, tmp_path / "case.html", fps=10).read_text()
    assert "<title>smc_mm replay: paper, lambda=50, k=10</title>" in text
    assert "<b>smc_mm replay: paper, lambda=50, k=10</b>" in text


def test_missing_browser_fails_in_ci_and_skips_elsewhere(monkeypatch):
    """Without /usr/bin/chromium the browser tests fail when CI is set, and skip otherwise."""
    from pathlib import Path

    import browser

    monkeypatch.setattr(browser, "CHROMIUM", Path("/nonexistent/chromium"))
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="missing in CI"):
        browser.chromium_or_skip()
    monkeypatch.delenv("CI")
    with pytest.raises(pytest.skip.Exception):
        browser.chromium_or_skip()


MESH_FORMATS_URDF = """<?xml version="1.0"?>
<robot name="formats">
  <link name="stl"><visual><geometry><mesh filename="{stl}"/></geometry></visual></link>
  <link name="dae"><visual><geometry><mesh filename="{dae}"/></geometry></visual></link>
  <link name="obj"><visual><geometry><mesh filename="{obj}"/></geometry></visual></link>
  <joint name="a" type="fixed"><parent link="stl"/><child link="dae"/>
    <origin xyz="0.3 0 0"/></joint>
  <joint name="b" type="fixed"><parent link="stl"/><child link="obj"/>
    <origin xyz="-0.3 0 0"/></joint>
</robot>
"""


@pytest.mark.browser
def test_stl_dae_and_obj_meshes_of_example_robot_data_load_in_the_browser(tmp_path):
    """meshcat's STL, Collada and OBJ loaders each turn an example-robot-data mesh to triangles."""
    from test_viewer_geometry import example_robot_data_share

    from smc_mm.robot import RobotModel
    from smc_mm.viewer import load_robot_visuals
    from smc_mm.viewer.recorder import recording_visualizer

    example_robot_data_share()
    erd = "package://example-robot-data/robots/"
    urdf = tmp_path / "formats.urdf"
    urdf.write_text(
        MESH_FORMATS_URDF.format(
            stl=erd + "double_pendulum_description/meshes/link1.stl",
            dae=erd + "ur_description/meshes/ur5/visual/wrist3.dae",
            obj=erd + "alexander_description/meshes/Foot.obj",
        )
    )
    vis = recording_visualizer()
    load_robot_visuals(vis, RobotModel(urdf, base="fixed", ee_frame="obj"))
    page_file = tmp_path / "formats.html"
    page_file.write_text(vis.static_html())
    with browser_page() as page:
        page.goto(page_file.as_uri())
        page.wait_for_function("() => window.smcMmCommands > 0")
        counts = page.evaluate(
            "() => ['stl', 'dae', 'obj'].map(n => viewer.scene_tree.find(['meshcat', 'robot', n,"
            " 'visual_0', '<object>']).object.geometry.attributes.position.count)"
        )
        assert min(counts) > 100, counts
        assert page.js_errors == []


_BASE_ON_SCREEN = """() => {
    const robot = viewer.scene_tree.find(['meshcat', 'smc_mm', 'robot']).object;
    const v = robot.children.find(c => c.name === 'base_link').getWorldPosition(
        new MeshCat.THREE.Vector3());
    viewer.camera.updateMatrixWorld();
    const p = v.project(viewer.camera);
    return [p.x, p.y];
}"""


@pytest.mark.browser
def test_follow_the_base_keeps_the_robot_in_place_on_screen(replay_page):
    """Ticked, the base stays at its screen spot while it drives; unticked, it moves across."""
    page = replay_page
    assert page.is_checked("#follow") is False  # there (the base moves), off by default
    seek(page, 0.0)
    still = [page.evaluate(_BASE_ON_SCREEN)]
    seek(page, 1.6)
    still.append(page.evaluate(_BASE_ON_SCREEN))
    page.check("#follow")
    next_frames(page, 3)
    seek(page, 0.0)
    next_frames(page, 3)
    follow = [page.evaluate(_BASE_ON_SCREEN)]
    seek(page, 1.6)
    next_frames(page, 3)
    follow.append(page.evaluate(_BASE_ON_SCREEN))
    img = take_screenshot(page)
    page.uncheck("#follow")
    moved = np.hypot(*np.subtract(still[1], still[0]))  # normalised device units, [-1, 1]
    kept = np.hypot(*np.subtract(follow[1], follow[0]))
    assert moved > 0.02 and kept < 0.1 * moved, (moved, kept)
    robot = hue_pixels(img, ORANGE)
    edge = np.concatenate([img[:4].reshape(-1, 3), img[-4:].reshape(-1, 3)])
    assert robot > 200 and hue_pixels(edge.reshape(1, -1, 3), ORANGE) == 0  # still in frame


def test_follow_base_needs_an_html_replay(tmp_path, capsys):
    """--follow-base without --html: one line naming the option, exit 1, nothing served."""
    from smc_mm.cli import main

    path = tmp_path / "r.npz"
    synthetic_result(duration=0.2).save(path)
    assert main(["replay", str(path), "--follow-base", "--no-wait"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--follow-base" in err[0] and "--html" in err[0], err


def test_follow_base_ticks_the_box_and_a_fixed_base_has_none(tmp_path):
    """--follow-base writes the checkbox ticked; a base that never moves gets no checkbox."""
    from smc_mm.cli import main
    from smc_mm.viewer import write_html_replay

    path = tmp_path / "r.npz"
    synthetic_result(duration=0.2).save(path)
    out = tmp_path / "f.html"
    assert main(["replay", str(path), "--html", str(out), "--follow-base"]) == 0
    assert 'id="follow" type="checkbox" checked' in out.read_text(encoding="utf-8")
    still = synthetic_result(duration=0.2)
    still.base_pose[:] = still.base_pose[0]
    text = write_html_replay(still, tmp_path / "s.html").read_text(encoding="utf-8")
    assert 'id="follow"' not in text


TEXTURED_URDF = """<?xml version="1.0"?>
<robot name="textured">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="tex_obj"><visual><geometry><mesh filename="{obj}"/></geometry>
    <material name="grey"/></visual></link>
  <link name="tex_dae"><visual><geometry><mesh filename="{tex_dae}" scale="6 6 6"/></geometry>
    <material name="grey"/></visual></link>
  <link name="colour_dae"><visual><geometry><mesh filename="{colour_dae}" scale="6 6 6"/>
    </geometry><material name="grey"/></visual></link>
  <joint name="a" type="fixed"><parent link="tex_obj"/><child link="tex_dae"/>
    <origin xyz="0 0.9 0"/></joint>
  <joint name="b" type="fixed"><parent link="tex_obj"/><child link="colour_dae"/>
    <origin xyz="0 -0.9 0"/></joint>
</robot>
"""
MAGENTA, CYAN, AMBER = (230, 40, 200), (40, 200, 230), (230, 128, 26)


def _cube_obj(half: float = 0.3) -> str:
    """A cube, each face the whole texture square, counter-clockwise seen from outside."""
    out = ["mtllib cube.mtl", "usemtl skin", "vt 0 0", "vt 1 0", "vt 1 1", "vt 0 1"]
    faces = []
    for k, n in enumerate(np.vstack([np.eye(3), -np.eye(3)]), start=1):
        u = np.roll(n, 1)
        w = np.cross(n, u)  # u x w = n: the corners below turn counter-clockwise about n
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            p = half * (n + a * u + b * w)
            out.append(f"v {p[0]:g} {p[1]:g} {p[2]:g}")
        out.append(f"vn {n[0]:g} {n[1]:g} {n[2]:g}")
        i = [4 * (k - 1) + j + 1 for j in range(4)]
        faces.append(f"f {i[0]}/1/{k} {i[1]}/2/{k} {i[2]}/3/{k}")
        faces.append(f"f {i[0]}/1/{k} {i[2]}/3/{k} {i[3]}/4/{k}")
    return "\n".join(out + faces) + "\n"


def _png(path, rgb) -> None:
    from PIL import Image

    Image.new("RGB", (8, 8), rgb).save(path)


@pytest.mark.browser
def test_dae_and_obj_render_their_own_textures_and_colours(tmp_path):
    """A textured OBJ (MTL map_Kd), a textured Collada file and one with a diffuse colour show
    their image's and their file's colours, not the URDF's grey; every image inline."""
    from test_viewer_geometry import example_robot_data_share

    from smc_mm.robot import RobotModel
    from smc_mm.viewer import load_robot_visuals
    from smc_mm.viewer.recorder import recording_visualizer

    share = example_robot_data_share()
    xtion = share / "robots/tiago_description/meshes/sensors/xtion_pro_live/xtion_pro_live.dae"
    dae = xtion.read_text(encoding="utf-8")
    (tmp_path / "tex.dae").write_text(dae.replace("xtion_pro_live.png", "skin.png"))
    _png(tmp_path / "skin.png", MAGENTA)
    diffuse = '<texture texture="texture0" texcoord="UVSET0"/>'
    assert diffuse in dae
    amber = dae.replace(diffuse, "<color>0.9 0.5 0.1 1</color>")
    (tmp_path / "amber.dae").write_text(amber.replace("xtion_pro_live.png", "none.png"))
    (tmp_path / "cube.obj").write_text(_cube_obj())
    (tmp_path / "cube.mtl").write_text("newmtl skin\nKd 1 1 1\nmap_Kd sky.png\n")
    _png(tmp_path / "sky.png", CYAN)
    urdf = tmp_path / "textured.urdf"
    urdf.write_text(
        TEXTURED_URDF.format(
            obj=tmp_path / "cube.obj",
            tex_dae=tmp_path / "tex.dae",
            colour_dae=tmp_path / "amber.dae",
        )
    )
    vis = recording_visualizer()
    load_robot_visuals(vis, RobotModel(urdf, base="fixed", ee_frame="colour_dae"))
    page_file = tmp_path / "textured.html"
    page_file.write_text(vis.static_html())
    for image in ("skin.png", "sky.png"):
        (tmp_path / image).unlink()  # the page must carry them itself
    with browser_page() as page:
        page.context.set_offline(True)
        page.goto(page_file.as_uri())
        page.wait_for_function("() => window.smcMmCommands > 0")
        maps = """() => ['tex_obj', 'tex_dae'].map(n => {
            const o = viewer.scene_tree.find(['meshcat', 'robot', n, 'visual_0', '<object>'])
                .object;
            const m = [].concat(o.material).find(m => m.map);
            return !!(m && m.map.image && m.map.image.complete && m.map.image.width > 0);
        })"""
        page.wait_for_function(f"() => ({maps})().every(x => x)", timeout=30_000)
        page.evaluate(
            """() => { viewer.hide_background();
                for (const p of [['Grid'], ['Axes']]) {
                    viewer.scene_tree.find(p).object.visible = false; }
                viewer.camera.position.set(3, 2, 0); viewer.controls.target.set(0, 0, 0);
                viewer.controls.update(); viewer.set_dirty(); }"""
        )
        next_frames(page, 4)
        img = take_screenshot(page)
        assert page.js_errors == []
    import os

    if os.environ.get("SMC_DEBUG_PNG"):
        from PIL import Image

        Image.fromarray(img).save(os.environ["SMC_DEBUG_PNG"])
    for rgb in (MAGENTA, CYAN, AMBER):
        assert hue_pixels(img, rgb) > 300, rgb
    px = img.reshape(-1, 3).astype(int)
    grey = (px.max(axis=1) - px.min(axis=1) < 12) & (px.mean(axis=1) > 40) & (px.mean(axis=1) < 215)
    assert grey.sum() < 0.05 * hue_pixels(img, CYAN)  # nothing left in the URDF's grey
