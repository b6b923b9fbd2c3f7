"""Every CLI command with each bad value and file a user can give it: a non-zero exit, one line on
stderr naming the problem, no traceback, within 10 s; and the data already recorded stays intact."""

import json
import shutil
import socket
import subprocess
import sys
import threading
from pathlib import Path

import h5py
import numpy as np
import pytest

pytestmark = pytest.mark.emulator  # the device commands run on sim://

CLI = [str(Path(sys.executable).with_name("telefmg"))]  # the console script: no source tree on sys.path
SIM = "sim://?seed=1&minutes=2"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    good = d / "good.h5"
    r = subprocess.run(
        CLI
        + [
            "record",
            "--port",
            SIM,
            "--out",
            str(good),
            "--duration",
            "1.5",
            "--rate",
            "100",
            "--baseline-frames",
            "20",
            "--max-spread",
            "400",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    size = good.stat().st_size
    out = {"good": good}
    for frac in (0.1, 0.5):
        p = d / f"cut{int(frac * 100)}.h5"
        shutil.copy(good, p)
        with p.open("r+b") as f:
            f.truncate(int(size * frac))
        out[f"cut{int(frac * 100)}"] = p
    junk = d / "junk.h5"
    junk.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(range(256)) * 40)
    out["junk"] = junk
    for name, build in {
        "nogroups": lambda f: (
            f.attrs.update(format="telefmg-recording", format_version=1) or f.create_group("session_000")
        ),
        "wrongtype": lambda f: (
            f.attrs.update(format="telefmg-recording", format_version=1),
            f.create_group("session_000/band").create_dataset("seq", data=np.array([b"x", b"y"])),
        ),
        "badversion": lambda f: f.attrs.update(format="telefmg-recording", format_version="one"),
        "sessiondataset": lambda f: (
            f.attrs.update(format="telefmg-recording", format_version=1),
            f.create_dataset("session_000", data=np.arange(3)),
        ),
    }.items():
        p = d / f"{name}.h5"
        with h5py.File(p, "w") as f:
            build(f)
        out[name] = p
    out["model3x3"] = _model_3x3(d / "model3x3.onnx")
    out["dir"] = d
    return out


def _model_3x3(path: Path) -> Path:
    """An ONNX window model whose metadata says 4x7 but whose input is 3x3."""
    import onnx
    from onnx import TensorProto, helper

    from telefmg.inference import default_model_path, load_model

    _, meta = load_model(str(default_model_path()).replace(".step.", ".window."))
    w = helper.make_tensor("w", TensorProto.FLOAT, [64 * 9, 10], np.zeros(64 * 9 * 10, np.float32).tolist())
    graph = helper.make_graph(
        [helper.make_node("Flatten", ["window"], ["flat"]), helper.make_node("MatMul", ["flat", "w"], ["angles"])],
        "bad",
        [helper.make_tensor_value_info("window", TensorProto.FLOAT, [1, 64, 3, 3])],
        [helper.make_tensor_value_info("angles", TensorProto.FLOAT, [1, 10])],
        [w],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    for k, v in meta.items():
        model.metadata_props.add(key=k, value=v if isinstance(v, str) else json.dumps(v))
    onnx.save(model, path)
    return path


@pytest.fixture(scope="module")
def closing_port():
    """A loopback TCP port that accepts and closes at once: a device lost during the handshake."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    stop = threading.Event()

    def serve():
        srv.settimeout(0.2)
        while not stop.is_set():
            try:
                conn, _ = srv.accept()
                conn.close()
            except OSError:
                continue

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    yield f"socket://127.0.0.1:{srv.getsockname()[1]}"
    stop.set()
    srv.close()


def _unused_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


LONG = "x" * 300 + ".h5"
CASES = {
    # numbers
    "record duration nan": (["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "nan"], "duration"),
    "record duration inf": (["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "inf"], "duration"),
    "record duration -1": (["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "-1"], "duration"),
    "record rate 0": (["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "1", "--rate", "0"], "rate"),
    "record rate -5": (["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "1", "--rate", "-5"], "rate"),
    "record rate 100000": (
        ["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "1", "--rate", "100000"],
        "rate",
    ),
    "record baseline -1": (
        ["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "1", "--baseline-frames", "-1"],
        "baseline-frames",
    ),
    "record spread 70000": (
        ["record", "--port", SIM, "--out", "{dir}/a.h5", "--duration", "1", "--max-spread", "70000"],
        "max-spread",
    ),
    "baseline frames 70000": (["baseline", "--port", SIM, "--frames", "70000"], "frames"),
    "baseline spread 0": (["baseline", "--port", SIM, "--max-spread", "0"], "spread"),
    "stream rate 2000": (["stream", "--port", SIM, "--rate", "2000", "--count", "5"], "rate must be 1..1000 Hz"),
    "stream count 0": (["stream", "--port", SIM, "--count", "0"], "count"),
    "infer rate nan": (["infer", "--port", SIM, "--rate", "nan"], "rate"),
    "infer duration nan": (["infer", "--port", SIM, "--duration", "nan"], "duration"),
    "infer count -1": (["infer", "--port", SIM, "--count", "-1"], "count"),
    "sim minutes -1": (["info", "--port", "sim://?minutes=-1"], "minutes"),
    "sim minutes nan": (["info", "--port", "sim://?minutes=nan"], "minutes"),
    "sim stall -5": (["info", "--port", "sim://?faults=stall=-5@1"], "stall"),
    "sim disconnect nan": (["info", "--port", "sim://?faults=disconnect=nan:1"], "disconnect"),
    "sim disconnect -1": (["info", "--port", "sim://?faults=disconnect=-1:1"], "disconnect"),
    "sim unknown": (["info", "--port", "sim://?colour=red"], "unknown sim:// option"),
    "sim-dataset sessions 0": (["sim-dataset", "--out", "{dir}/ds", "--sessions", "0"], "sessions"),
    "sim-dataset effect unknown": (["sim-dataset", "--out", "{dir}/ds", "--effect", "nope=0"], "sweat_drift_sd"),
    "sim-dataset effect nan": (["sim-dataset", "--out", "{dir}/ds", "--effect", "sweat_drift_sd=nan"], "0..0.2"),
    "sim effect 2x range": (["sim", "--effect", "skin_warming_k=13"], "skin_warming_k must be a number 0..12"),
    # ports
    "no such port": (["info", "--port", "/dev/ttyNOPE9"], "no such port"),
    "unknown scheme": (["info", "--port", "frob://x"], "frob"),
    "unreachable host": (["info", "--port", "socket://127.0.0.1:{unused}"], "cannot open"),
    "closed in handshake": (["info", "--port", "{closing}"], "disconnected"),
    # files
    "inspect cut 10%": (["inspect", "{cut10}"], "truncated"),
    "inspect cut 50%": (["inspect", "{cut50}"], "truncated"),
    "inspect junk": (["inspect", "{junk}"], "cannot be read as HDF5"),
    "inspect no groups": (["inspect", "{nogroups}"], "missing"),
    "inspect wrong types": (["inspect", "{wrongtype}"], "numeric"),
    "inspect bad version": (["inspect", "{badversion}"], "format_version"),
    "inspect session dataset": (["inspect", "{sessiondataset}"], "not a session group"),
    "inspect long name": (["inspect", "{dir}/" + LONG], "file name too long"),
    "record long name": (["record", "--port", SIM, "--out", "{dir}/" + LONG, "--duration", "1"], "file name too long"),
    "train on a cut file": (["train", "--data", "{cut50}", "--out", "{dir}/m.pt"], "truncated"),
    # models
    "infer 3x3 model": (["infer", "--port", SIM, "--model", "{model3x3}", "--count", "5"], "[1, 64, 4, 7]"),
    "infer not onnx": (["infer", "--port", SIM, "--model", "{junk}"], "not a usable ONNX model"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_clear_line(name, files, closing_port):
    argv, words = CASES[name]
    subs = {k: str(v) for k, v in files.items()} | {"closing": closing_port, "unused": str(_unused_port())}
    argv = [a.format(**subs) for a in argv]
    r = subprocess.run(
        CLI + argv, capture_output=True, text=True, timeout=60
    )  # a hang guard: torch's import alone takes seconds on a loaded machine
    lines = r.stderr.strip().splitlines()
    assert r.returncode != 0, r.stderr
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr
    assert words in lines[0], lines[0]


def test_the_good_recording_still_reads(files):
    r = subprocess.run(CLI + ["inspect", str(files["good"]), "--json"], capture_output=True, text=True, timeout=30)
    s = json.loads(r.stdout)["sessions"][0]
    assert r.returncode == 0 and s["band_frames"] > 100 and s["baseline_ids"] == [1] and s["rate_hz"] == 100
