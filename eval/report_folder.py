"""Which folders ``python -m eval --out`` may replace: only a report it wrote itself.

A report folder carries a manifest, ``.asv-gym-report.json``: the project's name and version and
the relative path of every file the evaluation wrote. ``--out`` replaces an existing folder only
when its manifest says ``asv-gym`` wrote it, it holds a ``results.json``, and every file in it is
one the manifest lists: a user's file saved into a report folder, or a folder that merely holds a
``report.md``, is never deleted. Anything else that is not empty is refused (exit 2) before any
evaluation runs; so is an ``--out`` that is the working directory or one of its parents.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

MANIFEST = ".asv-gym-report.json"
WRITTEN_BY = "asv-gym"
MAX_MANIFEST_BYTES = 1 << 20  # a report lists tens of files; a bigger manifest is not ours
MAX_REPORT_FILES = 10_000


class ReportFolderError(ValueError):
    """``--out`` names a folder that a report must not replace (the message says why)."""


def report_files(folder: Path) -> list[str]:
    """Every file under ``folder`` as a sorted list of POSIX relative paths, the manifest left out.
    Symlinks are listed as files (never followed), so a link out of the folder is foreign too."""
    found: list[str] = []
    for root, dirs, files in os.walk(folder, followlinks=False):
        rel = Path(root).relative_to(folder)
        for name in files + [d for d in dirs if (Path(root) / d).is_symlink()]:
            path = (rel / name).as_posix()
            if path != MANIFEST:
                found.append(path)
        if len(found) > MAX_REPORT_FILES:
            break
    return sorted(found)


def write_manifest(folder: Path, version: str) -> None:
    """Record that asv-gym ``version`` wrote every file now under ``folder`` (call it last)."""
    data = {"written_by": WRITTEN_BY, "version": version, "files": report_files(folder)}
    (folder / MANIFEST).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


def _manifest_files(out: Path) -> set[str] | None:
    """The files the manifest of ``out`` lists, or None when it has no valid asv-gym manifest."""
    path = out / MANIFEST
    if not path.is_file() or path.is_symlink() or path.stat().st_size > MAX_MANIFEST_BYTES:
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or data.get("written_by") != WRITTEN_BY:
        return None
    files = data.get("files")
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return set(files)


def _is_within(a: Path, b: Path) -> bool:
    """``a`` is ``b`` or inside it."""
    return a == b or b in a.parents


def check_target(out: Path, cwd: Path | None = None) -> None:
    """Raise ReportFolderError unless ``out`` may receive a report: missing, an empty folder, or a
    report folder that asv-gym wrote and that holds nothing it did not write."""
    here = (cwd or Path.cwd()).resolve()
    if _is_within(here, out.resolve()):
        raise ReportFolderError(f"--out {str(out)!r} is the working directory or one of its parents; "
                                "name a folder for the report, e.g. --out reports/latest")
    if not (out.exists() or out.is_symlink()):
        return
    if not out.is_dir() or out.is_symlink():
        raise ReportFolderError(f"--out {str(out)!r} exists and is not a folder")
    if not any(out.iterdir()):
        return
    listed = _manifest_files(out)
    if listed is None or not (out / "results.json").is_file():
        raise ReportFolderError(f"--out {str(out)!r} is a non-empty folder that python -m eval did not write "
                                f"(no valid {MANIFEST} and results.json); refusing to replace it: "
                                "choose a new or empty folder")
    present = report_files(out)
    if len(present) > MAX_REPORT_FILES:
        raise ReportFolderError(f"--out {str(out)!r} holds more than {MAX_REPORT_FILES} files; a report has far fewer: "
                                "refusing to replace it")
    foreign = [f for f in present if f not in listed]
    if foreign:
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise ReportFolderError(f"--out {str(out)!r} is a report folder that also holds files the report did "
                                f"not write ({shown}); refusing to replace it: move them out first or choose "
                                "another folder")


__all__ = ["MANIFEST", "ReportFolderError", "check_target", "report_files", "write_manifest"]
