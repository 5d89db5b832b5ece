"""Fixtures of the eval tests: one small evaluation shared by the report tests."""

from __future__ import annotations

import pytest
from eval_helpers import SMALL, tiny_specs


@pytest.fixture(scope="session")
def small_report(tmp_path_factory: pytest.TempPathFactory):
    """A small evaluation (3 tiny policies, 3 episodes of 10 s, one sea state) and its report folder."""
    from eval.evaluate import evaluate
    from eval.report import write_report

    ev = evaluate(tiny_specs(), progress=False, **SMALL)
    out = tmp_path_factory.mktemp("small_report")
    write_report(ev, out)
    return ev, out
