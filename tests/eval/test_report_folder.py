"""``--out`` replaces only a report that ``python -m eval`` wrote and that holds nothing else
(issue: a folder holding a ``report.md`` was taken for a report and the user's files deleted)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from test_cli import SMALL_ARGS, run_main

from eval.report_folder import MANIFEST, ReportFolderError, check_target, report_files, write_manifest


def _write_report(folder: Path) -> Path:
    (folder / "task").mkdir(parents=True)
    (folder / "results.json").write_text("{}")
    (folder / "report.md").write_text("# r")
    (folder / "task" / "fig.png").write_bytes(b"png")
    write_manifest(folder, "9.9.9")
    return folder


def test_manifest_lists_every_file_and_names_the_project(tmp_path: Path) -> None:
    _write_report(tmp_path)
    data = json.loads((tmp_path / MANIFEST).read_text())
    assert data == {"written_by": "asv-gym", "version": "9.9.9",
                    "files": ["report.md", "results.json", "task/fig.png"]}
    assert report_files(tmp_path) == data["files"]


def test_own_report_missing_and_empty_folders_are_accepted(tmp_path: Path) -> None:
    check_target(_write_report(tmp_path / "r"), cwd=tmp_path)
    check_target(tmp_path / "missing", cwd=tmp_path)
    (tmp_path / "empty").mkdir()
    check_target(tmp_path / "empty", cwd=tmp_path)


@pytest.mark.parametrize("extra", ["thesis.tex", "task/notes.txt", "data/raw.csv"])
def test_a_user_file_inside_a_report_folder_is_refused(tmp_path: Path, extra: str) -> None:
    out = _write_report(tmp_path / "r")
    (out / extra).parent.mkdir(parents=True, exist_ok=True)
    (out / extra).write_text("mine")
    with pytest.raises(ReportFolderError, match=f"holds files the report did not write \\({extra}\\)"):
        check_target(out, cwd=tmp_path)


def test_a_symlink_in_a_report_folder_is_foreign(tmp_path: Path) -> None:
    out = _write_report(tmp_path / "r")
    (tmp_path / "elsewhere").mkdir()
    os.symlink(tmp_path / "elsewhere", out / "link")
    with pytest.raises(ReportFolderError, match=r"\(link\)"):
        check_target(out, cwd=tmp_path)


@pytest.mark.parametrize("manifest", [None, "not json", json.dumps({"written_by": "someone", "files": []}),
                                      json.dumps({"written_by": "asv-gym", "files": "report.md"}), "[" * 100000])
def test_a_folder_without_a_valid_manifest_is_refused(tmp_path: Path, manifest: str | None) -> None:
    out = tmp_path / "proj"
    out.mkdir()
    (out / "report.md").write_text("x")
    (out / "results.json").write_text("{}")
    if manifest is not None:
        (out / MANIFEST).write_text(manifest)
    with pytest.raises(ReportFolderError, match="did not write"):
        check_target(out, cwd=tmp_path)


def test_a_manifest_without_results_json_is_refused(tmp_path: Path) -> None:
    out = _write_report(tmp_path / "r")
    (out / "results.json").unlink()
    with pytest.raises(ReportFolderError, match="did not write"):
        check_target(out, cwd=tmp_path)


@pytest.mark.parametrize("rel", [".", "..", "../.."])
def test_the_working_directory_and_its_parents_are_refused(tmp_path: Path, rel: str) -> None:
    cwd = tmp_path / "a" / "b"
    cwd.mkdir(parents=True)
    with pytest.raises(ReportFolderError, match="working directory or one of its parents"):
        check_target(cwd / rel, cwd=cwd)


def test_data_loss_case_exits_2_and_keeps_every_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The reported case: proj/ held a report.md, and eval deleted proj/thesis.tex and proj/data/."""
    proj = tmp_path / "proj"
    (proj / "data").mkdir(parents=True)
    (proj / "report.md").write_text("my notes")
    (proj / "thesis.tex").write_text("\\documentclass{article}")
    (proj / "data" / "runs.csv").write_text("1,2")
    before = {p: p.read_bytes() for p in proj.rglob("*") if p.is_file()}
    assert run_main(["--policies", "lyapunov", "--out", str(proj), *SMALL_ARGS]) == 2
    assert "did not write" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in proj.rglob("*") if p.is_file()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["proj"]


def test_out_dot_is_refused_before_any_work(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "report.md").write_text("x")
    monkeypatch.chdir(tmp_path)
    assert run_main(["--policies", "lyapunov", "--out", ".", *SMALL_ARGS]) == 2
    assert "working directory" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]


def test_a_report_is_replaced_by_the_next_run_and_a_user_file_stops_it(tmp_path: Path) -> None:
    out = tmp_path / "r"
    assert run_main(["--policies", "lyapunov", "--out", str(out), *SMALL_ARGS]) == 0
    listed = json.loads((out / MANIFEST).read_text())["files"]
    assert "results.json" in listed and report_files(out) == listed
    assert run_main(["--policies", "lyapunov", "--out", str(out), *SMALL_ARGS]) == 0  # its own report
    (out / "mine.txt").write_text("keep me")
    assert run_main(["--policies", "lyapunov", "--out", str(out), *SMALL_ARGS]) == 2
    assert (out / "mine.txt").read_text() == "keep me"



def test_a_file_saved_into_the_report_folder_during_the_evaluation_is_kept(tmp_path: Path, monkeypatch,
                                                                           capsys: pytest.CaptureFixture[str]) -> None:
    """The folder is checked again just before the new report replaces it (an evaluation can run for hours)."""
    import importlib

    E = importlib.import_module("eval.evaluate")  # eval/__init__ re-exports the function under that name

    out = tmp_path / "r"
    assert run_main(["--policies", "lyapunov", "--out", str(out), *SMALL_ARGS]) == 0
    real = E.evaluate

    def evaluate_while_the_user_saves_a_file(*a, **k):
        (out / "notes.txt").write_text("written during the run")
        return real(*a, **k)

    monkeypatch.setattr(E, "evaluate", evaluate_while_the_user_saves_a_file)
    assert run_main(["--policies", "lyapunov", "--out", str(out), *SMALL_ARGS]) == 2
    assert (out / "notes.txt").read_text() == "written during the run"
    assert "the new report is left at" in capsys.readouterr().err


def test_a_folder_with_more_files_than_any_report_is_refused(tmp_path: Path, monkeypatch) -> None:
    import eval.report_folder as RF

    out = _write_report(tmp_path / "r")
    monkeypatch.setattr(RF, "MAX_REPORT_FILES", 2)  # the shipped limit is 10 000 files
    with pytest.raises(ReportFolderError, match="holds more than 2 files"):
        check_target(out, cwd=tmp_path)
