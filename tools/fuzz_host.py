"""Fuzzes the host's edges for `make fuzz`, in bounded time: (1) the recording reader with mutated
HDF5 files (bytes flipped, cut, grown), each case in a child process with a time limit, so a hang
is a finding too; (2) the CLI's argument parsing with random options and values. A case passes when
it succeeds or fails with TeleFMGError / a one-line argument error; anything else is reported."""

from __future__ import annotations

import argparse
import contextlib
import io
import multiprocessing as mp
import random
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CASE_TIMEOUT_S = 10


def _read_everything(path: str) -> str:
    from telefmg.errors import TeleFMGError
    from telefmg.recording.reader import list_sessions, load_session, open_recording, session_summary

    try:
        f = open_recording(path)
        try:
            for name in list_sessions(f):
                load_session(f, name)
                session_summary(f, name)
        finally:
            f.close()
        return "ok"
    except TeleFMGError:
        return "refused"
    except Exception as e:  # a finding: the reader let something else out
        return f"BUG {type(e).__name__}: {e}"


def _make_recording(path: Path) -> None:
    from telefmg.driver.frames import Frames
    from telefmg.recording.writer import RecordingWriter

    n = 500
    ar = np.arange(n)
    frames = Frames(
        ar,
        ar * 25_000,
        ar * 0.025,
        ar * 0.025,
        np.zeros(n, np.uint8),
        np.ones(n, np.uint16),
        np.full((n, 28), 1000, np.uint16),
        np.zeros((n, 28), np.float32),
    )
    with RecordingWriter(path, band_info={"n": 28}, glove_info={"n": 10}, rate_hz=40) as w:
        w.write_baseline(1, np.ones(28), np.ones(28))
        w.write_frames("band", frames)
        w.write_labels(np.zeros((n, 10), np.float32))


def _mutate(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    kind = rng.choice(("flip", "flip", "cut", "grow", "zero"))
    if kind == "flip":
        for _ in range(rng.randint(1, 16)):
            b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
    elif kind == "cut":
        del b[rng.randrange(8, len(b)) :]
    elif kind == "grow":
        b += bytes(rng.randrange(256) for _ in range(rng.randint(1, 4096)))
    else:
        start = rng.randrange(len(b))
        b[start : start + rng.randint(1, 512)] = bytes(min(512, len(b) - start))
    return bytes(b)


def fuzz_recordings(seconds: float, seed: int) -> dict:
    rng = random.Random(seed)
    tmp = Path(tempfile.mkdtemp(prefix="telefmg-fuzz-"))
    good = tmp / "good.h5"
    _make_recording(good)
    data = good.read_bytes()
    counts = {"ok": 0, "refused": 0, "hang": 0, "bug": 0}
    findings = []
    deadline = time.monotonic() + seconds
    with mp.get_context("spawn").Pool(1) as pool:
        while time.monotonic() < deadline:
            case = tmp / "case.h5"
            case.write_bytes(_mutate(data, rng))
            try:
                out = pool.apply_async(_read_everything, (str(case),)).get(CASE_TIMEOUT_S)
            except mp.TimeoutError:
                counts["hang"] += 1
                kept = tmp / "hang.h5"
                case.rename(kept)
                findings.append(f"hang reading {kept}")
                pool.terminate()
                break  # the pool is gone with the hung worker; report what was found
            key = "bug" if out.startswith("BUG") else out
            counts[key] += 1
            if key == "bug":
                findings.append(out)
    return {"cases": sum(counts.values()), **counts, "findings": sorted(set(findings))[:10]}


def _random_value(rng: random.Random) -> str:
    return rng.choice(
        [
            "0",
            "-1",
            "1",
            "nan",
            "inf",
            "-inf",
            "1e308",
            "70000",
            "3.5",
            "",
            "x",
            "sim://?seed=-1",
            "sim://?minutes=0",
            "sim://?faults=stall=1@0",
            "9" * 40,
            "-0",
            "0x10",
            " 5",
            "1_000",
        ]
    )


def fuzz_cli_args(seconds: float, seed: int) -> dict:
    from telefmg.cli import build_parser

    rng = random.Random(seed)
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    commands = {
        name: [o for a in p._actions for o in a.option_strings if o not in ("-h", "--help")]
        for name, p in sub.choices.items()
    }
    counts = {"parsed": 0, "refused": 0, "bug": 0}
    findings = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        name = rng.choice(sorted(commands))
        argv = [name]
        for _ in range(rng.randint(0, 6)):
            argv += [rng.choice(commands[name]), _random_value(rng)]
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err):
                parser.parse_args(argv)
            counts["parsed"] += 1
        except SystemExit as e:
            lines = err.getvalue().strip().splitlines()
            ok = e.code == 2 and len(lines) == 1 and lines[0].startswith("telefmg: error E70")
            counts["refused" if ok else "bug"] += 1
            if not ok:
                findings.append(f"{argv}: {lines[:2]}")
        except Exception as e:  # a finding: a validator raised something else
            counts["bug"] += 1
            findings.append(f"{argv}: {type(e).__name__}: {e}")
    return {"cases": sum(counts.values()), **counts, "findings": findings[:10]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=60.0, help="time for each of the two fuzzers")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rec = fuzz_recordings(args.seconds, args.seed)
    print(f"recording reader: {rec}")
    cli = fuzz_cli_args(args.seconds, args.seed)
    print(f"cli arguments: {cli}")
    return 1 if rec["bug"] or rec["hang"] or cli["bug"] else 0


if __name__ == "__main__":
    sys.exit(main())
