"""Files stay small and single-purpose: no Python file over 300 lines, no class over 200, in the
four packages."""

import ast
import re
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ROOTS = (
    "host/src/telefmg",
    "hil_sim/src/hil_sim",
    "model_export/src/model_export",
    "teleop/src/teleop",
    "view/src/telefmg_view",
)


def sources():
    for root in ROOTS:
        yield from sorted((REPO / root).rglob("*.py"))


def test_no_file_over_300_lines():
    long = {str(p.relative_to(REPO)): n for p in sources() if (n := len(p.read_text().splitlines())) > 300}
    assert long == {}


def test_no_class_over_200_lines():
    big = {}
    for p in sources():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ClassDef) and node.end_lineno - node.lineno + 1 > 200:
                big[f"{p.relative_to(REPO)}:{node.name}"] = node.end_lineno - node.lineno + 1
    assert big == {}


# The tracker and the work sessions are not the reader's context: say what and why in words, and leave
# the history to git. (A recording's sessions are data: "its last session" is fine.)
ORDINALS = "first|second|third|fourth|fifth|sixth|seventh|eighth|ninth|tenth|[0-9]+th"
DIARY = re.compile(
    r"\bissue\s*#?\d+|\(#\d+\)|\b(this|an earlier|earlier|previous|the previous) session\b|\bsessions? ago\b"
    rf"|\b(since|in|by|until) the ({ORDINALS}) session\b|\bnot built this\b",
    re.IGNORECASE,
)
TEXT_SUFFIXES = {
    ".py",
    ".md",
    ".cpp",
    ".hpp",
    ".h",
    ".c",
    ".txt",
    ".toml",
    ".ini",
    ".cfg",
    ".sh",
    ".js",
    ".html",
    ".css",
}


def repository_text_files():
    """Every tracked text file but the vendored upstream code (firmware/third_party, vendor/)."""
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    for name in tracked.splitlines():
        path = REPO / name
        if "third_party" in path.parts or "vendor" in path.parts or not path.is_file():
            continue
        if path.suffix in TEXT_SUFFIXES or path.name in ("Makefile", "run"):
            yield path


def diary_lines(paths) -> dict[str, str]:
    return {
        f"{p.relative_to(REPO) if p.is_relative_to(REPO) else p}:{i}": line.strip()
        for p in paths
        for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1)
        if DIARY.search(line)
    }


def test_no_issue_numbers_or_session_words_anywhere_in_the_repository():
    files = list(repository_text_files())
    assert any(p.name == "RESULTS.md" for p in files) and any(p.suffix == ".py" for p in files)
    assert diary_lines(files) == {}


def test_a_diary_line_is_found(tmp_path):
    doc = tmp_path / "NOTES.md"
    diary = (
        "Since the seventh " + "session the graph is faster (" + "iss" + "ue 15)."
    )  # split: this file is checked too
    doc.write_text(f"{diary}\nIts last session is the test.\n")
    assert list(diary_lines([doc]).values()) == [diary]
