"""report.html in headless Chromium: offline, one time cursor, case selector, robots framed.

One report holds three short cases (the paper's robot driving, PR2 and TIAGo swaying their
arms); one page on it serves every test.  Robot pixels are those that differ from the white
page once the background, grid, axes, paths and legend are hidden.
"""

from __future__ import annotations

import numpy as np
import pytest
from browser import browser_page, changed_fraction, next_frames
from report_files import posed_result
from test_viewer_scene import synthetic_result

pytest.importorskip("meshcat")
pytestmark = pytest.mark.browser

PANE = "#meshcat-pane canvas"


def _pr2():
    from smc_mm.robot import RobotModel
    from smc_mm.robot.presets import example_robot_data_dir

    urdf = example_robot_data_dir() / "robots/pr2_description/urdf/pr2.urdf"
    arm = ["r_shoulder_pan_joint", "r_shoulder_lift_joint", "r_upper_arm_roll_joint"]
    return RobotModel(urdf, base="planar", ee_frame="r_gripper_tool_frame", joints=arm)


@pytest.fixture(scope="module")
def report_file(tmp_path_factory):
    from smc_mm.metrics import compute_metrics
    from smc_mm.report_html import ReportCase, write_html_report
    from smc_mm.robot import RobotModel

    results = {
        "paper robot": synthetic_result(duration=1.0, dt=0.02),
        "PR2": posed_result(_pr2(), duration=0.5, dt=0.05),
        "TIAGo": posed_result(RobotModel.from_name("tiago"), duration=0.5, dt=0.05),
    }
    cases = [
        ReportCase(name, r, compute_metrics(r, 0.1).to_dict() | {"label": name})
        for name, r in results.items()
    ]
    path = tmp_path_factory.mktemp("report") / "report.html"
    return write_html_report(path, cases, title="browser test", scenario_text="name = 'test'")


@pytest.fixture(scope="module")
def page(report_file):
    """The report opened offline; every request that is not file:// is recorded and refused."""
    with browser_page() as page:
        page.set_viewport_size({"width": 1200, "height": 800})
        page.console_errors = [], []
        page.on(
            "console", lambda m: page.console_errors[0].append(m.text) if m.type == "error" else 0
        )

        def refuse(route):
            if not route.request.url.startswith(("file:", "data:", "blob:")):
                page.console_errors[1].append(route.request.url)
                return route.abort()
            return route.continue_()

        page.context.set_offline(True)
        page.route("**/*", refuse)
        page.goto(report_file.as_uri())
        page.wait_for_function("() => window.smcReport && window.smcReport.ready", timeout=120_000)
        next_frames(page, 3)
        yield page


def _select(page, i: int) -> None:
    page.select_option("#case", str(i))
    page.wait_for_function(f"() => window.smcReport.case === {i}")
    next_frames(page, 4)


def _slide(page, t: float) -> None:
    page.evaluate(
        """(t) => { const s = document.getElementById('time'); s.value = t;
                    s.dispatchEvent(new Event('input')); }""",
        t,
    )
    next_frames(page, 4)


def _pane(page) -> np.ndarray:
    import io

    from PIL import Image

    png = page.locator(PANE).screenshot(type="png")
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def _robot_only(page) -> np.ndarray:
    """The pane with only the robot drawn, on white; restored afterwards."""
    hide = """(on) => {
        const tree = viewer.scene_tree;
        for (const p of [['Grid'], ['Axes'], ['meshcat', 'smc_mm', 'paths'],
                         ['meshcat', 'smc_mm', 'saturation']]) {
            tree.find(p).object.visible = !on;
        }
        if (on) viewer.hide_background(); else viewer.show_background();
        viewer.gui.domElement.style.display = on ? 'none' : '';
        document.getElementById('legend3d').style.display = on ? 'none' : '';
        viewer.set_dirty();
    }"""
    page.evaluate(hide, True)
    next_frames(page, 4)
    img = _pane(page)
    page.evaluate(hide, False)
    next_frames(page, 2)
    return img


def _robot_mask(img: np.ndarray) -> np.ndarray:
    return (255 - img.astype(int)).max(axis=2) > 30


def test_loads_offline_without_errors(page):
    """No uncaught error, no console error, no request leaving file:// (network disabled)."""
    errors, requests = page.console_errors
    assert page.js_errors == [] and errors == [] and requests == []
    assert page.evaluate("() => window.smcReport.data.cases.length") == 3


def test_time_slider_moves_the_robot_and_every_cursor(page):
    """Moving the slider re-poses the robot and puts every plot's cursor at that time."""
    _select(page, 0)
    _slide(page, 0.0)
    before = _pane(page)
    _slide(page, 0.8)
    after = _pane(page)
    assert changed_fraction(before, after) > 0.002
    cursors = page.evaluate(
        "() => Array.from(document.querySelectorAll('.plot')).map(d => d.layout.shapes[0].x0)"
    )
    assert len(cursors) >= 3 and np.allclose(cursors, 0.8)
    assert page.evaluate("() => viewer.animator.actions[0].time") == pytest.approx(0.8)


def test_clicking_a_plot_moves_the_replay(page):
    """A click at a time on a plot seeks the replay (and the cursor) to about that time."""
    _select(page, 0)
    _slide(page, 0.0)
    box = page.locator("#plot-ee .nsewdrag").bounding_box()
    page.mouse.move(box["x"] + 0.75 * box["width"], box["y"] + 0.5 * box["height"])
    page.mouse.click(box["x"] + 0.75 * box["width"], box["y"] + 0.5 * box["height"])
    next_frames(page, 3)
    t = page.evaluate("() => window.smcReport.time")
    assert 0.6 < t < 0.9
    assert page.evaluate("() => viewer.animator.actions[0].time") == pytest.approx(t)


def test_selecting_a_case_changes_the_robot_drawn(page):
    """The paper robot, PR2 and TIAGo look different in the same pane."""
    images = []
    for i in range(3):
        _select(page, i)
        images.append(_robot_only(page))
    for a, b in ((0, 1), (1, 2), (0, 2)):
        assert changed_fraction(images[a], images[b]) > 0.02


@pytest.mark.parametrize("case", [0, 1, 2], ids=["paper", "pr2", "tiago"])
def test_robot_is_framed_whole(page, case):
    """No robot pixel touches the pane's edge, and the robot fills a fair part of it."""
    _select(page, case)
    _slide(page, 0.0)
    mask = _robot_mask(_robot_only(page))[1:-1, 1:-1]  # the outer pixel: the header's border
    border = np.concatenate(
        [mask[:3].ravel(), mask[-3:].ravel(), mask[:, :3].ravel(), mask[:, -3:].ravel()]
    )
    assert not border.any()
    assert mask.mean() > 0.01


def test_pr2_meshes_are_not_black(page):
    """PR2's meshes (STL files with zero normals) are lit and coloured: few robot pixels are
    black, the shading varies over the surfaces (not flat), and the URDF's blue, green and red
    materials each cover part of the robot."""
    from browser import hue_pixels

    _select(page, 1)
    img = _robot_only(page)
    robot = img[_robot_mask(img)].astype(int)
    black = robot.max(axis=1) < 45
    assert len(robot) > 2000 and black.mean() < 0.08
    luma = robot @ np.array([0.299, 0.587, 0.114])
    assert luma.std() > 15  # lit from one side: not one flat tone
    hues = {name: hue_pixels(robot[None], rgb) for name, rgb in
            (("blue", (0, 0, 204)), ("green", (0, 204, 0)), ("red", (204, 0, 0)))}  # fmt: skip
    assert sum(n > 100 for n in hues.values()) >= 2, hues


def test_follow_the_base_moves_the_camera_with_it(page):
    """With "follow the base" on, the camera and its target move by the base's displacement."""
    _select(page, 0)  # the paper robot drives along world x at 0.1 m/s
    _slide(page, 0.0)
    page.check("#follow")
    next_frames(page, 3)
    cam = "() => [viewer.camera.position.x, viewer.controls.target.x]"
    before = page.evaluate(cam)
    _slide(page, 0.8)
    after = page.evaluate(cam)
    page.uncheck("#follow")
    # world x is the camera parent's local x (meshcat's "rotated" frame: x, z, -y)
    assert np.allclose(np.subtract(after, before), 0.08, atol=0.01)


def test_compare_report_loads_offline_and_its_league_sorts(tmp_path):
    """A compare report (league section, no sweep data): no error offline; a header sorts."""
    from smc_mm.compare.report import league_section
    from smc_mm.compare.stats import METRICS
    from smc_mm.metrics import compute_metrics
    from smc_mm.report_html import ReportCase, write_html_report

    r = synthetic_result(duration=0.5, dt=0.05)
    cases = [ReportCase(n, r, compute_metrics(r, 0.1).to_dict() | {"label": n}) for n in "ab"]
    league = []
    for i, (name, rate) in enumerate((("a", 0.4), ("b", 0.1))):
        row = {"controller": name, "law": "smc", "failed": i, "failure_rate": rate,
               "failure_rate_lo": 0.0, "failure_rate_hi": 1.0}  # fmt: skip
        for k in METRICS:
            row |= {f"{k}_mean": 1.0 + i, f"{k}_lo": 0.5, f"{k}_hi": 2.5}
        league.append(row)
    section = league_section(league, 0.95, 5, {"draw": 2, "params": {"mass_scale": 1.1}})
    path = write_html_report(tmp_path / "report.html", cases, title="compare", sweep=section)
    with browser_page() as page:
        errors = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else 0)
        page.context.set_offline(True)
        page.goto(path.as_uri())
        page.wait_for_function("() => window.smcReport && window.smcReport.ready", timeout=120_000)
        names = "() => [...document.querySelectorAll('#league-table tbody tr')]" \
            ".map(r => r.cells[0].textContent)"  # fmt: skip
        assert page.evaluate(names) == ["a", "b"]
        page.click("#league-table th:nth-last-child(3)")  # failure rate: ascending
        assert page.evaluate(names) == ["b", "a"]
        assert page.js_errors == [] and errors == []
