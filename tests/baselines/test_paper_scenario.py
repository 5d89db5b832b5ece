"""The paper's sec. V.A claims, reproduced with the Lyapunov controller.

Scenario: 10 m to starboard of the straight x-axis line, heading +10 deg, default 120 s,
10 wave seeds (``asv_gym.seeds.test_seed(0, 10)``) per sea. The paper's error is the
lateral deviation from the line (``cross_track_error``). Measured with these seeds
(``python -m baselines.paper``): |e| < 1 m for good from 13.5 s (calm) / <= 14.7 s
(paper_consistent); the literal paper sea gets below 1 m by 20.1 s but wave groups whose
yaw moment ((M55 - M44) p q) exceeds the thruster's authority push it out again now and
then (98.96 % of samples after 30 s below 1 m, max 1.66 m); within 0.5 m: 88 % / 88 % /
83 % of all samples, transient included (per seed at least 88 % / 87 % / 57 %).
"""

from __future__ import annotations

import numpy as np
import pytest

SETTLE_BOUND_S = 20.0  # |e| < 1 m from this time on (calm and paper_consistent)
FIRST_BOUND_S = 25.0  # first |e| < 1 m (literal paper sea)


@pytest.mark.parametrize("sea", [0, "paper_consistent"])
def test_converges_below_1m_and_stays(paper_runs, sea):
    res = paper_runs[sea]
    m = res["metrics"]
    assert not res["terminated"].any()
    # every seed is below 1 m from SETTLE_BOUND_S to the end of the 120 s episode
    assert np.all(m["settle_1m_s"] <= SETTLE_BOUND_S), m["settle_1m_s"]
    late = np.abs(res["cross_track_error"][res["time"] >= SETTLE_BOUND_S])
    assert np.all(late < 1.0)
    assert res["time"][-1] == pytest.approx(120.0)


def test_literal_paper_sea_converges_and_mostly_stays(paper_runs):
    # The literal sea (Hs 0.8 m, 0.5 Hz, nearly breaking) has wave groups whose yaw moment
    # exceeds the thruster's authority, so "stays below 1 m" holds for most, not all, samples.
    res = paper_runs["paper"]
    m = res["metrics"]
    assert not res["terminated"].any()
    assert np.all(m["first_below_1m_s"] <= FIRST_BOUND_S), m["first_below_1m_s"]
    late = np.abs(res["cross_track_error"][res["time"] >= 30.0])
    # measured (these 10 seeds): 98.96 % pooled, worst seed 94 %, max 1.66 m; over 30 seeds
    # 97.5 %, worst seed 80 %, max 3.4 m
    assert (late < 1.0).mean() > 0.95
    assert np.all((late < 1.0).mean(axis=0) > 0.75)
    assert late.max() < 5.0


@pytest.mark.parametrize("sea", [0, "paper", "paper_consistent"])
def test_most_errors_below_half_a_meter(paper_runs, sea):
    """Fig. 6: most samples (transient included) within 0.5 m of the line."""
    m = paper_runs[sea]["metrics"]
    assert m["pooled_frac_within_0p5"] > 0.5
    # per seed as well; the literal sea's worst seed is 0.57 with these seeds
    per_seed_min = 0.4 if sea == "paper" else 0.5
    assert np.all(m["frac_within_0p5"] > per_seed_min), m["frac_within_0p5"]


def test_paper_cli_writes_figures(tmp_path):
    from baselines.paper import main

    assert main(["--out", str(tmp_path), "--seeds", "2"]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    for sea in (0, "paper", "paper_consistent"):
        assert f"fig5_{sea}.png" in names and f"fig6_{sea}.png" in names
    assert "summary.json" in names
    assert not [n for n in names if n.startswith(".tmp_")]  # atomic writes leave no temp files
    for n in names:
        if n.endswith(".png"):
            assert (tmp_path / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_paper_summary_fits_80_columns_and_help_shows_defaults(capsys):
    """Issue 9 sec. 6 (failed before: 101-column lines, cut at 80 in a terminal; --help without defaults)."""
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
