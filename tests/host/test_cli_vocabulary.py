"""One vocabulary across every `telefmg` subcommand: a device is `--port`, an architecture `--arch`, a
trained model's file `--model`; no second spelling of one concept, no word with two meanings; and every
`telefmg` command line the documentation shows still parses (options renamed or removed fail here)."""

import argparse
import re
import shlex
from pathlib import Path

import pytest

from telefmg.cli import build_parser
from telefmg.cli.args import OldSpelling

REPO = Path(__file__).resolve().parents[2]
# a second spelling of a concept -> the one the CLI uses (allowed only as an OldSpelling's old form)
SYNONYMS = {
    "--band": "--port",
    "--serial": "--port",
    "--checkpoint": "--model",
    "--ckpt": "--model",
    "--model-file": "--model",
    "--onnx": "--model",
    "--architecture": "--arch",
    "--kind": "--arch",
    "--models": "--archs",
    # the relaxed-arm baseline's frame count
    "--frames": "--baseline-frames",
    "--base-frames": "--base-training-frames",  # read as the baseline's by a newcomer: say what it counts
    # what a command reads is --data (recordings, or a folder of them); what it writes is --out
    "--dir": "--data",
    "--user-data": "--data",
    "--data-dir": "--out",
    "--work": "--out",
}
# options whose name is a concept of the vocabulary, with what each must be
ARCH_OPTIONS = ("--arch",)
FILE_OPTIONS = ("--model",)


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def spellings(p: argparse.ArgumentParser):
    """(action, current spellings, old spellings) of every option of one subcommand."""
    for action in p._actions:
        old = set(action.old) if isinstance(action, OldSpelling) else set()
        yield action, [o for o in action.option_strings if o not in old], old


def vocabulary_faults(commands: dict[str, argparse.ArgumentParser]) -> list[str]:
    faults = []
    for name, p in sorted(commands.items()):
        for action, current, _ in spellings(p):
            for opt in current:
                if opt in SYNONYMS:
                    faults.append(f"{name} {opt}: say {SYNONYMS[opt]}")
                if opt in ARCH_OPTIONS and not action.choices:
                    faults.append(f"{name} {opt}: an architecture is one of a fixed set (choices)")
                if opt in FILE_OPTIONS and action.choices:
                    faults.append(f"{name} {opt}: a model is a file; an architecture is --arch")
            if len(current) > 1 and all(o.startswith("--") for o in current):
                faults.append(f"{name}: {', '.join(current)} are two spellings of one option")
    return faults


def test_every_subcommand_speaks_one_vocabulary():
    commands = subcommands(build_parser())
    assert {"record", "infer", "train", "export", "calibrate", "teleop", "view"} <= set(commands)
    assert vocabulary_faults(commands) == []


def test_a_second_spelling_is_found():
    p = argparse.ArgumentParser()
    p.add_argument("--checkpoint")
    p.add_argument("--model", choices=["tcn", "fcnn"])
    p.add_argument("--port", "--serial-port")
    faults = vocabulary_faults({"x": p})
    assert any("--checkpoint: say --model" in f for f in faults)
    assert any("--model: a model is a file" in f for f in faults)
    assert any("two spellings" in f for f in faults)


def test_an_old_spelling_still_works_with_a_one_line_note(capsys):
    args = build_parser().parse_args(["export", "--checkpoint", "m.pt", "--out", "x"])
    assert args.model == "m.pt"
    assert "--checkpoint is now --model" in capsys.readouterr().err
    args = build_parser().parse_args(["train", "--data", "d.h5", "--model", "fcnn", "--out", "m.pt"])
    assert args.arch == "fcnn"


def research_options() -> dict[str, list[str]]:
    """The options each study in research/ declares (python -m research.NAME): the same vocabulary."""
    found: dict[str, list[str]] = {}
    for path in sorted((REPO / "research").glob("*.py")):
        for opt in re.findall(r"add_argument\(\s*\"(--[a-z0-9-]+)\"", path.read_text()):
            found.setdefault(opt, []).append(path.stem)
    return found


def test_the_studies_speak_the_same_vocabulary():
    options = research_options()
    assert "--out" in options and "--data" in options
    assert {o: where for o, where in options.items() if o in SYNONYMS} == {}


def test_the_view_is_one_word():
    """The live view: the command `telefmg view`, its package telefmg-view (telefmg_view) in view/, its
    folder telefmg-view/; the old names appear nowhere in the repository."""
    import subprocess

    old = "dash" + "board"  # split: this file is searched too
    hits = subprocess.run(["git", "grep", "-n", "-i", old], cwd=REPO, capture_output=True, text=True).stdout
    assert hits == ""
    assert (REPO / "view" / "src" / "telefmg_view" / "cli.py").is_file()


def documented_command_lines() -> list[tuple[str, str]]:
    """(where, the arguments after `telefmg`) of every telefmg command line in the docs."""
    docs = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md")), *sorted(REPO.glob("*/README.md"))]
    found = []
    for doc in docs:
        for n, line in enumerate(doc.read_text().splitlines(), 1):
            for m in re.finditer(r"(?:\.venv/bin/|^|`)telefmg ([a-z][a-z0-9-]*(?: [^`#|&;]*)?)", line):
                text = m.group(1).strip()
                if re.search(r"\.\.\.|[<\[]|(^|\s)[A-Z][A-Z0-9_.]*(\s|$)", text):  # a usage pattern
                    continue
                found.append((f"{doc.relative_to(REPO)}:{n}", text))
    return found


LINES = documented_command_lines()


def test_the_docs_show_command_lines():
    assert len(LINES) > 20


@pytest.mark.parametrize("where, text", LINES, ids=[w for w, _ in LINES])
def test_every_documented_command_line_parses(where, text, capsys):
    try:
        argv = shlex.split(text)
    except ValueError:
        pytest.skip("not a whole command line")
    commands = subcommands(build_parser())
    if argv[0] not in commands:
        pytest.fail(f"{where}: `telefmg {argv[0]}` is no command")
    p = commands[argv[0]]
    for action in p._actions:  # prose often shows a command with the options it is about, not every one
        action.required = False
    for group in p._mutually_exclusive_groups:
        group.required = False
    if (
        argv[-1].startswith("--")
        and p._option_string_actions.get(argv[-1])
        and p._option_string_actions[argv[-1]].nargs != 0
    ):
        argv = argv[:-1]  # prose naming an option that takes a value, without one
    try:
        _, unknown = p.parse_known_args(argv[1:])
    except SystemExit:
        pytest.fail(f"{where}: `telefmg {text}`: {capsys.readouterr().err.strip()}")
    assert unknown == [], f"{where}: `telefmg {text}`: unknown {unknown}"
    assert "is now" not in capsys.readouterr().err, f"{where}: uses an old spelling"
