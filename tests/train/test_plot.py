"""The learning curve (``train.plot``); the policy loader's hardening is
tests/asv_gym/policy/test_policy_loader.py.

Every test here failed on the code before the fix (the docstring of each says how).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


# ---------------------------------------------------------------------- learning curve
def test_learning_curve_smooths_and_plots_the_rms_tracking_error(trained_runs: dict[str, Path],
                                                                tmp_path: Path) -> None:
    """Before: the window was len // 50 = 1 episode below 100 episodes ("smoothed" = raw) and the monitor's
    rms_tracking_error was not plotted."""
    from train.plot import learning_curve_data, plot_learning_curve, smooth

    rng = np.random.default_rng(0)
    y = rng.normal(0.0, 1.0, 60)
    s, w = smooth(y)
    assert w == 6 and len(s) == 60  # n // 10, at least 5
    np.testing.assert_allclose(s[10], y[5:11].mean())
    # a moving average of w independent unit-variance samples has variance 1/w: well below the raw 1
    assert np.var(s[w:]) < 0.5 * np.var(y)

    run = trained_runs["sac"]
    data = learning_curve_data(run)
    tr = data["train"]
    assert np.isfinite(tr["rms"]).all() and (tr["rms"] > 0).all()
    assert tr["window"] >= min(5, len(tr["rms"])) and tr["window"] > 1
    assert data["validation"]["rms"] is not None and np.isfinite(data["validation"]["rms"]).all()
    assert plot_learning_curve(run, tmp_path / "lc.png").stat().st_size > 1000
