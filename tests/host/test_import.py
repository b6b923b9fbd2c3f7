"""`telefmg import`: three shapes of real data sets come out row for row; every trap is reported and
every bad import is one coded line naming the file, the row and the fix; the FlexGrid preset gives
exactly the sessions the earlier FlexGrid importer gave."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from import_shapes import band12, grid60, shoulder32, write_csv

from telefmg.recording.reader import list_sessions, load_session, open_recording

REPO = Path(__file__).resolve().parents[2]


def telefmg(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "telefmg.cli", *args], capture_output=True, text=True, timeout=120)


def imported(path: Path) -> dict:
    with open_recording(path) as f:
        return {(s["user"]["name"], s["notes"]): s for s in (_with_notes(f, n) for n in list_sessions(f))}


def _with_notes(f, name):
    s = load_session(f, name)
    s["notes"] = f[name].attrs["notes"].decode().splitlines()[0]
    return s


def _same_rows(got: dict, wrote: dict) -> None:
    assert set(got) == set(wrote)
    for key, (x, y) in wrote.items():
        s = got[key]
        np.testing.assert_array_equal(s["raw"], x)  # every row, every cell, in the file's order
        np.testing.assert_array_equal(s["calibrated"], x)  # no baseline asked for
        np.testing.assert_array_equal(s["values"], y)


def test_a_60_cell_9hz_grid_with_finger_presses_sessions_in_a_column(tmp_path):
    shape = grid60(tmp_path / "in")
    out = tmp_path / "g.h5"
    r = telefmg(
        "import",
        str(tmp_path / "in"),
        "--out",
        str(out),
        "--sensors",
        "cell0..cell59",
        "--grid",
        "6x10",
        "--labels",
        "press_*",
        "--label-units",
        "N",
        "--time",
        "time_ms",
        "--time-unit",
        "ms",
        "--session-by",
        "column:trial",
        "--user-by",
        "file",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert len(report["sessions"]) == 8 and report["findings"] == []
    got = imported(out)
    _same_rows(got, shape["sessions"])
    s = got[("p1", "trial=2")]
    assert s["grid"] == (6, 10) and s["label_names"] == shape["labels"] and s["label_units"] == ["N"] * 5
    assert s["rate_hz"] == pytest.approx(9.0, rel=1e-3)
    assert s["t_host"][1] - s["t_host"][0] == pytest.approx(1 / 9, rel=1e-3)  # ms read as ms


def test_a_32_sensor_shoulder_band_in_metres_sessions_in_files_users_in_folders(tmp_path):
    shape = shoulder32(tmp_path / "in")
    out = tmp_path / "s.h5"
    r = telefmg(
        "import",
        str(tmp_path / "in"),
        "--out",
        str(out),
        "--sensors",
        "fsr1..fsr32",
        "--labels",
        "elbow_x,elbow_y,elbow_z,wrist_*",
        "--label-units",
        "m",
        "--time",
        "t",
    )
    assert r.returncode == 0, r.stderr
    assert "8 session(s) of 2 user(s) (u1, u2), a 1x32 grid" in r.stdout
    got = imported(out)
    _same_rows(got, shape["sessions"])
    assert got[("u2", "session3")]["rate_hz"] == pytest.approx(80.0, rel=0.01)
    assert got[("u1", "session0")]["label_units"] == ["m"] * 6


def test_a_12_sensor_25hz_band_from_npz_without_a_clock(tmp_path):
    shape = band12(tmp_path / "in")
    out = tmp_path / "b.h5"
    r = telefmg(
        "import",
        str(tmp_path / "in"),
        "--out",
        str(out),
        "--sensors",
        "fmg[0]..fmg[11]",
        "--labels",
        "labels[*]",
        "--rate",
        "25",
        "--user-by",
        "name:lab",
    )
    assert r.returncode != 0 and "no sensor column matches 'fmg[0]..fmg[11]'" in r.stderr  # brackets: not a range
    r = telefmg(
        "import",
        str(tmp_path / "in"),
        "--out",
        str(out),
        "--sensors",
        "0:12",
        "--labels",
        "labels*",
        "--rate",
        "25",
        "--user-by",
        "name:lab",
    )
    assert r.returncode == 0, r.stderr
    got = imported(out)
    _same_rows(got, shape["sessions"])
    s = got[("lab", "rec1")]
    assert s["rate_hz"] == 25.0 and s["grid"] == (1, 12) and s["label_units"] == [""] * 4
    np.testing.assert_allclose(np.diff(s["t_host"]), 0.04)


def _csv(path, rows, header=("time", "a", "b", "c", "y1", "y2")):
    return write_csv(path, list(header), rows)


def _good_rows(n=200, start=0.0, rate=40.0, seed=0):
    rng = np.random.default_rng(seed)
    return [
        [f"{start + i / rate:.4f}", *rng.integers(100, 900, 3), *np.round(rng.normal(0, 1, 2), 3)] for i in range(n)
    ]


ARGS = ("--sensors", "a,b,c", "--labels", "y1,y2")


def test_the_traps_are_reported_not_silently_fixed(tmp_path):
    d = tmp_path / "in"
    rows = _good_rows()
    rows[5][4] = rows[6][5] = ""  # two rows without labels
    for r in rows:
        r[3] = 500  # column c never changes: a dead channel
    _csv(d / "a_one.csv", rows)
    (d / "b_copy.csv").write_bytes((d / "a_one.csv").read_bytes())  # the same file twice
    reset = _good_rows(150, seed=1) + _good_rows(150, start=0.0, seed=2)  # the clock starts again
    _csv(d / "reset.csv", reset)
    big = _good_rows(200, seed=3)
    for r in big:
        r[4], r[5] = float(r[4]) * 1000, float(r[5]) * 1000  # the same labels in other units
    _csv(d / "units.csv", big)
    r = telefmg("import", str(d), "--out", str(tmp_path / "o.h5"), *ARGS, "--json")
    assert r.returncode == 0, r.stderr
    found = {(f["kind"], Path(f["file"]).name): f["message"] for f in json.loads(r.stdout)["findings"]}
    assert "2 rows without labels left out (rows 7, 8)" in found[("unlabelled_rows", "a_one.csv")]
    assert found[("dead_channel", "a_one.csv")].endswith("value all session: c (kept, marked dead)")
    assert "the same bytes as" in found[("duplicate_file", "b_copy.csv")]
    assert "clock goes back at row 152" in found[("clock_reset", "reset.csv")]
    assert "unit changes between files" in found[("units_change", "units.csv")]
    assert "not changed" in found[("units_change", "units.csv")]
    names = [s["name"] for s in json.loads(r.stdout)["sessions"]]
    assert names == ["a_one", "reset", "reset#2", "units"]  # the copy left out, the reset split
    got = imported(tmp_path / "o.h5")
    assert len(got[("in", "a_one")]["raw"]) == 198 and got[("in", "reset#2")]["raw"].shape == (150, 3)


BAD = {
    "missing column": (
        lambda rows: rows,
        ("--sensors", "a,b,d", "--labels", "y1,y2"),
        "row 1: no sensor column matches 'd'",
    ),
    "text in a sensor": (
        lambda rows: rows[:40] + [[*rows[40][:2], "n/a", *rows[40][3:]]] + rows[41:],
        ARGS,
        "row 42: column 'b' holds text",
    ),
    "a label that never moves": (lambda rows: [[*r[:5], 0.5] for r in rows], ARGS, "label column 'y2' never moves"),
    "two rates": (
        lambda rows: rows[:100] + _good_rows(100, start=2.5, rate=10.0),
        ARGS,
        "two rates in one session: 40 Hz, then 10 Hz from about here",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_a_bad_import_is_one_coded_line_naming_the_file_the_row_and_the_fix(tmp_path, case):
    change, args, expected = BAD[case]
    path = _csv(tmp_path / "bad.csv", change(_good_rows()))
    out = tmp_path / "o.h5"
    r = telefmg("import", str(path), "--out", str(out), *args)
    assert r.returncode == 2 and r.stdout == ""
    line = r.stderr.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert line.startswith(f"telefmg: error E61 bad_file: {path}") and expected in line, line
    assert "; " in line  # the fix follows the problem
    assert not out.exists()  # nothing half-written


def test_two_rates_name_the_row_where_the_rate_changes(tmp_path):
    path = _csv(tmp_path / "bad.csv", _good_rows(100) + _good_rows(100, start=2.5, rate=10.0))
    r = telefmg("import", str(path), "--out", str(tmp_path / "o.h5"), *ARGS)
    row = int(r.stderr.split("row ")[1].split(":")[0])
    assert 95 <= row <= 110  # where the 10 Hz rows begin (row 102), to within the rate's window


def test_the_flexgrid_preset_gives_the_earlier_importers_sessions_bit_for_bit(tmp_path):
    """The digests of the sessions the FlexGrid importer gave before it became a preset (its four input
    normalisations), so that external-check and the ladder keep their figures."""
    pytest.importorskip("model_export")
    from model_export.data import data_hash
    from model_export.external import load_external, load_flexgrid_dir

    out = tmp_path / "fg.h5"
    r = telefmg("import", str(REPO / "datasets/flexgrid"), "--preset", "flexgrid", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "units_change" in r.stdout and sum(line.startswith("skipped: ") for line in r.stdout.splitlines()) == 7
    before = {"none": "d0f9689ca6baee86", "baseline": "ec632490ae2c130c", "standardise": "df38e9d43f1534e0",
              "first_minute": "e9d687fba177161b"}  # fmt: skip
    for norm, digest in before.items():
        assert data_hash(load_flexgrid_dir(REPO / "datasets/flexgrid", input_norm=norm)) == digest
        assert data_hash(load_external(out, input_norm=norm)) == digest  # and through the written recording


def test_sessions_by_folder_join_the_folders_files_in_order(tmp_path):
    d = tmp_path / "in"
    for k, folder in enumerate(("day1", "day2")):
        _csv(d / folder / "a.csv", _good_rows(120, seed=2 * k))
        _csv(d / folder / "b.csv", _good_rows(80, start=3.0, seed=2 * k + 1))
    out = tmp_path / "o.h5"
    r = telefmg("import", str(d), "--out", str(out), *ARGS, "--session-by", "folder", "--user-by", "name:me")
    assert r.returncode == 0, r.stderr
    got = imported(out)
    assert set(got) == {("me", "day1"), ("me", "day2")}
    s = got[("me", "day2")]
    assert s["raw"].shape == (200, 3) and (np.diff(s["t_host"]) > 0).all()  # b.csv's rows after a.csv's
    expect = np.array([r[1:4] for r in _good_rows(120, seed=2) + _good_rows(80, start=3.0, seed=3)], np.float32)
    np.testing.assert_array_equal(s["raw"], expect)
