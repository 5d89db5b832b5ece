"""``python -m train.speed``: it times the steps it says, on the task's env."""

from __future__ import annotations

import pytest
from train_helpers import REPO  # noqa: F401  (repo on sys.path)

from train.speed import main, throughput

TINY_PPO = ["n_steps=32", "batch_size=32", "n_epochs=1", "n_envs=2", "policy_kwargs.net_arch=[8, 8]"]


def test_ppo_throughput_counts_the_timed_rollouts_only() -> None:
    r = throughput("ppo", "line", 64, 128, TINY_PPO)
    assert r["steps"] == 128 and r["n_envs"] == 2 and r["net_arch"] == [8, 8]  # 2 rollouts of 2 x 32
    assert r["seconds"] > 0 and r["steps_per_s"] == pytest.approx(128 / r["seconds"])


def test_cli_prints_and_refuses_bad_counts(capsys) -> None:
    assert main(["--algo", "sac", "--task", "line", "--warm", "40", "--steps", "20", "-p", "n_envs=2",
                 "-p", "batch_size=8", "-p", "policy_kwargs.net_arch=[8, 8]"]) == 0
    assert "sac on line: 2 envs" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--algo", "ppo", "--steps", "0"])


@pytest.mark.parametrize("args, needle", [(["--algo", "ppo", "--task", "nope"], "unknown task 'nope'"),
                                          (["--algo", "ppo", "-p", "nope=1"], "unknown config key(s) ['nope']")])
def test_bad_task_or_override_exits_2(args, needle, capsys) -> None:
    """Before: a ValueError / ConfigError traceback."""
    from train.speed import main as speed_main

    with pytest.raises(SystemExit) as e:
        speed_main(args)
    assert e.value.code == 2 and needle in capsys.readouterr().err
