"""report.html's pieces checked against hand values: decimation, limit marker, STL normals."""

from __future__ import annotations

import base64
import gzip
import json
import re

import numpy as np
import pytest
from report_files import posed_result
from test_viewer_scene import synthetic_result

from smc_mm.report_html import decimate_minmax
from smc_mm.viewer.geometry import stl_with_normals
from smc_mm.viewer.scene import saturated_joint

pytest.importorskip("meshcat")


def test_decimation_keeps_every_bucket_extreme():
    """Min-max decimation keeps at most M + 2 points and each bucket's min and max sample."""
    rng = np.random.default_rng(7)
    y = np.cumsum(rng.normal(size=10_001))
    y[1234] = 1e3  # a one-sample spike survives
    y[8765] = -1e3
    idx = decimate_minmax(y, max_points=200)
    assert len(idx) <= 202
    assert np.all(np.diff(idx) > 0) and idx[0] == 0 and idx[-1] == len(y) - 1
    assert 1234 in idx and 8765 in idx
    edges = np.linspace(0, len(y), 101).astype(int)
    for a, b in zip(edges[:-1], edges[1:]):
        assert a + np.argmax(y[a:b]) in idx and a + np.argmin(y[a:b]) in idx


def test_short_traces_are_drawn_whole():
    """A trace within the budget is not decimated at all."""
    assert np.array_equal(decimate_minmax(np.arange(50.0), max_points=48), np.arange(50))


def test_limit_marker_goes_to_the_most_saturated_joint():
    """The marker's coordinate is the argmax of |tau| / limit among those over it, else -1."""

    class R:
        t = np.arange(4.0)
        tau_cmd = np.array([[1.0, 1.0, 1.0], [3.0, 1.0, 9.0], [-3.0, -5.0, 0.0], [0.0, 0.0, 5.0]])
        tau_limit = np.array([[2.0, 2.0, 2.0], [2.0, 2.0, 8.0], [2.0, 2.0, 2.0], [2.0, 2.0, 0.0]])

    # k=1: joint 0 at 1.5x, joint 2 at 1.125x -> 0; k=2: joint 1 at 2.5x; k=3: a zero envelope
    assert saturated_joint(R()).tolist() == [-1, 0, 1, 2]


def test_marker_sits_on_the_saturating_joint(tmp_path):
    """In the recorded replay the marker is at joint 2's origin while only joint 2 saturates."""
    import pinocchio as pin

    from smc_mm.viewer.recorder import recording_visualizer
    from smc_mm.viewer.scene import ReplayScene

    r = synthetic_result(duration=1.0, dt=0.1, saturate=None)
    r.tau_cmd[5, 4] = 2.0 * r.tau_limit[5, 4]  # joint_2 (v index 4) only, at t = 0.5
    scene = ReplayScene(recording_visualizer(), r)
    model = scene.robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, r.q[5])
    j2 = model.getJointId("joint_2")
    assert np.allclose(scene._marker_pose(5)[:3, 3], data.oMi[j2].translation)
    assert np.allclose(scene._marker_pose(4)[:3, 3], scene.robot.frame_position(r.q[4]))


def _stl(normals, triangles) -> bytes:
    facet = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    rec = np.zeros(len(triangles), dtype=facet)
    rec["n"], rec["v"] = normals, triangles
    return b"x" * 80 + np.uint32(len(triangles)).tobytes() + rec.tobytes()


def test_zero_stl_normals_are_recomputed_from_the_winding():
    """A zero facet normal becomes the unit normal of its counter-clockwise vertices."""
    tri = np.array([[[0, 0, 0], [2, 0, 0], [0, 3, 0]], [[0, 0, 0], [0, 0, 1], [0, 1, 0]]], float)
    fixed = stl_with_normals(_stl(np.zeros((2, 3)), tri))
    normals = np.frombuffer(fixed[84:], dtype=np.uint8).reshape(2, 50)[:, :12]
    normals = normals.copy().view("<f4").reshape(2, 3)
    assert np.allclose(normals, [[0, 0, 1], [-1, 0, 0]])
    kept = _stl(np.array([[0, 0, 1.0], [0, 1.0, 0]]), tri)  # set normals stay, even odd ones
    assert stl_with_normals(kept) == kept
    ascii_stl = b"solid t\nfacet normal 0 0 0\nendfacet\nendsolid t\n"
    assert stl_with_normals(ascii_stl) == ascii_stl


def _report_data(text: str) -> dict:
    blob = re.search(r'id="report-data" type="application/octet-stream">([^<]*)<', text)
    return json.loads(gzip.decompress(base64.b64decode(blob.group(1))))


def test_report_shares_the_robot_meshes_between_cases(tmp_path):
    """Two cases of one robot store its meshes once: the second case adds only its motion."""
    from smc_mm.metrics import compute_metrics
    from smc_mm.report_html import ReportCase, render_html_report

    a, b = synthetic_result(duration=0.5), synthetic_result(duration=0.5, saturate=None)
    cases = [
        ReportCase(f"case {i}", r, compute_metrics(r, 0.1).to_dict() | {"label": f"case {i}"})
        for i, r in enumerate((a, b))
    ]
    data = _report_data(render_html_report(cases, title="t", scenario_text="name = 'x'"))
    first, second = (set(c["commands"]) for c in data["cases"])
    meshes = first & second
    assert meshes and len(data["commands"]) == len(first | second)
    assert [c["label"] for c in data["cases"]] == ["case 0", "case 1"]


def test_report_panels_follow_the_result():
    """Panels: ee error, joint errors, torques (+/- envelope per limited joint), base errors."""
    from smc_mm.report_html import case_panels

    r = synthetic_result(duration=1.0, dt=0.01)
    panels = {p["id"]: p for p in case_panels(r)}
    assert list(panels) == ["ee", "joints", "torques", "base"]  # s is NaN: no sliding panel
    ee = panels["ee"]["traces"][0]
    assert max(ee["y"]) == pytest.approx(1e3 * r.ee_error.max(), rel=1e-4)
    names = [t["name"] for t in panels["torques"]["traces"]]
    assert "joint_1 envelope" in names and "joint_2 -envelope" in names
    still = posed_result(r.rebuild_robot(), base_speed=0.0)
    assert "base" not in {p["id"] for p in case_panels(still)}


def test_camera_sees_every_corner_of_the_box_and_no_closer():
    """camera_eye: all 8 corners inside the frustum; 10 % closer, some corner falls outside."""
    from smc_mm.viewer.scene import FOV_DEG, MIN_ASPECT, camera_eye

    size = np.array([2.0, 0.6, 1.4])
    eye = camera_eye(size)
    corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * size / 2

    def inside(eye) -> bool:
        f = -eye / np.linalg.norm(eye)
        r = np.cross(f, [0, 0, 1])
        r /= np.linalg.norm(r)
        w = np.cross(r, f)
        rel = corners - eye
        depth = rel @ f
        tv = np.tan(np.radians(FOV_DEG) / 2)
        return bool(
            np.all(depth > 0)
            and np.all(np.abs(rel @ r) <= depth * tv * MIN_ASPECT + 1e-12)
            and np.all(np.abs(rel @ w) <= depth * tv + 1e-12)
        )

    assert inside(eye) and not inside(0.9 * eye)


def test_summary_legend_clears_the_title_and_joints_get_distinct_colours():
    """summary.png with 12 joints: 12 different bar colours, legend and title do not overlap."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import to_hex

    from smc_mm.plotting.style import SERIES_COLORS

    assert len({to_hex(c) for c in SERIES_COLORS}) == 12
    from smc_mm.plotting import plot_summary

    names = [f"joint_{i}" for i in range(1, 13)]
    rng = np.random.default_rng(3)
    cases = [
        {
            "label": f"case {c}",
            "ee_rms_error_m": 1e-3,
            "ee_max_error_m": 2e-3,
            "joint_names": names,
            "chattering_index": list(rng.uniform(0.1, 1.0, 12)),
            "saturation_margin": list(rng.uniform(0.0, 1.0, 12)),
            "saturated_fraction": list(rng.uniform(0.0, 0.1, 12)),
        }
        for c in range(2)
    ]
    fig = plot_summary(cases)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    legend = fig.legends[0].get_window_extent(renderer)
    assert not title.overlaps(legend)
    colours = {to_hex(p.get_facecolor()) for p in fig.legends[0].get_patches()}
    assert len(colours) == 12
