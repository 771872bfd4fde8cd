"""Figures of smc_mm.plotting, on synthetic results built from the paper's robot in closed form."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # test-only: headless; library code never selects a backend

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from smc_mm.errors import ConfigError  # noqa: E402
from smc_mm.plotting import (  # noqa: E402
    case_label,
    plot_angles,
    plot_case,
    plot_errors,
    plot_paths,
    plot_summary,
    plot_torques,
    save_figures,
)
from smc_mm.result import SimulationResult  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
B, L1, L2 = 0.25, 0.5, 0.5
K = np.array([[34.67, 12.21], [6.45, 2.4]])  # Eq. 23: |tau_i| <= max(0, Ki1 - Ki2 |qd_i|)
NAMES = ("base_x", "base_y", "base_yaw", "joint_1", "joint_2")


def _fk(base, q):
    """World ee position of the 2-link arm on a planar base (closed form)."""
    c, s = np.cos(base[:, 2]), np.sin(base[:, 2])
    lx = B + L1 * np.cos(q[:, 0]) + L2 * np.cos(q[:, 0] + q[:, 1])
    ly = L1 * np.sin(q[:, 0]) + L2 * np.sin(q[:, 0] + q[:, 1])
    x, y = base[:, 0] + c * lx - s * ly, base[:, 1] + s * lx + c * ly
    return np.column_stack([x, y, np.full_like(x, 0.3)])


def make_result(n=2001, dt=1e-3, lam=50.0, k=10.0, chatter=0.0, yaw0=0.0, fixed=False, seed=0):
    """A consistent synthetic run: base along x at 0.1 m/s, ee on a 0.15 m circle (analytic IK)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    base_ref = np.zeros((n, 3)) if fixed else np.column_stack([0.1 * t, 0 * t, yaw0 + 0 * t])
    w = 2 * np.pi / 5.0
    cx, cy = B + 0.6 + 0.15 * np.cos(w * t), 0.15 * np.sin(w * t)  # ee target, base frame
    c2 = ((cx - B) ** 2 + cy**2 - L1**2 - L2**2) / (2 * L1 * L2)
    q2 = np.arccos(c2)
    q1 = np.arctan2(cy, cx - B) - np.arctan2(L2 * np.sin(q2), L1 + L2 * np.cos(q2))
    z_ref = np.column_stack([base_ref, q1, q2])
    e = np.zeros((n, 5))
    e[:, 3:] = 0.1 * np.exp(-lam * t)[:, None]
    e[:, :2] = 0.0 if fixed else 1e-3 * np.exp(-lam * t)[:, None]
    z = z_ref + e
    z[:, 2] = (z[:, 2] + np.pi) % (2 * np.pi) - np.pi  # yaw stored wrapped, as the simulator does
    zd = np.gradient(z_ref, dt, axis=0)
    tau_cmd = np.zeros((n, 5))
    chat = chatter * np.sign(np.sin(700 * t))
    tau_cmd[:, 3] = 20 * np.sin(3 * t) + chat + 2 * np.exp(-lam * t) * k
    tau_cmd[:, 4] = 3 * np.cos(3 * t) + 0.1 * rng.standard_normal(n)
    tau_limit = np.full((n, 5), np.inf)
    tau_limit[:, 3:] = np.maximum(0.0, K[:, 0] - K[:, 1] * np.abs(zd[:, 3:]))
    tau_applied = np.clip(tau_cmd, -tau_limit, tau_limit)
    s = np.gradient(e, dt, axis=0) + lam * e
    base_pose = np.zeros((n, 3)) if fixed else z[:, :3].copy()
    return SimulationResult(
        t=t,
        q=np.zeros((n, 6)),
        v=np.zeros((n, 5)),
        z=z,
        zd=zd,
        z_ref=z_ref,
        zd_ref=zd,
        zdd_ref=np.zeros((n, 5)),
        tau_cmd=tau_cmd,
        tau_applied=tau_applied,
        tau_limit=tau_limit,
        s=s,
        ee_pos=_fk(base_pose, z[:, 3:]),
        ee_ref=_fk(base_ref, z_ref[:, 3:]),
        base_pose=base_pose,
        base_ref=base_ref,
        coordinate_names=NAMES,
        arm_index=np.array([3, 4]),
        metadata={
            "angular": [False, False, True, False, False],
            "robot": {"base": "fixed" if fixed else "planar"},
            "controller": {"lambda": [lam] * 5, "k": [k] * 5},
        },
    )


def _case(lam, k, rms, chat, margin, frac=(0.0, 0.0)):
    return {
        "lambda": lam,
        "k": k,
        "switching": "arctan",
        "boundary": 0.1,
        "ee_rms_error_m": rms,
        "ee_max_error_m": 3 * rms,
        "chattering_index": list(chat),
        "saturation_margin": list(margin),
        "saturated_fraction": list(frac),
    }


CASES = [
    _case(50, 10, 1e-3, (0.1, 0.05), (0.5, 0.6)),
    _case(20, 50, 2e-3, (0.3, 0.1), (0.1, 0.2)),
    _case(50, 100, 1e-3, (5.0, 2.0), (0.02, 0.05), (0.1, 0.0)),
    _case(100, 100, 5e-4, (40.0, 12.0), (0.0, 0.0), (0.3, 0.2)),
]


@pytest.fixture(autouse=True)
def _close_all():
    yield
    plt.close("all")


def _by_gid(ax, gid):
    return [ln for ln in ax.get_lines() if ln.get_gid() == gid]


def test_paths_show_ee_and_base_against_dashed_references():
    """Paths are the world x-y data of ee and base, references dashed; equal aspect, units."""
    r = make_result()
    ax = plot_paths(r).axes[0]
    xy = {ln.get_label(): ln for ln in ax.get_lines()}
    np.testing.assert_array_equal(xy["end effector"].get_xydata(), r.ee_pos[:, :2])
    np.testing.assert_array_equal(xy["base"].get_xydata(), r.base_pose[:, :2])
    for gid, ref in (("ee_ref", r.ee_ref), ("base_ref", r.base_ref)):
        (line,) = _by_gid(ax, gid)
        assert line.get_linestyle() == "--"
        np.testing.assert_array_equal(line.get_xydata(), ref[:, :2])
    assert ax.get_aspect() == 1.0
    assert "[m]" in ax.get_xlabel() and "[m]" in ax.get_ylabel()
    assert {"end effector", "base", "reference"} <= {t.get_text() for t in ax.get_legend().texts}


def test_paths_draws_into_given_axes_and_skips_a_fixed_base():
    """With ax given, that axes' figure is returned; a fixed base draws no base path."""
    fig, ax = plt.subplots()
    out = plot_paths(make_result(fixed=True), ax=ax)
    assert out is fig and len(fig.axes) == 1
    assert "base" not in [ln.get_label() for ln in ax.get_lines()]


def test_torques_envelope_equals_plus_minus_limit_and_applied_is_solid():
    """One axes per arm joint; dotted envelope lines carry exactly +tau_limit and -tau_limit."""
    r = make_result(chatter=30.0)
    fig = plot_torques(r)
    assert len(fig.axes) == 2
    for ax, j in zip(fig.axes, r.arm_index):
        (up,), (lo,) = _by_gid(ax, "limit_upper"), _by_gid(ax, "limit_lower")
        assert up.get_linestyle() == ":" and lo.get_linestyle() == ":"
        np.testing.assert_array_equal(up.get_ydata(), r.tau_limit[:, j])
        np.testing.assert_array_equal(lo.get_ydata(), -r.tau_limit[:, j])
        np.testing.assert_array_equal(_by_gid(ax, "applied")[0].get_ydata(), r.tau_applied[:, j])
        assert "N m" in ax.get_ylabel()
    assert fig.axes[-1].get_xlabel() == "time [s]"
    # joint 1 saturates (chatter 30 N m on top of 20 N m > 34.67): commanded is drawn, faintly
    (cmd,) = _by_gid(fig.axes[0], "commanded")
    assert cmd.get_alpha() < 1
    np.testing.assert_array_equal(cmd.get_ydata(), r.tau_cmd[:, 3])


def test_torques_skip_infinite_limits_and_equal_commanded():
    """Unlimited joints draw no envelope; a partly infinite one has gaps; no saturation, no cmd."""
    r = make_result()
    r.tau_limit[:, 4] = np.inf
    r.tau_limit[:1000, 3] = np.inf
    r.tau_applied[:] = r.tau_cmd
    fig = plot_torques(r)
    assert _by_gid(fig.axes[1], "limit_upper") == [] and _by_gid(fig.axes[1], "limit_lower") == []
    up = _by_gid(fig.axes[0], "limit_upper")[0].get_ydata()
    assert np.isnan(up[:1000]).all() and np.array_equal(up[1000:], r.tau_limit[1000:, 3])
    assert all(_by_gid(ax, "commanded") == [] for ax in fig.axes)


def test_angles_unwrap_heading_and_show_joint_references():
    """Heading row plus one per joint; a heading wrapped at +-pi is drawn continuous (true yaw)."""
    r = make_result()
    r.base_ref[:, 2] = np.pi - 0.05 + 0.1 * r.t  # crosses +pi at t = 0.5 s
    r.base_pose[:, 2] = (r.base_ref[:, 2] + np.pi) % (2 * np.pi) - np.pi
    fig = plot_angles(r)
    assert len(fig.axes) == 3
    heading = _by_gid(fig.axes[0], "actual")[0].get_ydata()
    np.testing.assert_allclose(heading, r.base_ref[:, 2], atol=1e-12)
    for ax, j in zip(fig.axes[1:], r.arm_index):
        np.testing.assert_array_equal(_by_gid(ax, "actual")[0].get_ydata(), r.z[:, j])
        (ref,) = _by_gid(ax, "reference")
        assert ref.get_linestyle() == "--"
        np.testing.assert_array_equal(ref.get_ydata(), r.z_ref[:, j])
        assert "[rad]" in ax.get_ylabel()
    assert len(plot_angles(make_result(fixed=True)).axes) == 2


def test_errors_log_scale_ee_norm_and_sliding_variables():
    """Row 1 is ||ee - ee_ref|| on a log axis; rows 2-3 hold |s_i|; NaN s gives a note."""
    r = make_result()
    fig = plot_errors(r)
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    norm = np.sqrt(((r.ee_pos - r.ee_ref) ** 2).sum(axis=1))
    np.testing.assert_allclose(_by_gid(ax, "ee_error")[0].get_ydata(), norm)
    for i in range(5):
        owner = fig.axes[1] if i >= 3 else fig.axes[2]
        np.testing.assert_array_equal(_by_gid(owner, f"s{i}")[0].get_ydata(), np.abs(r.s[:, i]))
    r.s[:] = np.nan
    texts = [t.get_text() for ax in plot_errors(r).axes for t in ax.texts]
    assert any("no sliding variables" in t for t in texts)


def test_plot_case_returns_four_titled_figures_and_never_shows(monkeypatch):
    """plot_case gives paths/torques/angles/errors titled with the gains, without plt.show()."""
    monkeypatch.setattr(plt, "show", lambda *a, **k: pytest.fail("show() called"))
    figs = plot_case(make_result(lam=50, k=10))
    assert set(figs) == {"paths", "torques", "angles", "errors"}
    assert "(λ=50, k=10)" in figs["paths"].axes[0].get_title()
    assert "(λ=50, k=10)" in figs["torques"].get_suptitle()
    assert "custom" in plot_case(make_result(), title="custom")["angles"].get_suptitle()


def test_no_arm_joints_is_a_config_error():
    """A result without arm joints cannot give torque plots."""
    r = make_result()
    r.arm_index = np.array([], dtype=int)
    with pytest.raises(ConfigError, match="no arm joints"):
        plot_torques(r)


def test_case_label():
    """Labels read (λ=50, k=10); switching/boundary appear only when asked; 'label' wins."""
    assert case_label({"lambda": 50, "k": 10.0}) == "(λ=50, k=10)"
    with_phi = case_label({"lambda": 50, "k": 10, "boundary": 0.05}, ("boundary",))
    assert with_phi == "(λ=50, k=10, Φ=0.05)"
    assert case_label({"label": "paper 1", "lambda": 1, "k": 2}) == "paper 1"
    with pytest.raises(ConfigError, match="lacks"):
        case_label({"k": 1})


def _bars(ax, label):
    (container,) = [c for c in ax.containers if c.get_label() == label]
    return np.array([p.get_height() for p in container])


def test_summary_bars_equal_the_metrics():
    """Bar heights are the metrics (RMS in mm, fraction in %); ticks are the case labels."""
    fig = plot_summary(CASES)
    ax_err, ax_chat, ax_margin, ax_frac = fig.axes
    np.testing.assert_allclose(_bars(ax_err, "RMS"), [1.0, 2.0, 1.0, 0.5])
    np.testing.assert_allclose(_by_gid(ax_err, "ee_max")[0].get_ydata(), [3.0, 6.0, 3.0, 1.5])
    np.testing.assert_allclose(_bars(ax_chat, "joint 2"), [0.05, 0.1, 2.0, 12.0])
    assert ax_chat.get_yscale() == "log"  # spans > 2 decades
    np.testing.assert_allclose(_bars(ax_margin, "joint 1"), [0.5, 0.1, 0.02, 0.0])
    np.testing.assert_allclose(_bars(ax_frac, "joint 1"), [0.0, 0.0, 10.0, 30.0])
    ticks = [t.get_text() for t in ax_chat.get_xticklabels()]
    labels = ["(λ=50, k=10)", "(λ=20, k=50)", "(λ=50, k=100)", "(λ=100, k=100)"]
    assert [t.replace("\n", " ") for t in ticks] == labels


def test_summary_overlays_joint1_torque_of_each_run_in_window():
    """With results, a panel overlays joint-1 applied torque of every case inside the window."""
    results = [make_result(lam=c["lambda"], k=c["k"], n=401) for c in CASES]
    fig = plot_summary(CASES, results, window=(0.1, 0.2))
    ax = fig.axes[-1]
    lines = ax.get_lines()
    ticks = [t.get_text().replace("\n", " ") for t in fig.axes[1].get_xticklabels()]
    assert [ln.get_label() for ln in lines] == ticks
    t = results[0].t
    keep = (t >= 0.1) & (t <= 0.2)
    for line, r in zip(lines, results):
        np.testing.assert_array_equal(line.get_xdata(), t[keep])
        np.testing.assert_array_equal(line.get_ydata(), r.tau_applied[keep, 3])
    assert "joint 1" in ax.get_title() and "N m" in ax.get_ylabel()


def test_summary_names_a_prismatic_first_joint_force_in_newtons():
    """A first arm joint in metres (a prismatic torso) is drawn as a force [N], not a torque."""
    results = [make_result(n=401)]
    fig = plot_summary(CASES[:1], results, window=(0.1, 0.2))
    assert "N m" in fig.axes[-1].get_ylabel()
    limits = {NAMES[3]: {"unit": "m"}}
    results[0].metadata["joint_limits"] = limits
    fig = plot_summary(CASES[:1], results, window=(0.1, 0.2))
    ax = fig.axes[-1]
    assert ax.get_ylabel() == "applied force [N]" and "force" in ax.get_title()


@pytest.mark.parametrize(
    "cases, results, window, match",
    [
        ([], None, None, "non-empty"),
        ([{"ee_rms_error_m": 1.0}], None, None, "lacks"),
        ([CASES[0], {**CASES[1], "chattering_index": [1.0]}], None, None, "one per arm joint"),
        (CASES[:2], "one", None, "results for 2 cases"),
        (CASES[:1], "one", (5.0, 6.0), "holds no sample"),
        (CASES[:1], "one", (0.2, 0.1), "t_end > t_start"),
    ],
)
def test_summary_rejects_bad_input(cases, results, window, match):
    """Bad cases, results or window raise ConfigError naming the problem."""
    if results == "one":
        results = [make_result(n=201)]
    with pytest.raises(ConfigError, match=match):
        plot_summary(cases, results, window=window)


def test_save_figures_writes_pngs_and_closes(tmp_path):
    """Each figure becomes <name>.png with a PNG signature; all figures are closed afterwards."""
    figs = plot_case(make_result(n=301))
    paths = save_figures(figs, tmp_path / "out", dpi=60)
    assert [p.name for p in paths] == [f"{n}.png" for n in figs]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_SIGNATURE and len(data) > 1000
    assert sorted(x.name for x in (tmp_path / "out").iterdir()) == sorted(p.name for p in paths)
    assert not any(plt.fignum_exists(f.number) for f in figs.values())


def test_save_figures_bad_format_writes_nothing(tmp_path):
    """An unknown format is a ConfigError listing valid ones; no file is created."""
    figs = {"paths": plot_paths(make_result(n=101))}
    with pytest.raises(ConfigError, match="unknown figure format 'bogus'; valid: .*png"):
        save_figures(figs, tmp_path, fmt="bogus")
    assert list(tmp_path.iterdir()) == []
    assert not plt.fignum_exists(figs["paths"].number)


@pytest.mark.parametrize("kw, match", [({"dpi": 0}, "dpi"), ({"dpi": float("nan")}, "dpi")])
def test_save_figures_bad_dpi(tmp_path, kw, match):
    """A non-positive dpi is refused before writing."""
    with pytest.raises(ConfigError, match=match):
        save_figures({"a": plot_paths(make_result(n=101))}, tmp_path, **kw)
    assert list(tmp_path.iterdir()) == []


def test_save_figures_failure_mid_write_leaves_no_partial_file(tmp_path):
    """A savefig that writes half a file and fails leaves the directory as before (atomic)."""
    good, bad = plot_paths(make_result(n=101)), plot_paths(make_result(n=101))

    def broken(path, **kwargs):
        with open(path, "wb") as fh:
            fh.write(PNG_SIGNATURE)
        raise ValueError("simulated encoder failure")

    bad.savefig = broken
    with pytest.raises(ConfigError, match="cannot save figure 'second' as png"):
        save_figures({"first": good, "second": bad}, tmp_path)
    assert [p.name for p in tmp_path.iterdir()] == ["first.png"]


def test_save_figures_rejects_bad_names(tmp_path):
    """Names must be plain file stems (no path separators)."""
    with pytest.raises(ConfigError, match="bad figure name"):
        save_figures({"../x": plot_paths(make_result(n=101))}, tmp_path)


def test_figures_compose_into_subfigures():
    """Figure-level plots draw into a given SubFigure and return it (one figure, many panels)."""
    fig = plt.figure(figsize=(12, 6), layout="constrained")
    left, right = fig.subfigures(1, 2)
    r = make_result(n=201)
    assert plot_torques(r, fig=left) is left and plot_angles(r, fig=right) is right
    assert len(fig.axes) == 5
    assert "(λ=50, k=10)" in left.get_suptitle()  # default title from metadata["controller"]
    assert plot_errors(r, title="").get_suptitle() == "Tracking error and sliding variables"


def test_default_title_from_metadata():
    """A per-coordinate gain list shows once when uniform, in full otherwise; 'label' wins."""
    from smc_mm.plotting.case import default_title

    r = make_result(n=11)
    assert default_title(r) == "(λ=50, k=10)"
    r.metadata["controller"]["k"] = [1, 1, 1, 10, 20]
    assert default_title(r) == "(λ=50, k=[1, 1, 1, 10, 20])"
    r.metadata["label"] = "paper case 1"
    assert default_title(r) == "paper case 1"
    r.metadata = {"controller": {"law": "computed_torque", "kp": [1.0]}}
    assert default_title(r) is None
