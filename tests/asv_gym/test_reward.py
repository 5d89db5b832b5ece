"""The reward against the formula documented in ``RewardWeights`` and README, computed by hand.

r = precision exp(-e / scale) + distance (1 - min(e, max_distance) / max_distance)
    - effort (alpha / alpha_max)^2 - rate (d_alpha / (rate_max dt))^2
The reward does not feed back into the physics, so two envs that differ only in their weights
follow the same trajectory and the reward difference isolates one term (its sign included).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from asv_gym import ASVTrackingEnv, ASVTrackingVectorEnv
from asv_gym.envs.reward import RewardWeights, reward_terms

AMAX = math.radians(35.0)  # KayakParams.max_steering_angle_rad
STEP_MAX = math.radians(60.0) * 0.1  # max_steering_rate_rad_s * control_dt: largest rudder change per step
# full left to full right and back; the rate limit makes several steps saturate at 1 rate unit
ACTIONS = [1.0] * 7 + [-1.0, 0.3, 0.0]


def _rollout(weights: RewardWeights, max_distance_m: float = 50.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    env = ASVTrackingEnv(sea_state=0, episode_s=10.0, reward=weights, max_distance_m=max_distance_m)
    _, info = env.reset(seed=0)
    rewards, errors, alphas = [], [], [info["rudder_angle"]]
    for a in ACTIONS:
        _, r, _, _, info = env.step(np.array([a], np.float32))
        rewards.append(r)
        errors.append(info["tracking_error"])
        alphas.append(info["rudder_angle"])
    return np.array(rewards), np.array(errors), np.array(alphas)


def _expected(e: np.ndarray, alpha: np.ndarray, w: RewardWeights, dmax: float = 50.0) -> np.ndarray:
    return (w.precision * np.exp(-e / w.scale_m) + w.distance * (1.0 - np.minimum(e, dmax) / dmax)
            - w.effort * (alpha[1:] / AMAX) ** 2 - w.rate * (np.diff(alpha) / STEP_MAX) ** 2)


def test_reward_is_the_documented_formula_of_the_info_values():
    w = RewardWeights()
    assert (w.precision, w.scale_m, w.distance, w.effort, w.rate) == (0.5, 0.5, 0.5, 0.02, 0.05)
    r, e, alpha = _rollout(w)
    np.testing.assert_allclose(r, _expected(e, alpha, w), rtol=0, atol=1e-12)  # same float64 arithmetic
    da = np.diff(alpha) / STEP_MAX
    # the rollout exercises every term: saturated rate, saturated angle at zero rate, and a reversal
    assert np.isclose(np.abs(da), 1.0).sum() >= 5 and np.isclose(np.abs(alpha[1:]), AMAX).any()
    assert (np.abs(da) < 1e-9).any() and e.min() > 1.0


def test_one_hand_computed_step():
    # step 7: rudder held at +35 deg (d_alpha = 0), e = 4.42619 m (seed 0):
    # 0.5 exp(-4.42619 / 0.5) = 0.5 * 1.4297e-4 = 7.1486e-5; 0.5 (1 - 4.42619 / 50) = 0.4557381; - 0.02 * 1
    r, e, alpha = _rollout(RewardWeights())
    assert alpha[7] == pytest.approx(AMAX) and alpha[6] == pytest.approx(AMAX)
    assert e[6] == pytest.approx(4.42619, abs=1e-5)
    assert r[6] == pytest.approx(7.1486e-5 + 0.4557381 - 0.02, abs=2e-6)


@pytest.mark.parametrize("term", ["effort", "rate", "distance", "precision"])
def test_each_term_has_the_documented_sign_and_size(term):
    zero = {"effort": 0.0, "rate": 0.0, "distance": 0.0, "precision": 0.0, "scale_m": 2.0}  # e ~ 4 m here
    r0, e, alpha = _rollout(RewardWeights(**zero))
    r1, e1, _ = _rollout(RewardWeights(**{**zero, term: 1.0}))
    np.testing.assert_array_equal(e, e1)  # the weights do not change the motion
    assert np.all(r0 == 0.0)
    value = {"effort": -(alpha[1:] / AMAX) ** 2, "rate": -(np.diff(alpha) / STEP_MAX) ** 2,
             "distance": 1.0 - np.minimum(e, 50.0) / 50.0, "precision": np.exp(-e / 2.0)}[term]
    assert np.abs(value).max() > 1e-3  # the term is active in this rollout
    np.testing.assert_allclose(r1 - r0, value, rtol=1e-12, atol=1e-15)


def test_distance_term_reaches_zero_at_max_distance():
    # with max_distance 3 m below the ~4.4 m error the distance term is 0 (capped, never negative)
    # (the env terminates the episode on the first step beyond max_distance, so only one step is seen)
    env = ASVTrackingEnv(sea_state=0, episode_s=10.0, reward=RewardWeights(effort=0.0, rate=0.0, distance=1.0),
                         max_distance_m=3.0)
    env.reset(seed=0)
    _, r, terminated, _, info = env.step(np.zeros(1, np.float32))
    e = info["tracking_error"]
    assert e > 3.0 and terminated
    assert r == pytest.approx(0.5 * math.exp(-e / 0.5), abs=1e-12)


def test_precision_term_is_an_exponential_of_the_documented_scale():
    r2, e, _ = _rollout(RewardWeights(scale_m=2.0, effort=0.0, rate=0.0, distance=0.0, precision=1.0))
    r5, _, _ = _rollout(RewardWeights(scale_m=5.0, effort=0.0, rate=0.0, distance=0.0, precision=1.0))
    np.testing.assert_allclose(r2, np.exp(-e / 2.0), rtol=1e-12)
    np.testing.assert_allclose(r5, np.exp(-e / 5.0), rtol=1e-12)


def test_tracking_part_keeps_a_slope_at_small_and_large_errors():
    """The redesign's point: d r / d e < 0 at 1 cm (precision) and at 20 m (convergence)."""
    w = RewardWeights()

    def track(e: float) -> float:
        return w.precision * math.exp(-e / w.scale_m) + w.distance * (1.0 - min(e, 50.0) / 50.0)

    for e in (0.01, 0.3, 3.0, 20.0, 45.0):
        slope = (track(e + 1e-4) - track(e)) / 1e-4
        assert slope <= -w.distance / 50.0 * 0.999, (e, slope)
    assert (track(0.0) - track(0.1)) > 0.08  # 10 cm cost 0.09: ~ 10x the old Gaussian's 0.0025
    # the documented ~43 m: where the tracking part falls to the largest penalty, effort + rate = 0.07
    assert track(42.9) > w.effort + w.rate > track(43.1)


@pytest.mark.parametrize("field, value", [("scale_m", 0.0), ("precision", -1.0), ("distance", float("nan")),
                                          ("effort", float("inf")), ("rate", -0.1)])
def test_bad_weights_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        RewardWeights(**{field: value})


@pytest.mark.parametrize("field,value,message", [
    ("scale_m", 0.0, r"^RewardWeights\.scale_m = 0\.0 must be a finite number > 0$"),
    ("scale_m", -1.0, r"^RewardWeights\.scale_m = -1\.0 must be a finite number > 0$"),
    ("precision", -0.1, r"^RewardWeights\.precision = -0\.1 must be a finite number >= 0$"),
    ("distance", float("inf"), r"^RewardWeights\.distance = inf must be a finite number >= 0$"),
    ("effort", True, r"^RewardWeights\.effort = True must be a finite number >= 0$"),
    ("rate", "0.1", r"^RewardWeights\.rate = '0\.1' must be a finite number >= 0$"),
])
def test_reward_weights_reject_each_bad_value_by_name_and_range(field, value, message) -> None:
    with pytest.raises(ValueError, match=message):
        RewardWeights(**{field: value})
    RewardWeights(**{field: 0.0 if field != "scale_m" else 1e-9})  # the closed end (or just above 0) is fine


# ---------------------------------------------------------------- the per-term breakdown in info
TERM_KEYS = ("reward_precision", "reward_distance", "reward_effort", "reward_rate")


def _term_rollout(weights: RewardWeights, max_distance_m: float = 50.0):
    env = ASVTrackingEnv(sea_state=3, episode_s=10.0, reward=weights, max_distance_m=max_distance_m)
    _, info = env.reset(seed=0)
    steps = []
    prev = info["rudder_angle"]
    for a in ACTIONS:
        _, r, _, _, info = env.step(np.array([a], np.float32))
        steps.append((r, info, prev))
        prev = info["rudder_angle"]
    return steps


def test_info_terms_sum_to_the_reward_bit_for_bit():
    w = RewardWeights(precision=0.7, scale_m=0.3, distance=0.4, effort=0.03, rate=0.08)  # every term distinct
    for r, info, _ in _term_rollout(w):
        p, d, e, rt = (info[k] for k in TERM_KEYS)
        assert all(type(info[k]) is float for k in TERM_KEYS)
        assert r == p + d + e + rt  # summed left to right, the kernel's order: exactly equal
        assert p > 0.0 and d > 0.0 and e <= 0.0 and rt <= 0.0


def test_each_info_term_is_its_formula():
    w = RewardWeights(precision=0.7, scale_m=0.3, distance=0.4, effort=0.03, rate=0.08)
    steps = _term_rollout(w, max_distance_m=20.0)
    for _, info, prev in steps:
        e, alpha = info["tracking_error"], info["rudder_angle"]
        expected = {"reward_precision": w.precision * math.exp(-e / w.scale_m),
                    "reward_distance": w.distance * (1.0 - min(e, 20.0) / 20.0),
                    "reward_effort": -w.effort * (alpha / AMAX) ** 2,
                    "reward_rate": -w.rate * ((alpha - prev) / STEP_MAX) ** 2}
        for k, v in expected.items():
            assert info[k] == pytest.approx(v, rel=1e-13, abs=1e-16), k
    # the rollout exercises both penalties, at their saturation too
    assert min(info["reward_rate"] for _, info, _ in steps) == pytest.approx(-w.rate)
    assert min(info["reward_effort"] for _, info, _ in steps) == pytest.approx(-w.effort)


def test_reward_terms_by_hand():
    # e = 0.3 m, alpha = amax / 2 after amax / 4: rate = (amax / 4) / step
    amax, step = 0.6, 0.1
    t = reward_terms(0.3, amax / 2, amax / 4, amax, step, 50.0, 0.5, 0.5, 0.5, 0.02, 0.05)
    assert t == pytest.approx((0.5 * math.exp(-0.6), 0.5 * (1.0 - 0.3 / 50.0), -0.02 * 0.25,
                               -0.05 * (0.15 / 0.1) ** 2), rel=1e-15)
    # beyond max_distance the distance term is 0, never negative
    assert reward_terms(80.0, 0.0, 0.0, amax, step, 50.0, 0.5, 0.5, 0.5, 0.02, 0.05)[1] == 0.0


def test_vector_env_reports_the_terms_per_sub_env():
    venv = ASVTrackingVectorEnv(3, sea_state=3, episode_s=10.0)
    venv.reset(seed=4)
    for a in ACTIONS:
        _, r, _, _, info = venv.step(np.full((3, 1), a, np.float32))
        total = info["reward_precision"] + info["reward_distance"] + info["reward_effort"] + info["reward_rate"]
        np.testing.assert_array_equal(r, total)
        assert all(info[f"_{k}"].all() for k in TERM_KEYS)
