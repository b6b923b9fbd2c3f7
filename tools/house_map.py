"""`python tools/house_map.py [PACKAGE_DIR] [--svg OUT.svg] [--markdown OUT.md]`: the shape of a Python
package as its imports draw it - rooms (subpackages, or modules for a flat package), the arrows
between modules and between rooms, floors (the longest chain of imports below each module), import
circles, and the largest modules and classes. It reads the sources with the same AST walk as
tests/packaging/test_layering.py (top-level and lazy imports alike). docs/HOUSE.md and docs/house.svg
are its output for host/src/telefmg."""

from __future__ import annotations

import argparse
import ast
import json
import sys
from collections import Counter
from pathlib import Path
from xml.sax.saxutils import escape

REPO = Path(__file__).resolve().parents[1]


def modules_of(root: Path) -> dict[str, Path]:
    name = root.name
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = [name, *path.relative_to(root).with_suffix("").parts]
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def reexports(mods: dict[str, Path]) -> dict[str, dict[str, str]]:
    """For each package, the names its __init__ takes from its own modules: name -> that module."""
    out: dict[str, dict[str, str]] = {}
    for m, p in mods.items():
        if p.name != "__init__.py":
            continue
        for node in ast.parse(p.read_text()).body:
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
                out.setdefault(m, {}).update({a.asname or a.name: f"{m}.{node.module}" for a in node.names})
    return out


def imports_of(module: str, path: Path, known: set[str], through: dict[str, dict[str, str]]) -> set[str]:
    """The package's own modules this one imports: a name taken from a package counts as the module it
    is defined in (its submodule of that name, or the one its __init__ takes it from)."""
    is_pkg = path.name == "__init__.py"
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_pkg else module.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            targets = [
                f"{target}.{a.name}"
                if f"{target}.{a.name}" in known
                else through.get(target, {}).get(a.name, target)
                if target != module
                else target
                for a in node.names
            ]
        else:
            continue
        for t in targets:
            while t and t not in known:
                t = t.rpartition(".")[0]
            if t and t != module:
                found.add(t)
    return found


def room_of(module: str, root: Path) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "(package)"
    return parts[1] if (root / parts[1]).is_dir() else f"{parts[1]}.py"


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected groups of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def floors(graph: dict[str, set[str]]) -> dict[str, int]:
    """1 + the longest chain of imports below each module (a circle counts as one floor)."""
    group = {m: i for i, g in enumerate(circles(graph)) for m in g}
    memo: dict[str, int] = {}

    def floor(v: str, seen: frozenset[str]) -> int:
        if v in memo:
            return memo[v]
        below = [w for w in graph[v] if w not in seen and not (v in group and group.get(w) == group[v])]
        memo[v] = 1 + max((floor(w, seen | {w}) for w in below), default=0)
        return memo[v]

    return {m: floor(m, frozenset({m})) for m in graph}


def survey(root: Path) -> dict:
    mods = modules_of(root)
    known = set(mods)
    through = reexports(mods)
    graph = {m: imports_of(m, p, known, through) for m, p in mods.items()}
    rooms = {m: room_of(m, root) for m in mods}
    room_arrows = Counter((rooms[a], rooms[b]) for a, deps in graph.items() for b in deps if rooms[a] != rooms[b])
    lines = {m: len(p.read_text().splitlines()) for m, p in mods.items()}
    classes = []
    for m, p in mods.items():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ClassDef):
                classes.append((node.end_lineno - node.lineno + 1, f"{m}.{node.name}"))
    fl = floors(graph)
    return {
        "package": root.name,
        "modules": len(mods),
        "lines": sum(lines.values()),
        "rooms": sorted(Counter(rooms.values()).items()),
        "arrows": sum(len(d) for d in graph.values()),
        "room_arrows": sorted(((a, b, n) for (a, b), n in room_arrows.items()), key=lambda t: (t[0], t[1])),
        "floors": max(fl.values()),
        "room_floors": {r: max(fl[m] for m in mods if rooms[m] == r) for r in set(rooms.values())},
        "circles": circles(graph),
        "largest_modules": sorted(((n, m) for m, n in lines.items()), reverse=True)[:5],
        "largest_classes": sorted(classes, reverse=True)[:5],
    }


def markdown(s: dict) -> str:
    out = [
        f"# The house of `{s['package']}`",
        "",
        "Drawn from its imports by `python tools/house_map.py host/src/telefmg --svg docs/house.svg "
        "--markdown docs/HOUSE.md` (top-level and lazy imports; `tests/packaging/test_layering.py` holds the "
        "rooms to their arrows).",
        "",
        "![rooms and the arrows between them](house.svg)",
        "",
        f"- {s['modules']} modules, {s['lines']:,} lines, {len(s['rooms'])} rooms, {s['arrows']} import arrows "
        f"between modules, {s['floors']} floors, {len(s['circles'])} import circles"
        + (": " + "; ".join(" <-> ".join(c) for c in s["circles"]) if s["circles"] else ""),
        "- largest modules: " + ", ".join(f"`{m}` {n}" for n, m in s["largest_modules"]),
        "- largest classes: " + ", ".join(f"`{m}` {n}" for n, m in s["largest_classes"]),
        "",
        "| room | modules | highest floor |",
        "|---|---|---|",
        *[f"| {r} | {n} | {s['room_floors'][r]} |" for r, n in s["rooms"]],
        "",
        "| from | to | imports |",
        "|---|---|---|",
        *[f"| {a} | {b} | {n} |" for a, b, n in s["room_arrows"]],
    ]
    return "\n".join(out) + "\n"


def svg(s: dict) -> str:
    """Rooms as boxes, each on the row of its highest floor (the command line on top), arrows down."""
    rows: dict[int, list[str]] = {}
    for r, _ in s["rooms"]:
        rows.setdefault(s["room_floors"][r], []).append(r)
    levels = sorted(rows, reverse=True)
    w, h, gap_x, gap_y = 150, 36, 30, 70
    width = max(len(v) for v in rows.values()) * (w + gap_x) + gap_x
    pos = {}
    for i, level in enumerate(levels):
        row = sorted(rows[level])
        x0 = (width - len(row) * (w + gap_x) + gap_x) / 2
        for j, r in enumerate(row):
            pos[r] = (x0 + j * (w + gap_x), 20 + i * (h + gap_y))
    height = 20 + len(levels) * (h + gap_y)
    count = dict(s["rooms"])
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" font-family="sans-serif" '
        'font-size="12">',
        '<defs><marker id="a" viewBox="0 0 10 10" refX="10" refY="5" markerWidth="6" markerHeight="6" '
        'orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="#555"/></marker></defs>',
    ]
    for a, b, n in s["room_arrows"]:
        (xa, ya), (xb, yb) = pos[a], pos[b]
        x1, y1, x2, y2 = xa + w / 2, ya + h, xb + w / 2, yb
        if y2 <= y1:  # same row or upwards: leave from the side
            y1, y2 = ya + h / 2, yb + h / 2
            x1, x2 = (xa + w, xb) if xb > xa else (xa, xb + w)
        parts.append(
            f'<line x1="{x1:.0f}" y1="{y1:.0f}" x2="{x2:.0f}" y2="{y2:.0f}" stroke="#555" '
            f'stroke-width="{min(1 + n / 3, 5):.1f}" marker-end="url(#a)"><title>{escape(a)} -> {escape(b)}: {n}'
            "</title></line>"
        )
    for r, (x, y) in pos.items():
        parts.append(f'<rect x="{x:.0f}" y="{y:.0f}" width="{w}" height="{h}" rx="6" fill="#eef3fb" stroke="#345"/>')
        parts.append(
            f'<text x="{x + w / 2:.0f}" y="{y + h / 2 + 4:.0f}" text-anchor="middle">{escape(r)} ({count[r]})</text>'
        )
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("package", nargs="?", default=str(REPO / "host" / "src" / "telefmg"), help="a package folder")
    ap.add_argument("--svg", help="write the rooms' picture here")
    ap.add_argument("--markdown", help="write the report here")
    ap.add_argument("--json", action="store_true", help="print the survey as JSON")
    args = ap.parse_args(argv)
    root = Path(args.package)
    if not (root / "__init__.py").is_file():
        print(f"house_map: {root} is not a package folder (no __init__.py)", file=sys.stderr)
        return 2
    s = survey(root)
    if args.svg:
        Path(args.svg).write_text(svg(s))
    if args.markdown:
        Path(args.markdown).write_text(markdown(s))
    print(json.dumps(s, indent=1) if args.json else markdown(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
