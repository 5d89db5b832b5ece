"""Report figures: the episode figure's steering trace and shared scales, the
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
        assert len(fig.axes) == 2 * (3 + 1)  # per quantity: 3 policy panels and the (E|CC)DF panel
        assert [ax.get_yscale() for ax in fig.axes] == ["log" if log_count else "linear"] * 8
    finally:
        plt.close(fig)


def _axes(fig) -> dict[str, object]:
    return {ax.get_gid(): ax for ax in fig.axes}


@pytest.mark.parametrize("log_count", [False, True])
def test_histogram_small_multiples_and_distribution_lines(small_report, log_count):
    """One panel per policy, each with the Lyapunov law's thin black outline; every policy as an
    (E|CC)DF line in an Okabe-Ito colour, and the 0.5 m line everywhere."""
    from matplotlib.colors import to_hex

    from eval.figures import OKABE_ITO

    ev, _ = small_report
    names = [p["name"] for p in ev.config["policies"]]
    fig = fig_histogram(ev, 3, "line", None, log_count=log_count)
    try:
        axes = _axes(fig)
        for key, source in (("tracking", ev.errors), ("cross", ev.cross_errors)):
            ref = np.abs(source[("lyapunov", 3, "line")])
            for n in names:
                ax = axes[f"hist:{key}:{n}"]
                fills = [p for p in ax.patches if p.get_fill()]
                outlines = [p for p in ax.patches if not p.get_fill()]
                assert len(fills) == 1 and len(outlines) == 1  # the policy, filled; the reference, outlined
                assert to_hex(outlines[0].get_edgecolor()) == "#000000" and outlines[0].get_linewidth() < 1
                colour = to_hex(fills[0].get_facecolor(), keep_alpha=False)
                assert colour == ("#000000" if n == "lyapunov" else OKABE_ITO[names.index(n) - 1])
                assert any(ln.get_xdata()[0] == 0.5 for ln in ax.lines)  # the 0.5 m line
                d = np.abs(source[(n, 3, "line")])
                assert f"{100 * np.mean(d < 0.5):.0f} % < 0.5 m" in [t.get_text() for t in ax.texts]
            # shared axes: one x range for all panels
            assert len({axes[f"hist:{key}:{n}"].get_xlim() for n in names}) == 1
            cdf = axes[f"cdf:{key}"]
            steps = [ln for ln in cdf.lines if ln.get_label() in names]
            assert [ln.get_label() for ln in steps] == names
            assert [to_hex(ln.get_color()) for ln in steps] == ["#000000", *OKABE_ITO[:2]]
            x, y = steps[0].get_xdata(), steps[0].get_ydata()
            np.testing.assert_array_equal(x, np.sort(ref))
            expected = 1.0 - np.arange(ref.size) / ref.size if log_count else np.arange(1, ref.size + 1) / ref.size
            np.testing.assert_allclose(y, expected)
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


@pytest.mark.parametrize("with_mp4", [False, True])
def test_video_block_plays_the_mp4_or_falls_back_to_the_gif(small_report, tmp_path, with_mp4):
    iio = pytest.importorskip("imageio.v3")
    if with_mp4:
        pytest.importorskip("imageio_ffmpeg")
    from eval.video import write_mp4

    ev, _ = small_report
    frames = np.zeros((3, 32, 64, 3), np.uint8)
    frames[1:, :, :32] = 200
    iio.imwrite(tmp_path / "episode.gif", frames, extension=".gif", duration=100)
    mp4 = None
    if with_mp4:
        mp4 = tmp_path / "episode.mp4"
        write_mp4(mp4, list(frames), 10)
        assert len(iio.imread(mp4, index=None, plugin="FFMPEG")) == 3
    write_report(ev, tmp_path, video=tmp_path / "episode.gif", video_mp4=mp4)
    html = (tmp_path / "report.html").read_text()
    md = (tmp_path / "report.md").read_text()
    assert ("<video" in html and "data:video/mp4;base64," in html) == with_mp4
    assert ("data:image/gif;base64," in html) != with_mp4
    assert "![episode.gif](episode.gif)" in md and ("(episode.mp4)" in md) == with_mp4
