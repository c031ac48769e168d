"""The experiments' figures draw every run given them, plug-ins included, name
what they draw in their titles, and say in the figure what is missing.
Synthetic runs: the figures read logs only (bh_drake/plots.py)."""
import itertools
from types import SimpleNamespace as NS

import numpy as np
import pytest
from matplotlib.colors import to_hex

from figure_capture import capture_saves
from bh_drake import plots, registry
from bh_drake.hands import hand

PANELS = hand("paper").figure_joints()

PLUGIN = "pd_controller:make_pd"
OK = NS(ok=True, message="")


@pytest.fixture
def drawn(monkeypatch):
    """The Figure objects plots.save is given, by file name."""
    return capture_saves(monkeypatch, plots)


def _texts(fig) -> list[str]:
    """Every string in the figure: titles, legends (figure's and axes'), notes."""
    out = [fig._suptitle.get_text()] if fig._suptitle else []
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]
    out += [t.get_text() for lg in legends for t in lg.get_texts()]
    for ax in fig.axes:
        out += [ax.get_title()] + [t.get_text() for t in ax.texts]
    return out


def joint_run(offset: float, chatter: float = 0.0):
    t = np.linspace(0.0, 1.0, 1001)
    q = np.outer(1 - np.exp(-5 * t), np.full(8, 0.5)) + offset
    tau = np.full((t.size, 8), 0.1) + chatter * (-1.0) ** np.arange(t.size)[:, None]
    return NS(t=t, q=q, tau=tau, metrics={"torque_tv": 1.0 + chatter}, status=OK)


def test_fig3_draws_a_plugin_in_its_own_colour_and_names_it(tmp_path, drawn):
    runs = {"hosm": joint_run(0.0), "smc": joint_run(0.01, 1.0), PLUGIN: joint_run(0.02)}
    plots.fig3(runs, np.full(8, 0.5), tmp_path, PANELS)
    fig = drawn["fig3_joint_q2_sp1.png"]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[:3] == ["HOSM", "SMC", PLUGIN]
    assert "HOSM vs SMC vs " + PLUGIN in " ".join(fig.axes[0].get_title().split())
    assert "CTC" not in fig.axes[0].get_title()          # it did not run
    colors = {line.get_label(): to_hex(line.get_color()) for line in fig.axes[0].lines}
    builtin = {to_hex(e.color) for e in registry.REGISTRY["joint"].values()}
    assert colors[PLUGIN] not in builtin
    assert (tmp_path / "fig3_joint_q2_sp1.png").is_file()


def test_fig5_draws_every_run_and_says_which_of_smc_and_hosm_did_not_run(tmp_path, drawn):
    plots.fig5({"hosm": joint_run(0.0, 0.01), PLUGIN: joint_run(0.0)}, tmp_path, PANELS)
    fig = drawn["fig5_f3_torque_smc_vs_hosm.png"]
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[0].startswith("HOSM:") and titles[1].startswith(PLUGIN + ":")
    assert any(t.startswith("not run: SMC") for t in _texts(fig))


def test_fig5_draws_chattering_as_its_range_with_no_gaps():
    """A sign flip every step: the band spans it, its mean is the average."""
    t = np.arange(3001) * 1e-3
    y = 0.5 + 2.0 * (-1.0) ** np.arange(t.size)
    mid, lo, hi, mean = plots.envelope(t, y)
    assert np.all(lo == -1.5) and np.all(hi == 2.5)
    assert np.allclose(mean, 0.5) and mid.size <= plots.ENVELOPE_BINS + 1


def manip_run(t_size: int, message: str = ""):
    t = np.linspace(0.0, 1.0, t_size)
    e = np.outer(np.exp(-t), [1e-3, 2e-3, 3e-3])
    return NS(t=t, e_p=e, e_R=e, status=NS(ok=not message, message=message))


def test_fig6_names_a_law_that_stopped_before_the_phase(tmp_path, drawn):
    runs = {"hosm": manip_run(100), "ctc": manip_run(0, "object dropped at t=1 s"),
            "mylib:make_law": manip_run(100)}
    plots.fig6(runs, tmp_path)
    fig = drawn["fig6_object_position_error.png"]
    texts = _texts(fig)
    assert any("not drawn: CTC (stopped before the manipulate phase: object dropped" in t
               for t in texts)
    assert "HOSM vs mylib:make_law" in " ".join(fig.axes[0].get_title().split())
    assert {line.get_label() for line in fig.axes[0].lines} >= {"HOSM", "mylib:make_law"}


def test_a_figure_with_no_data_says_so(tmp_path, drawn):
    plots.fig7({"hosm": manip_run(0, "object dropped"), "ctc": manip_run(0, "diverged")},
               tmp_path)
    fig = drawn["fig7_object_orientation_error.png"]
    notes = [t.get_text() for t in fig.axes[0].texts]
    assert len(notes) == 1 and "HOSM" in notes[0] and "CTC" in notes[0]
    assert "no law reached the manipulate phase" in " ".join(fig.axes[0].get_title().split())
    assert (tmp_path / "fig7_object_orientation_error.png").is_file()


def test_fig8_draws_every_grasp_law_with_legends_beside_the_axes(tmp_path, drawn):
    setup = NS(t_grasp=0.5, t_withdraw=1.5, force_targets=np.array([10.0, 10.0, 20.0]),
               plan=NS(geometry="two_against_one"))
    t = np.linspace(0.0, 2.0, 401)
    runs = {name: NS(t=t, normal_forces=np.outer(np.clip(t - 0.5, 0, 1), [10, 10, 20]))
            for name in ("afim", "imc", PLUGIN)}
    plots.fig8(runs, setup, tmp_path)
    fig = drawn["fig8_normal_forces_afim_vs_imc.png"]
    assert "AFIM vs IMC vs " + PLUGIN in " ".join(fig.axes[0].get_title().split())
    for ax in fig.axes:                   # each legend starts right of its axes
        fig.canvas.draw()
        assert ax.get_legend().get_window_extent().x0 >= ax.get_window_extent().x1


def test_the_camera_sees_every_corner_of_the_scene():
    """bh_drake.visualization.camera_pose: each corner of the scene's box is in
    front of the camera and inside Meshcat's field of view, on a 4:3 page."""
    from bh_drake import visualization as vis
    lo, hi = np.array([-0.1, -0.2, 0.0]), np.array([0.1, 0.2, 0.17])
    camera, target = vis.camera_pose(lo, hi)
    forward = (target - camera) / np.linalg.norm(target - camera)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_up = np.tan(np.radians(vis.FIELD_OF_VIEW_DEG / 2))
    for corner in itertools.product(*zip(lo, hi)):
        d = np.asarray(corner) - camera
        depth = d @ forward
        assert depth > 0
        assert abs(d @ up) <= tan_up * depth and abs(d @ right) <= vis.ASPECT * tan_up * depth
    assert camera[2] > hi[2]                   # from above: the grid is not edge-on


def test_the_table_shows_a_run_that_never_settled_as_not_settled():
    from bh_drake.report import format_table, with_effort_limit
    claims = with_effort_limit({"settling_time_s": "c", "peak_torque_nm": "p"}, 2.5)
    text = format_table({"a": {"settling_time_s": 0.4, "settled": True, "peak_torque_nm": 1},
                         "b": {"settling_time_s": 3.0, "settled": False}}, claims)
    header, settling, peak = text.splitlines()
    assert header.split()[-2:] == ["paper's", "claim"]
    assert "0.4" in settling and "> 3 (not settled)" in settling
    assert peak.endswith("(not given; the actuators give 2.5 N m)")


def test_the_loop_map_leaves_a_stopped_run_uncoloured():
    """A dropped grasp's error is the error until the drop: not a cell of the colour scale."""
    row = dict(config="c", experiment="grasp", controller="afim", period_ms=1.0)
    doc = {"periods_ms": [1.0], "delays_ms": [0.0, 1.0], "force_tolerance": 0.05,
           "joint_tolerance_rad": 0.01,
           "rows": [{**row, "delay_ms": 0.0, "ok": True, "holds": True,
                     "object_dropped": False, "force_ss_error_rel": 0.01},
                    {**row, "delay_ms": 1.0, "ok": False, "holds": False,
                     "object_dropped": True, "force_ss_error_rel": 0.02}]}
    grid, fails, stopped = plots._loop_grid(doc, "c", "grasp", "afim")
    np.testing.assert_allclose(grid[0, 0], 0.2)
    assert np.isnan(grid[0, 1]) and stopped == [(0, 1)] and fails == []
    assert to_hex(plots.LOOP_CMAP.get_bad()) not in {to_hex(plots.LOOP_CMAP(x)) for x in (0.0, 1.0)}
