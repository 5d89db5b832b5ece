"""``python -m eval.oracle_study``: the convergence criterion on hand-set values, and a tiny run."""

from __future__ import annotations

import json

import pytest

from eval.oracle_study import main, study


def test_the_cheapest_point_with_both_doublings_under_tol_is_chosen() -> None:
    rms = {(8, 10): 1.0, (16, 10): 0.99, (8, 20): 0.5, (16, 20): 0.49, (32, 20): 0.488, (8, 40): 0.49,
           (16, 40): 0.485, (32, 10): 0.98, (16, 80): 0.48}
    res = study(rms, tol=0.03)
    rows = {(r["samples"], r["horizon"]): r for r in res["rows"]}
    assert rows[(8, 10)]["change_double_k"] == pytest.approx(0.01) and rows[(8, 10)]["change_double_h"] == 0.5
    assert rows[(8, 20)]["converged"] and not rows[(8, 10)]["converged"]
    assert rows[(32, 20)]["change_double_k"] is None and not rows[(32, 20)]["converged"]  # off the grid
    assert res["chosen"] == [8, 20]
    assert study({(8, 10): 1.0, (16, 10): 0.5, (8, 20): 0.5}, tol=0.03)["chosen"] is None


def test_tiny_cli_run_writes_the_table(tmp_path, capsys) -> None:
    out = tmp_path / "s.json"
    assert main(["--samples", "2", "4", "--horizons", "2", "--episodes", "1", "--episode-s", "2",
                 "--after-s", "1", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert [(r["samples"], r["horizon"]) for r in res["rows"]] == [(2, 2), (4, 2)]
    assert res["rows"][0]["change_double_k"] is not None and res["rows"][0]["rms_m"] > 0
    assert "| K | H |" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["--sea-state", "6"])  # not a sea state of task line


@pytest.mark.parametrize("args, needle", [(["--samples", "0"], "--samples [0] must be in [2, 4096]"),
                                          (["--episodes", "0"], "--episodes 0 must be in [1, 1000]"),
                                          (["--json", "/proc/x/y.json"], "cannot create folders in /proc")])
def test_bad_arguments_exit_2_before_any_planning(args, needle, capsys) -> None:
    """Before: --samples 0 and --episodes 0 were ValueError tracebacks, a bad --json lost the whole study."""
    from eval.oracle_study import main as study_main

    with pytest.raises(SystemExit) as e:
        study_main(args)
    assert e.value.code == 2 and needle in capsys.readouterr().err
