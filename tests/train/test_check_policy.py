"""``train.check_policy``: the trainer's quick held-out check of an exported policy."""

from __future__ import annotations

from pathlib import Path

import pytest

from train import load_policy
from train.check_policy import evaluate_policy_rms


def test_evaluate_exported_policy_on_held_out_seeds(trained_runs: dict[str, Path]) -> None:
    policy = load_policy(trained_runs["sac"] / "export")
    res = evaluate_policy_rms(policy, 3, "line", episodes=3, episode_s=5.0)
    assert res["seeds"] == "test_seeds(3, 0)" and res["episodes"] == 3
    assert 0 < res["rms_tracking_error_mean"] <= res["rms_tracking_error_max"]
    val = evaluate_policy_rms(policy, 3, "line", episodes=3, split="validation", episode_s=5.0)
    assert val["seeds"].startswith("validation 500010000")




@pytest.mark.parametrize("args, needle", [(["{tmp}"], "policy.json is missing"),
                                          (["{ppo}", "--episodes", "0"], "--episodes 0 must be in [1, 10000]"),
                                          (["{ppo}", "--sea-state", "9"], "unknown sea state 9")])
def test_bad_arguments_exit_2_without_a_traceback(tmp_path, capsys, args, needle) -> None:
    """Before: a folder without policy.json ended in a PolicyFileError traceback (exit 1)."""
    from train.check_policy import main

    ppo = Path(__file__).resolve().parents[2] / "train" / "pretrained" / "ppo"
    argv = [a.replace("{tmp}", str(tmp_path)).replace("{ppo}", str(ppo)) for a in args]
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2 and needle in capsys.readouterr().err
