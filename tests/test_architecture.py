"""The package graph is one-way and no source file is over 500 lines.

Allowed imports between the four packages (every ``import`` counts, function-local and
``TYPE_CHECKING`` ones included, relative ones resolved against the importing module):

    asv_gym   -> (none of the others)
    baselines -> asv_gym
    eval      -> asv_gym, baselines
    train     -> asv_gym, baselines, eval
"""

from __future__ import annotations

import ast
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("asv_gym", "baselines", "eval", "train")
ALLOWED: dict[str, set[str]] = {
    "asv_gym": set(),
    "baselines": {"asv_gym"},
    "eval": {"asv_gym", "baselines"},
    "train": {"asv_gym", "baselines", "eval"},
}
MAX_LINES = 500
# files allowed over MAX_LINES (none); a listed file that is no longer over the limit fails the test
KNOWN_LONG: set[str] = set()


def imported_packages(source: str, module: str, is_package: bool = False) -> set[tuple[str, int]]:
    """(top-level package, line) of every import in ``source``, the source of ``module``.

    A relative import is resolved against ``module`` (``is_package``: ``module`` is an
    ``__init__``, whose level-1 base is itself); ``importlib.import_module("x.y")`` with a
    literal absolute name counts too.
    """
    found: set[tuple[str, int]] = set()
    package = module.split(".") if is_package else module.split(".")[:-1]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update((a.name.split(".")[0], node.lineno) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                found.add((str(node.module).split(".")[0], node.lineno))
            else:
                base = package[:len(package) - (node.level - 1)]
                # beyond the top level Python refuses it; report it rather than skip it
                found.add((base[0] if base else "<relative import beyond the top package>", node.lineno))
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str)
              and not node.args[0].value.startswith(".")):
            found.add((node.args[0].value.split(".")[0], node.lineno))
    return found


def _sources(root: Path, package: str) -> list[Path]:
    return sorted(p for p in (root / package).rglob("*.py") if "__pycache__" not in p.parts)


def violations(root: Path, package: str) -> list[str]:
    """``file:line imports X`` for every import of ``root/package`` that the graph forbids."""
    bad = []
    for path in _sources(root, package):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        module = ".".join(parts[:-1] if is_package else parts)
        for target, line in sorted(imported_packages(path.read_text(), module, is_package)):
            if target.startswith("<") or (target in PACKAGES and target != package and target not in ALLOWED[package]):
                bad.append(f"{path.relative_to(root)}:{line} imports {target}")
    return bad


def test_each_package_has_sources() -> None:
    for package in PACKAGES:
        assert _sources(ROOT, package), f"{package}/ has no .py files: is ROOT {ROOT} right?"


@pytest.mark.parametrize("package", PACKAGES)
def test_imports_follow_the_one_way_graph(package: str) -> None:
    bad = violations(ROOT, package)
    assert not bad, f"{package} may import only {sorted(ALLOWED[package]) or 'none of the others'}:\n" + "\n".join(bad)


@pytest.mark.parametrize("source, module, is_package, expected", [
    ("def f():\n    import train\n", "eval.report", False, {"train"}),
    ("def f():\n    from train.export import x\n", "eval.policies", False, {"train"}),
    ("from . import metrics\n", "eval.report", False, {"eval"}),
    ("from .. import thing\n", "eval.sub.mod", False, {"eval"}),
    ("from ..common import x\n", "baselines.sub.mod", False, {"baselines"}),
    ("from . import export\n", "train", True, {"train"}),
    ("from ... import x\n", "eval.report", False, {"<relative import beyond the top package>"}),
    ("if TYPE_CHECKING:\n    from asv_gym.envs import core\n", "baselines.mpc", False, {"asv_gym"}),
    ("import os, eval.metrics as m\n", "train.aggregate", False, {"os", "eval"}),
    ("importlib.import_module('train.export')\n", "eval.policies", False, {"train"}),
])
def test_the_import_scanner_sees_every_form(source: str, module: str, is_package: bool, expected: set[str]) -> None:
    assert {t for t, _ in imported_packages(source, module, is_package)} == expected


def test_a_function_local_import_of_train_planted_in_eval_fails_the_check(tmp_path: Path) -> None:
    shutil.copytree(ROOT / "eval", tmp_path / "eval", ignore=shutil.ignore_patterns("__pycache__"))
    assert violations(tmp_path, "eval") == []
    with open(tmp_path / "eval" / "report.py", "a") as f:
        f.write("\n\ndef _sneaky():\n    import train.export\n    return train.export\n")
    bad = violations(tmp_path, "eval")
    assert len(bad) == 1 and bad[0].startswith("eval/report.py:") and bad[0].endswith("imports train")


def test_no_source_file_is_over_500_lines() -> None:
    long_files = {}
    for package in PACKAGES:
        for path in _sources(ROOT, package):
            n = len(path.read_text().splitlines())
            if n > MAX_LINES:
                long_files[str(path.relative_to(ROOT))] = n
    unexpected = {k: v for k, v in long_files.items() if k not in KNOWN_LONG}
    assert not unexpected, f"files over {MAX_LINES} lines: {unexpected}"
    fixed = KNOWN_LONG - set(long_files)
    assert not fixed, f"{sorted(fixed)} are no longer over {MAX_LINES} lines: remove them from KNOWN_LONG"
