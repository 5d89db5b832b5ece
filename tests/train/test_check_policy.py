"""``train.check_policy``: the trainer's quick held-out check of an exported policy."""

from __future__ import annotations

from pathlib import Path

from train import load_policy
from train.check_policy import evaluate_policy_rms


def test_evaluate_exported_policy_on_held_out_seeds(trained_runs: dict[str, Path]) -> None:
    policy = load_policy(trained_runs["sac"] / "export")
    res = evaluate_policy_rms(policy, 3, "line", episodes=3, episode_s=5.0)
    assert res["seeds"] == "test_seeds(3, 0)" and res["episodes"] == 3
    assert 0 < res["rms_tracking_error_mean"] <= res["rms_tracking_error_max"]
    val = evaluate_policy_rms(policy, 3, "line", episodes=3, split="validation", episode_s=5.0)
    assert val["seeds"].startswith("validation 500010000")


