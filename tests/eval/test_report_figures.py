"""Report figures (issue 9 sec. 6): the episode figure's steering trace and shared scales, the
histograms' log-count option, and rms_vs_sea_state.png not joining named seas to WMO codes.

Each test failed before the fix: the episode figure had two rows with per-policy scales,
fig_histogram had no log option (nor ``python -m eval --log-hist``), and one line per policy
ran through the WMO codes and the 'paper' seas alike.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest

from eval.report import fig_episode, fig_histogram, fig_rms_vs_sea, sea_positions, write_report


def test_episode_figure_has_a_steering_row_on_shared_scales(small_report):
    ev, _ = small_report
    names = [p["name"] for p in ev.config["policies"]]
    fig = fig_episode(ev, None)
    try:
        axes = np.array(fig.axes).reshape(3, len(names))
        k = ev.showcase_episode
        for j, n in enumerate(names):
            ro = ev.showcase[n]
            m = ~np.isnan(ro["x"][:, k])
            trace = axes[2, j].lines[0]
            np.testing.assert_allclose(trace.get_ydata(), np.degrees(ro["rudder_angle"][m, k]))
            tv = float(np.sum(np.abs(np.diff(ro["rudder_angle"][m, k]))))
            assert f"TV {tv:.1f} rad" in axes[2, j].get_title()
        for row in range(3):  # one y scale per row (and one x scale) for all policies
            assert len({axes[row, j].get_ylim() for j in range(len(names))}) == 1
            assert len({axes[row, j].get_xlim() for j in range(len(names))}) == 1
        lo, hi = axes[2, 0].get_ylim()
        assert lo < -35.0 and hi > 35.0  # the actuator's +-35 deg limits are in view
    finally:
        plt.close(fig)


@pytest.mark.parametrize("log_count", [False, True])
def test_histogram_log_count_option(small_report, log_count):
    ev, _ = small_report
    fig = fig_histogram(ev, 3, "line", None, log_count=log_count)
    try:
        assert [ax.get_yscale() for ax in fig.axes] == ["log" if log_count else "linear"] * 2
    finally:
        plt.close(fig)


def test_log_hist_reaches_the_report(small_report, tmp_path):
    from eval.__main__ import build_parser

    assert build_parser().parse_args(["--log-hist"]).log_hist and not build_parser().parse_args([]).log_hist
    ev, _ = small_report
    write_report(ev, tmp_path, log_hist=True)
    assert "logarithmic count axis" in (tmp_path / "report.md").read_text()


def test_sea_positions_keep_codes_ordinal_and_presets_apart():
    x, codes, presets = sea_positions([0, 3, 5, "paper", "paper_consistent"])
    assert codes == [0, 1, 2] and presets == [3, 4]
    assert list(x) == [0.0, 3.0, 5.0, 6.5, 7.5]
    x, codes, presets = sea_positions(["paper"])
    assert codes == [] and list(x) == [0.0]


def _fake_eval(seas):
    names = ["lyapunov", "los_pid"]
    records = [{"policy": p, "sea_state": s, "trajectory": "line", "rms_error_m": 0.5 + 0.1 * i + 0.01 * j,
                "rms_error_ci95": [0.4, 0.9], "rms_cross_track_m": 0.4, "rms_cross_track_ci95": [None, None]}
               for i, p in enumerate(names) for j, s in enumerate(seas)]
    return SimpleNamespace(config={"policies": [{"name": n} for n in names], "sea_states": seas,
                                   "trajectories": ["line"]}, records=records)


def test_rms_figure_never_joins_named_seas_to_wmo_codes():
    seas = [0, 2, 4, "paper", "paper_consistent"]
    fig = fig_rms_vs_sea(_fake_eval(seas), None)
    try:
        for ax in fig.axes:
            divider = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
            assert len(divider) == 1
            cut = divider[0].get_xdata()[0]
            assert 4 < cut < 5.5
            joined = [ln for ln in ax.lines if ln not in divider and ln.get_linestyle() not in ("None", "none", "")
                      and len(ln.get_xdata()) > 1]
            assert len(joined) == 2  # one line per policy, over the codes only
            for ln in joined:
                assert max(ln.get_xdata()) < cut
            points = [ln for ln in ax.lines if ln.get_marker() == "s"]  # the named seas' markers
            xs = np.concatenate([np.asarray(ln.get_xdata(), float) for ln in points])
            assert len(xs) == 4 and (xs > cut).all()  # two named seas x two policies, unjoined
            assert all(ln.get_linestyle() == "None" for ln in points)
            labels = [t.get_text() for t in ax.get_xticklabels()]
            assert labels == ["WMO 0", "WMO 2", "WMO 4", "paper", "paper_consistent"]
        assert all(math.isfinite(v) for v in fig.axes[0].get_ylim())
    finally:
        plt.close(fig)


def test_html_tables_never_split_a_value_from_its_ci(small_report):
    """Seen in report.html at 1300 px (failed before): '0.57 [0.37,' / '0.75]' on two lines."""
    _, out = small_report
    page = (out / "report.html").read_text()
    assert "td{white-space:nowrap}" in page
    assert page.count("<table") == page.count('<div class="scroll"><table')
