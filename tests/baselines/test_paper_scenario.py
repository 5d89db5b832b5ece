"""The paper's sec. V.A claims, checked with the Lyapunov controller on v1 physics.

Scenario: 10 m to starboard of the straight x-axis line, heading +10 deg, default 120 s,
10 wave seeds (``asv_gym.seeds.test_seed(0, 10)``) per sea. The paper's error is the
lateral deviation from the line (``cross_track_error``). Measured with these seeds
(``python -m baselines.paper``, v1: spectral sea with first-order loads in all six DOF):

* calm: |e| < 1 m for good from 11.7 s; 89.8 % of all samples within 0.5 m;
* ``paper_consistent``: first |e| < 1 m by 12.3 s at the latest; after 30 s 98.1 % of the
  samples below 1 m (worst seed 92.2 %, largest excursion 2.6 m); 78.8 % of all samples within
  0.5 m (worst seed 59.5 %): "most errors below half a meter" holds;
* literal ``paper`` sea (Hs 0.8 m at 0.5 Hz, nearly breaking, 6 m waves on a 3.7 m waterline):
  first |e| < 1 m by 16.2 s, but the sway and yaw wave loads exceed what the rudder can hold:
  after 30 s only 56.7 % of the samples are below 1 m (RMS 2.5 m, excursions to 11.6 m) and
  30.5 % of all samples within 0.5 m: the paper's claim does **not** hold in the literal reading.

Bounds are the measured values with a margin of about 10 % (seeded, so they are stable).
"""

from __future__ import annotations

import numpy as np
import pytest


def test_calm_water_converges_below_1m_and_stays(paper_runs):
    res = paper_runs[0]
    m = res["metrics"]
    assert not res["terminated"].any()
    assert np.all(m["settle_1m_s"] <= 13.0), m["settle_1m_s"]  # measured 11.7 s
    late = np.abs(res["cross_track_error"][res["time"] >= 13.0])
    assert np.all(late < 1.0)
    assert m["pooled_frac_within_0p5"] == pytest.approx(0.898, abs=0.02)
    assert res["time"][-1] == pytest.approx(120.0)


def test_paper_consistent_sea_mostly_stays_below_1m(paper_runs):
    res = paper_runs["paper_consistent"]
    m = res["metrics"]
    assert not res["terminated"].any()
    assert np.all(m["first_below_1m_s"] <= 14.0), m["first_below_1m_s"]  # measured max 12.3 s
    late = np.abs(res["cross_track_error"][res["time"] >= 30.0])
    assert (late < 1.0).mean() > 0.95  # measured 0.981
    assert np.all((late < 1.0).mean(axis=0) > 0.85)  # worst seed 0.922
    assert late.max() < 4.0  # 2.6 m


def test_most_errors_below_half_a_meter_where_the_sea_is_physical(paper_runs):
    """Fig. 6: most samples (transient included) within 0.5 m of the line, in calm water and
    the paper_consistent sea."""
    assert paper_runs[0]["metrics"]["pooled_frac_within_0p5"] > 0.85
    m = paper_runs["paper_consistent"]["metrics"]
    assert m["pooled_frac_within_0p5"] > 0.7  # measured 0.788
    assert np.all(m["frac_within_0p5"] > 0.5), m["frac_within_0p5"]  # worst seed 0.595


def test_literal_paper_sea_defeats_the_claim(paper_runs):
    """The literal 0.8 m / 0.5 Hz sea: the hull converges first, then the waves' sway and yaw
    loads push it off the line; fewer than half of the samples are within 0.5 m."""
    res = paper_runs["paper"]
    m = res["metrics"]
    assert not res["terminated"].any()
    assert np.all(m["first_below_1m_s"] <= 20.0), m["first_below_1m_s"]  # measured max 16.2 s
    assert 0.25 < m["pooled_frac_within_0p5"] < 0.40  # measured 0.305
    late = np.abs(res["cross_track_error"][res["time"] >= 30.0])
    assert 0.45 < (late < 1.0).mean() < 0.70  # measured 0.567


def test_paper_cli_writes_figures(tmp_path, capsys):
    from baselines.paper import main

    assert main(["--out", str(tmp_path), "--seeds", "2"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"paper scenario (sec. V.A), lyapunov, 2 wave seeds, 120 s, figures in {tmp_path}"
    assert out[-1] == "(nev): seeds that never got there; mean and max over the others"
    names = sorted(p.name for p in tmp_path.iterdir())
    for sea in (0, "paper", "paper_consistent"):
        assert f"fig5_{sea}.png" in names and f"fig6_{sea}.png" in names
    assert "summary.json" in names
    assert not [n for n in names if n.startswith(".tmp_")]  # atomic writes leave no temp files
    for n in names:
        if n.endswith(".png"):
            assert (tmp_path / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_paper_summary_fits_80_columns_and_help_shows_defaults(capsys):
    """Hardening (failed before: 101-column lines, cut at 80 in a terminal; --help without defaults)."""
    import pytest

    from baselines.paper import main, summary_lines

    res = [{"sea": s, "metrics": {"first_below_1m_s": np.array([13.5, np.inf, 120.0]),
                                  "settle_1m_s": np.array([np.inf, np.inf, np.inf]),
                                  "frac_within_0p5": np.array([0.88, 0.5, 1.0]), "pooled_frac_within_0p5": 0.79}}
           for s in (0, "paper", "paper_consistent")]
    lines = summary_lines(res)
    assert max(map(len, lines)) <= 80
    assert [ln.split()[0] for ln in lines[2:5]] == ["0", "paper", "paper_consistent"]
    assert lines[2].split()[1:4] == ["66.8", "120.0", "(1)"]  # mean of 13.5 and 120
    assert "never" in lines[2] and "(3)" in lines[2]
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "(default: 10)" in out and "(default: reports/paper)" in out and "(default: lyapunov)" in out


def test_paper_metrics_on_hand_built_traces() -> None:
    """Settling time = the sample after the last one at >= 1 m; inf if that is the last valid one."""
    import math

    from baselines.paper import paper_metrics

    time = np.arange(6) * 0.5
    nan = np.nan
    cross = np.array([[3.0, 0.2, -2.0, 0.1],
                      [-1.5, 0.3, 0.4, 0.1],
                      [0.4, 0.2, 0.3, 0.1],
                      [1.0, 0.6, -1.2, 0.1],  # 1.0 counts as off
                      [0.2, 0.4, 0.2, nan],
                      [-0.3, 0.1, -1.1, nan]])
    m = paper_metrics(cross, time)
    # 0: off until index 3 -> settled from t[4] = 2.0; first below 1 m at t[2] = 1.0
    # 1: never off -> 0; 2: off at the last sample -> inf; 3: never off, padded
    np.testing.assert_array_equal(m["settle_1m_s"], [2.0, 0.0, math.inf, 0.0])
    np.testing.assert_array_equal(m["first_below_1m_s"], [1.0, 0.0, 0.5, 0.0])
    # |e| < 0.5 m: 3/6, 5/6 (0.6 is out), 3/6, 4/4 over the valid samples
    np.testing.assert_allclose(m["frac_within_0p5"], [3 / 6, 5 / 6, 3 / 6, 1.0])
    assert m["pooled_frac_within_0p5"] == pytest.approx(15 / 22)
    # an episode that is off to its last valid sample (the NaN padding after it) never settled
    m = paper_metrics(np.array([[0.1], [2.0], [nan]]), time[:3])
    assert m["settle_1m_s"][0] == math.inf and m["first_below_1m_s"][0] == 0.0
