"""The model commands on imported data of three shapes (tests/import_shapes.py): the ladder runs end to
end on each with its own sessions and users, the model's head is sized from the labels, and every
figure is named for the labels' unit (N, cm from metres, R^2 first where there is none)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from import_shapes import band12, grid60, shoulder32


def telefmg(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "telefmg.cli", *args], capture_output=True, text=True, timeout=timeout)


def _imported(tmp_path: Path, shape: str, sessions: int = 5, n: int = 300) -> Path:
    src, out = tmp_path / shape, tmp_path / f"{shape}.h5"
    if shape == "grid60":
        grid60(src, users=("p1", "p2"), trials=5, n=200)
        args = ["--sensors", "cell0..cell59", "--grid", "6x10", "--labels", "press_*", "--label-units", "N",
                "--time", "time_ms", "--time-unit", "ms", "--session-by", "column:trial",
                "--user-by", "file"]  # fmt: skip
    elif shape == "shoulder32":
        shoulder32(src, users=("u1", "u2"), sessions=5, n=300)
        args = ["--sensors", "fsr1..fsr32", "--labels", "elbow_*,wrist_*", "--label-units", "m", "--time", "t"]
    else:
        band12(src, sessions=sessions, n=n)
        args = ["--sensors", "0:12", "--labels", "labels*", "--rate", "25"]
    r = telefmg("import", str(src), "--out", str(out), *args)
    assert r.returncode == 0, r.stderr
    return out


UNITS = {"grid60": "N", "shoulder32": "cm", "band12": ""}


@pytest.mark.parametrize("shape", list(UNITS))
def test_the_ladder_runs_on_imported_data_with_its_own_sessions_users_and_unit(tmp_path, shape):
    data = _imported(tmp_path, shape)
    out = tmp_path / "ladder"
    r = telefmg(
        "ladder",
        "--data",
        str(data),
        "--archs",
        "mean,ridge,ridge+donning",
        "--val-donnings",
        "1",
        "--test-donnings",
        "1",
        "--out",
        str(out),
        "--no-progress",
    )
    assert r.returncode == 0, r.stderr
    res = json.loads((out / "ladder.json").read_text())
    unit = UNITS[shape]
    assert res["unit"] == unit
    key = f"mean_{unit or 'label_units'}"
    rows = res["rows"]
    two_users = shape != "band12"
    assert res["donnings"] == {"train": 3, "validation": 1, "test": 1, "new_users": 5 if two_users else 0}
    assert bool(rows.get("new_user")) == two_users
    # the sensors carry the labels: a fitted model beats the mean within a donning and on a new one
    assert rows["temporal"]["ridge"][key] < 0.5 * rows["temporal"]["mean"][key]
    assert rows["new_donning"]["ridge"][key] < rows["new_donning"]["mean"][key]
    md = (out / "ladder.md").read_text()
    assert f"Mean absolute error ({unit or 'each label' + chr(39) + 's own unit'})" in md


def test_a_network_trained_on_positions_in_metres_reports_cm_and_names_its_outputs(tmp_path):
    data = _imported(tmp_path, "shoulder32")
    model = tmp_path / "m.pt"
    r = telefmg(
        "train",
        "--data",
        str(data),
        "--arch",
        "fcnn",
        "--epochs",
        "2",
        "--max-steps",
        "5",
        "--out",
        str(model),
        "--no-progress",
    )
    assert r.returncode == 0, r.stderr
    r = telefmg("evaluate", "--data", str(data), "--model", str(model), "--json")
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res["unit"] == "cm" and 0 < res["mean_cm"] < 100 and "r2" in res
    assert list(res["table2"]) == ["elbow_x", "elbow_y", "elbow_z", "wrist_x", "wrist_y", "wrist_z"]
    r = telefmg("evaluate", "--data", str(data), "--model", str(model))
    assert r.stdout.startswith("mean error ") and " cm (R^2 " in r.stdout.splitlines()[0]
    r = telefmg("export", "--model", str(model), "--out", str(tmp_path / "onnx"))
    assert r.returncode == 0, r.stderr
    import onnx

    meta = {p.key: p.value for p in onnx.load(str(tmp_path / "onnx" / "model.window.onnx")).metadata_props}
    assert json.loads(meta["joint_names"])[:2] == ["elbow_x", "elbow_y"]
    assert json.loads(meta["joint_units"]) == ["cm"] * 6


def test_labels_without_a_unit_are_scored_by_r2_first(tmp_path):
    data = _imported(tmp_path, "band12")
    model = tmp_path / "m.pt"
    r = telefmg("train", "--data", str(data), "--arch", "fcnn", "--epochs", "1", "--max-steps", "3",
                "--out", str(model), "--no-progress")  # fmt: skip
    assert r.returncode == 0, r.stderr
    r = telefmg("evaluate", "--data", str(data), "--model", str(model))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("R^2 ") and "each label's unit" in r.stdout.splitlines()[0]


@pytest.mark.slow
@pytest.mark.timeout(1200)  # every model on every split, as on the FlexGrid data: minutes on 2 cores
def test_external_check_runs_on_an_import(tmp_path):
    data = _imported(tmp_path, "band12", sessions=4, n=150)  # the fewest the splits take: every model, every fold
    r = telefmg("external-check", "--data", str(data), "--out", str(tmp_path / "ext"), "--epochs", "1",
                "--max-steps", "1", "--no-progress")  # fmt: skip
    assert r.returncode == 0, r.stderr
    res = json.loads((tmp_path / "ext" / "external_check.json").read_text())
    assert res["sessions"] == 4 and res["grid"] == [1, 12] and res["labels"] == 4
    rf = next(x for x in res["splits"]["within session, pooled"] if x["model"] == "ridge")
    assert rf["r2"] > 0.5  # the sensors carry the labels
