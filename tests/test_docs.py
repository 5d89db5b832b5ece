"""The documentation (README.md and docs/**/*.md) against the repository (docs/development.md).

* Links: every relative link or image resolves to a file of the repository, none leaves it, a
  ``#fragment`` names a heading of its target; pages of the site link inside ``docs/`` only.
* No tracked file points at the team-internal reference files that users do not have.
* Code: every ```python block runs; where its lines end in ``# prints: ...``, the printed lines
  match those comments (words exactly, numbers to a relative 1e-6).
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import subprocess
import unicodedata
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"

# Spelled in two parts so that this file does not contain the strings it forbids.
FORBIDDEN_MENTIONS = ("../" + "shared/", "physics" + ".md")


def doc_files() -> list[Path]:
    return [REPO / "README.md", *sorted(DOCS.rglob("*.md"))]


# ----------------------------------------------------------------------------------- parsing

FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})(.*)$")


def split_fences(text: str) -> tuple[str, list[tuple[str, int, str]]]:
    """The text with fenced blocks blanked out (line numbers kept), and the blocks as
    (info string, first code line's number, code)."""
    prose, blocks = [], []
    fence = None
    for number, line in enumerate(text.splitlines(), 1):
        match = FENCE.match(line)
        if fence is None:
            if match:
                fence = (match.group(2)[0], len(match.group(2)), match.group(3).strip(), number + 1, [])
                prose.append("")
            else:
                prose.append(line)
        else:
            char, length, info, start, code = fence
            if match and match.group(2)[0] == char and len(match.group(2)) >= length and not match.group(3).strip():
                blocks.append((info, start, "\n".join(code) + "\n"))
                fence = None
            else:
                code.append(line)
            prose.append("")
    if fence is not None:
        raise AssertionError(f"unclosed code fence opened at line {fence[3] - 1}")
    return "\n".join(prose), blocks


CODE_SPAN = re.compile(r"(`+)(?!`).*?(?<!`)\1(?!`)", re.S)
INLINE_LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+(?:\"[^\"]*\"|'[^']*'))?\s*\)")
REFERENCE_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$", re.M)
HTML_ATTR = re.compile(r"""<[a-zA-Z][^>]*?\s(?:href|src)\s*=\s*["']([^"']*)["']""")
HTML_COMMENT = re.compile(r"<!--.*?-->", re.S)


def link_targets(text: str) -> list[tuple[int, str]]:
    """(line, target) of every link and image outside code."""
    prose, _ = split_fences(text)
    prose = HTML_COMMENT.sub(lambda m: "\n" * m.group(0).count("\n"), prose)
    prose = CODE_SPAN.sub(lambda m: "\n" * m.group(0).count("\n"), prose)
    found = []
    for pattern in (INLINE_LINK, REFERENCE_DEF, HTML_ATTR):
        for match in pattern.finditer(prose):
            found.append((prose.count("\n", 0, match.start()) + 1, match.group(1)))
    return sorted(found)


def _heading_text(raw: str) -> str:
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", raw)  # a link's text
    text = text.replace("`", "")
    text = re.sub(r"\s+#+\s*$", "", text)  # closing hashes
    return text.strip()


def heading_anchors(text: str) -> set[str]:
    """Anchors of the headings, as MkDocs (Python-Markdown's toc) and GitHub make them."""
    prose, _ = split_fences(text)
    anchors = set()
    for match in re.finditer(r"^#{1,6}\s+(.+)$", prose, re.M):
        text_ = _heading_text(match.group(1)).lower()
        # Python-Markdown's toc.slugify
        ascii_ = unicodedata.normalize("NFKD", text_).encode("ascii", "ignore").decode()
        anchors.add(re.sub(r"[-\s]+", "-", re.sub(r"[^\w\s-]", "", ascii_).strip()))
        # GitHub
        anchors.add(re.sub(r"[^\w\- ]", "", text_).replace(" ", "-"))
    return anchors


def link_problems(path: Path, text: str | None = None, repo: Path = REPO) -> list[str]:
    """Why each link of the file at ``path`` (inside ``repo``) does not resolve; [] when all do."""
    text = path.read_text(encoding="utf-8") if text is None else text
    repo = repo.resolve()
    docs = repo / "docs"
    in_site = docs in path.resolve().parents
    problems = []
    for line, target in link_targets(text):
        where = f"{path.relative_to(repo)}:{line}: {target!r}"
        if not target:
            problems.append(f"{where}: empty link")
            continue
        if any(bad in target for bad in FORBIDDEN_MENTIONS):
            problems.append(f"{where}: points at a file outside the repository")
            continue
        scheme = re.match(r"^([a-zA-Z][a-zA-Z0-9+.-]*):", target)
        if scheme:
            if scheme.group(1).lower() in ("http", "https", "mailto"):
                continue  # a web address, not a file of the repository
            problems.append(f"{where}: a {scheme.group(1)}: link points outside the repository")
            continue
        if target.startswith(("/", "\\")):
            problems.append(f"{where}: an absolute path points outside the repository")
            continue
        file_part, _, fragment = target.partition("#")
        file_part = file_part.split("?")[0]
        resolved = (path.parent / file_part).resolve() if file_part else path.resolve()
        try:
            resolved.relative_to(repo)
        except ValueError:
            problems.append(f"{where}: leaves the repository")
            continue
        if not resolved.exists():
            problems.append(f"{where}: no such file in the repository")
            continue
        if in_site and docs not in resolved.parents and resolved != docs:
            problems.append(f"{where}: a page of the site links out of docs/ (name the file in a code span)")
            continue
        if fragment and resolved.suffix == ".md" and resolved.is_file():
            target_text = text if resolved == path.resolve() else resolved.read_text(encoding="utf-8")
            if fragment not in heading_anchors(target_text):
                problems.append(f"{where}: no heading #{fragment} in {resolved.relative_to(repo)}")
    return problems


# ------------------------------------------------------------------------------------- links


@pytest.mark.parametrize("path", doc_files(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_relative_link_and_image_resolves_inside_the_repository(path):
    assert link_problems(path) == []


BAD_LINKS = [
    "[the reference](../" + "shared/reference/notes.md)",
    "[the team's notes](" + "physics" + ".md)",
    "[missing](docs/no_such_page.md)",
    "![figure](docs/no_such_figure.png)",
    "[outside](../../etc/passwd)",
    "[absolute](/etc/passwd)",
    "[local file](file:///etc/passwd)",
    "[bad anchor](docs/sources.md#no-such-section)",
    '<img src="no_such_image.png">',
    "[ref]: ../outside.md",
]


@pytest.mark.parametrize("bad", BAD_LINKS)
def test_the_link_check_fails_on_a_bad_link(bad):
    text = f"# Title\n\nSome prose with {bad} in it.\n" if not bad.startswith("[ref]") else f"# T\n\n{bad}\n"
    problems = link_problems(REPO / "README.md", text)
    assert len(problems) == 1, problems


def test_the_link_check_accepts_good_links_and_ignores_code():
    text = (
        "# A title\n\n[sources](docs/sources.md#3c-current-and-wind), [web](https://gymnasium.farama.org),"
        " [self](#a-title), `[not a link](missing.md)`\n\n```text\n[nor this](missing.md)\n```\n"
    )
    assert link_problems(REPO / "README.md", text) == []


def test_a_site_page_may_not_link_out_of_docs():
    problems = link_problems(DOCS / "index.md", "# T\n\n[readme](../README.md)\n")
    assert len(problems) == 1 and "out of docs/" in problems[0]


def test_the_sections_the_code_cites_exist_in_sources():
    anchors = heading_anchors((DOCS / "sources.md").read_text(encoding="utf-8"))
    headings = re.findall(r"^## (\d[a-d]?)\. ", (DOCS / "sources.md").read_text(encoding="utf-8"), re.M)
    assert headings == ["1", "2", "3", "3b", "3c", "3d", "4", "5"]
    assert "3c-current-and-wind" in anchors


def tracked_files() -> list[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
            cwd=REPO, capture_output=True, check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [name for name in out.decode().split("\0") if name]


def test_no_tracked_file_mentions_files_users_do_not_have():
    offenders = []
    for name in tracked_files():
        path = REPO / name
        if not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data[:8192]:
            continue  # binary
        text = data.decode("utf-8", "replace")
        for number, line in enumerate(text.splitlines(), 1):
            offenders += [f"{name}:{number}: {bad}" for bad in FORBIDDEN_MENTIONS if bad in line]
    assert offenders == []


# -------------------------------------------------------------------------------------- code

PRINTS = re.compile(r"#\s*prints:\s?(.*?)\s*$")
NUMBER = re.compile(r"([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)")


def python_blocks() -> list:
    params = []
    for path in doc_files():
        _, blocks = split_fences(path.read_text(encoding="utf-8"))
        for info, line, code in blocks:
            if info.split()[:1] in (["python"], ["py"]):
                name = f"{path.relative_to(REPO)}:{line}"
                params.append(pytest.param(name, code, id=name))
    return params


def output_mismatch(printed: str, documented: str) -> str | None:
    """None when ``printed`` matches ``documented`` (words exactly, numbers to rel 1e-6)."""
    got, want = NUMBER.split(printed.strip()), NUMBER.split(documented.strip())
    if len(got) != len(want):
        return f"printed {printed!r}, documented {documented!r}"
    for index, (a, b) in enumerate(zip(got, want, strict=True)):
        if index % 2:  # a number
            if not math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=1e-12):
                return f"printed {a} where the docs say {b}: {printed!r} against {documented!r}"
        elif " ".join(a.split()) != " ".join(b.split()):
            return f"printed {printed!r}, documented {documented!r}"
    return None


def test_the_output_comparison_catches_a_stale_number():
    assert output_mismatch("0.14876488491569545 -0.14876488", "0.14876488491569545 -0.14876488") is None
    assert output_mismatch("0.14876488491569545 -0.14876488", "0.1583446253884017 -0.15834463") is not None
    assert output_mismatch("0.6666667 m", "0.66666667 m") is None
    assert output_mismatch("3 m", "3 s") is not None
    assert output_mismatch("1 2", "1") is not None


@pytest.mark.parametrize(("name", "code"), python_blocks())
def test_python_blocks_run_and_print_what_they_document(name, code, monkeypatch):
    monkeypatch.chdir(REPO)
    documented = [m.group(1) for line in code.splitlines() if (m := PRINTS.search(line))]
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        exec(compile(code, name, "exec"), {"__name__": "__docs__"})
    if not documented:
        return
    printed = stdout.getvalue().splitlines()
    assert len(printed) == len(documented), f"{name}: printed {printed}, documented {documented}"
    problems = [p for a, b in zip(printed, documented, strict=True) if (p := output_mismatch(a, b))]
    assert problems == [], name


def test_there_are_python_blocks_to_run():
    names = [p.values[0] for p in python_blocks()]
    assert any(n.startswith("README.md") for n in names)
    assert any(n.startswith("docs/") for n in names)


# ------------------------------------------------------------------------------ moved numbers


def _table_rows(section: str) -> dict[str, list[str]]:
    rows = {}
    for line in section.splitlines():
        if line.startswith("|") and not line.startswith(("| policy", "|---")):
            cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
            rows[cells[0]] = cells[1:]
    return rows


def test_the_readme_leaderboard_quotes_the_results_page():
    """The README's leaderboard is the headline column of each task's table in docs/results.md."""
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    results = (DOCS / "results.md").read_text(encoding="utf-8")
    board = readme.split("## Leaderboard", 1)[1].split("\n## ", 1)[0]
    header = next(line for line in board.splitlines() if line.startswith("| policy"))
    tasks = [cell.strip().strip("`") for cell in header.strip().strip("|").split("|")[1:]]
    quoted = _table_rows(board)
    assert tasks and quoted
    for column, task in enumerate(tasks):
        section = results.split(f"## `{task}`\n", 1)[1].split("\n## ", 1)[0]
        measured = {policy: cells[0] for policy, cells in _table_rows(section).items()}
        for policy, cells in quoted.items():
            assert cells[column] == measured.get(policy, "-"), (task, policy)
