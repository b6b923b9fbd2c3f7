"""Files stay small and single-purpose: no Python file over 300 lines, no class over 200, in the
four packages."""

import ast
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
ROOTS = (
    "host/src/telefmg",
    "hil_sim/src/hil_sim",
    "model_export/src/model_export",
    "teleop/src/teleop",
    "dashboard/src/telefmg_dashboard",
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


def test_no_issue_numbers_in_code_help_or_docstrings():
    # the tracker is not the code's context: say what and why in words
    import re

    pattern = re.compile(r"\bissue\s*#?\d+|\(#\d+\)", re.IGNORECASE)
    found = {
        f"{p.relative_to(REPO)}:{i}": line.strip()
        for p in sources()
        for i, line in enumerate(p.read_text().splitlines(), 1)
        if pattern.search(line)
    }
    assert found == {}
