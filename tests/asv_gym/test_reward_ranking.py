"""The default reward ranks controllers as the benchmark's metrics do (issue: a reward that ranks
like the metric). Four controllers of clearly different quality, the same 8 held-out episodes
of the line in sea state 5: lyapunov, los_pid, mpc and a deliberately detuned Lyapunov law
(bandwidth 0.3 rad/s instead of 0.8). Measured (README, reward section): return 794 / 758 / 714 /
612, whole-episode RMS 1.12 / 1.20 / 1.45 / 2.88 m, steady-state RMS 0.88 / 1.05 / 1.35 / 3.05 m
(los_pid, mpc, lyapunov, detuned)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

pytest.importorskip("osqp")

from asv_gym.physics.params import KayakParams  # noqa: E402
from baselines.lyapunov import LyapunovController, LyapunovGains  # noqa: E402
from eval.evaluate import evaluate  # noqa: E402
from eval.policies import PolicySpec, baseline_spec  # noqa: E402


def detuned(env):
    gains = LyapunovGains.design(KayakParams(), env.config.reference_speed_m_s, bandwidth_rad_s=0.3)
    return LyapunovController(env, gains=gains)


@pytest.fixture(scope="module")
def ranked():
    specs = [baseline_spec(n) for n in ("lyapunov", "los_pid", "mpc")]
    specs.append(PolicySpec("detuned", detuned, {"action_mode": "rudder"}, info={"kind": "baseline"}))
    ev = evaluate(specs, [5], ["line"], 8, 0, 120.0, progress=False)
    return {r["policy"]: r["per_episode"] for r in ev.records}


def _order(per_ep, metric, higher_is_better=False):
    means = {n: float(np.mean(v[metric])) for n, v in per_ep.items()}
    return sorted(means, key=lambda n: -means[n] if higher_is_better else means[n])


def test_returns_rank_the_controllers_as_both_rms_metrics_do(ranked):
    by_return = _order(ranked, "episode_return", higher_is_better=True)
    assert by_return == _order(ranked, "rms_error_m")
    assert by_return == _order(ranked, "steady_rms_error_m")
    assert by_return[-1] == "detuned"  # the sanity anchor: the detuned law is last on every measure


def test_returns_agree_with_rms_episode_by_episode(ranked):
    """On the same seed, the controller with the lower whole-episode RMS gets the higher return in
    nearly every pair (measured 0.96 over the three seas of the reward study)."""
    agree = []
    for a, b in itertools.combinations(ranked, 2):
        ra, rb = np.array(ranked[a]["episode_return"]), np.array(ranked[b]["episode_return"])
        ea, eb = np.array(ranked[a]["rms_error_m"]), np.array(ranked[b]["rms_error_m"])
        agree += list((ra > rb) == (ea < eb))
    assert np.mean(agree) >= 0.85, np.mean(agree)
