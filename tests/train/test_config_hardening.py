"""Config hardening: YAML guards, range checks, bad --out / --config / device, warnings, help texts.

Every test here failed on the code before the fix (the docstring of each says how).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import warnings
from pathlib import Path

import pytest
from train_helpers import REPO, subprocess_env

from train import config as C
from train.__main__ import build_parser, main


def _bomb(levels: int, width: int = 8) -> str:
    """A YAML 'billion laughs': level k is a list of ``width`` aliases of level k-1 (width**levels leaves)."""
    lines = ["env_kwargs:", "  sea_state:", f"    - &a0 [{', '.join(['3'] * width)}]"]
    for k in range(1, levels):
        lines.append(f"    - &a{k} [{', '.join([f'*a{k - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


def test_yaml_alias_bomb_is_refused_quickly_with_a_short_message(tmp_path: Path) -> None:
    """Before: safe_load shared the aliased lists and the env check printed the whole value (~1 MB here;
    a 456-byte file reached 2.7 GB RSS before the bound)."""
    f = tmp_path / "bomb.yaml"
    f.write_text(_bomb(7))  # 8**6 = 262144 leaves in the last level, ~600 bytes of file
    assert f.stat().st_size < 700
    with pytest.raises(C.ConfigError, match="expands to") as exc:
        C.resolve("ppo", f)
    assert len(str(exc.value)) < 500


def test_error_messages_never_print_whole_values() -> None:
    """Before: a bad 3,000-item sea-state list was printed in full in the error (~10 kB)."""
    big = "[" + ", ".join(["3"] * 2_999 + ["9"]) + "]"
    with pytest.raises(C.ConfigError, match="sea") as exc:
        C.resolve("ppo", None, None, [f"env_kwargs.sea_state={big}"])
    assert len(str(exc.value)) < 2000
    with pytest.raises(C.ConfigError) as exc:
        C.resolve("ppo", None, None, [f"policy_kwargs.net_arch={big}x"])
    assert len(str(exc.value)) < 2000


@pytest.mark.parametrize("item,needle", [
    ("gamma=2.0", "gamma = 2.0 is out of range: must be in (0, 1]"),
    ("gamma=0", "gamma"),
    ("gae_lambda=1.5", "gae_lambda"),
    ("learning_rate=-0.001", "learning_rate"),
    ("learning_rate=lin_0", "learning_rate"),
    ("clip_range=0", "clip_range"),
    ("n_epochs=0", "n_epochs"),
    ("batch_size=0", "batch_size"),
    ("normalize.clip_obs=-1", "normalize.clip_obs"),
    ("normalize.epsilon=0", "normalize.epsilon"),
])
def test_hyper_parameters_out_of_range_are_refused_ppo(item: str, needle: str) -> None:
    """Before: accepted (gamma = 2.0 trained)."""
    with pytest.raises(C.ConfigError) as exc:
        C.resolve("ppo", None, None, [item])
    assert needle in str(exc.value)


@pytest.mark.parametrize("item", ["tau=0", "tau=1.5", "gamma=1.01", "buffer_size=0", "learning_starts=-1"])
def test_hyper_parameters_out_of_range_are_refused_sac(item: str) -> None:
    """Before: accepted."""
    with pytest.raises(C.ConfigError, match=item.split("=")[0]):
        C.resolve("sac", None, None, [item])


def test_valid_edges_are_accepted() -> None:
    """Control (passes before and after): the closed ends of the ranges stay legal."""
    cfg = C.resolve("ppo", None, None, ["gamma=1.0", "gae_lambda=0", "clip_range=lin_0.1", "device=auto"])
    assert cfg["gamma"] == 1.0
    C.resolve("sac", None, None, ["tau=1.0", "learning_starts=0", "device=cpu"])


def test_n_steps_on_sac_warns_but_not_on_ppo() -> None:
    """Before: -p n_steps=256 silently switched SAC to 256-step returns."""
    with pytest.warns(C.ConfigWarning, match="n-step returns"):
        C.resolve("sac", None, None, ["n_steps=256"])
    with warnings.catch_warnings():
        warnings.simplefilter("error", C.ConfigWarning)
        C.resolve("ppo", None, None, ["n_steps=256"])
        C.resolve("sac", None, None, ["batch_size=64"])


@pytest.mark.parametrize("extra,needle", [
    (["-p", "device=foo"], "device = 'foo' is not a torch device"),
    (["--config", "{tmp}"], "is not a regular file"),
    (["--out", "{tmp}/afile"], "exists and is not a folder"),
    (["--out", "{tmp}/afile/sub"], "is not a folder, so"),
    (["--out", "/proc/asv_gym_never"], "cannot create folders in /proc"),
])
def test_bad_paths_and_device_exit_2_and_write_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                      extra: list[str], needle: str) -> None:
    """Before: tracebacks (rc 1): RuntimeError for the device, IsADirectoryError, FileExistsError, OSError."""
    (tmp_path / "afile").write_text("x")
    argv = ["--algo", "ppo", "--timesteps", "64", *[a.replace("{tmp}", str(tmp_path)) for a in extra]]
    if "--out" not in argv:
        argv += ["--out", str(tmp_path / "never")]
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--no-progress"])
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"] and (tmp_path / "afile").read_text() == "x"


# ---------------------------------------------------------------------- help texts
def _check_every_option_documents_its_default(parser: argparse.ArgumentParser) -> None:
    from train.__main__ import HelpFormatter

    fmt = HelpFormatter(parser.prog)
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        text = fmt._get_help_string(action) if action.option_strings else (action.help or "")
        assert text, f"{action.dest} has no help text"
        if action.option_strings:
            assert "default" in text, f"{action.option_strings[0]}: help does not say its default: {text!r}"


def test_train_and_train_evaluate_help_show_every_default() -> None:
    """Before: --algo, --timesteps, --seed, ... (train) and --episodes, --split (train.check_policy, then
    train.evaluate) had no default in their help."""
    _check_every_option_documents_its_default(build_parser())
    from train.check_policy import build_parser as check_policy_parser

    _check_every_option_documents_its_default(check_policy_parser())
    text = " ".join(build_parser().format_help().split())  # argparse wraps lines anywhere
    for algo in C.ALGOS:  # the defaults are read from every algorithm's shipped config
        assert f"{algo} {C.load_yaml(C.default_config_path(algo))['n_timesteps']}" in text


def test_prog_name_follows_argv0(monkeypatch: pytest.MonkeyPatch) -> None:
    """Before: 'usage: python -m train' also for the asv-train console script."""
    monkeypatch.setattr(sys, "argv", ["/usr/local/bin/asv-train", "--help"])
    assert build_parser().prog == "asv-train"
    monkeypatch.setattr(sys, "argv", [str(REPO / "train" / "__main__.py"), "--help"])
    assert build_parser().prog == "python -m train"
    res = subprocess.run([sys.executable, "-m", "train", "--help"], cwd=REPO, env=subprocess_env(),
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and res.stdout.startswith("usage: python -m train ")
