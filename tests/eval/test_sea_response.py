"""``eval.sea_response``: the steady-state metric and the sea-state x direction table."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from eval.sea_response import main, sea_response, steady_state_rms


def test_steady_state_rms_uses_only_samples_after_settling():
    t = np.arange(0, 60.1, 0.1)
    e = np.where(t < 30, 10.0, 0.3 * np.sin(t))[:, None] * np.array([1.0, 2.0])
    r = steady_state_rms(e, t, 30.0)
    late = 0.3 * np.sin(t[t >= 30])
    assert r == pytest.approx([math.sqrt(np.mean(late**2)), 2 * math.sqrt(np.mean(late**2))])
    e[-1, 0] = np.nan  # an ended episode's NaN tail is ignored
    assert np.isfinite(steady_state_rms(e, t, 30.0)).all()


def test_the_sea_disturbs_the_line_following_controller():
    """Calm water leaves no steady-state error; sea state 4 beam seas leave much more than
    sea state 2 (first-order sway and yaw wave loads now reach the hull)."""
    res = sea_response("lyapunov", [0, 2, 4], ["beam"], episodes=3, episode_s=60.0)
    m = {r["sea"]: r["mean"] for r in res["rows"]}
    print(f"\nlyapunov beam-sea steady-state RMS: {m}")
    assert m[0] < 1e-3
    assert m[4] > 2 * m[2] > 0.0
    assert all(r["terminated"] == 0 for r in res["rows"])


@pytest.mark.parametrize("argv,needle", [(["--episodes", "1"], "at least 2"), (["--settle-s", "-1"], "settle"),
                                          (["--sea-states", "9"], "sea state"), (["--policy", "nope"], "nope"),
                                          (["--directions", "up"], "invalid choice")])
def test_bad_arguments_exit_2(argv, needle, capsys):
    with pytest.raises(SystemExit) as e:
        rc = main(argv)
        raise SystemExit(rc)
    assert e.value.code == 2
    assert needle in capsys.readouterr().err


def test_json_output(tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["--sea-states", "0", "--directions", "head", "--episodes", "2", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["rows"][0]["direction"] == "head" and data["episodes"] == 2
    assert "| 0 |" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]
