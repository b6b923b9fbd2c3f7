"""`make bench`: every figure the issues name, printed as `name: value unit` and written to
bench/results.json (a flat object). Ratios are measured side by side in this one run."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
RESULTS: dict[str, float] = {}


def report(name: str, value: float, unit: str) -> None:
    RESULTS[name] = float(value)
    print(f"{name}: {value:.6g} {unit}", flush=True)


def _callgrind_total(args: list[str], tag: str) -> int:
    out = REPO / "build" / f"callgrind.{tag}.out"
    subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *args], check=True, capture_output=True
    )
    return next(int(line.split()[1]) for line in out.read_text().splitlines() if line.startswith("summary:"))


def bench_core_instructions() -> None:
    exe = str(REPO / "build" / "bench_frame_cost")
    counts = [_callgrind_total([exe, str(n)], str(n)) for n in (0, 2000)]
    report("core_instructions_per_data_frame", (counts[1] - counts[0]) / 2000, "instructions")


def bench_ondevice() -> None:
    """The band's own TCN step: the core against the ONNX step model over 10,000 protocol frames, on the
    native build and as Cortex-M7 code under QEMU, and its instructions a step on both."""
    from importlib import resources

    from hil_sim.dataset import run_session
    from hil_sim.native_model import NativeModel
    from hil_sim.qemu_model import run_on_m7
    from model_export.device_blob import blob_from_step_onnx
    from telefmg.inference import make_runner

    step_onnx = resources.files("telefmg") / "assets" / "tcn_demo.step.onnx"
    band, _, _, _ = run_session("train", 3, 10000 / 40 / 60)
    frames = band.calibrated[:10000].reshape(-1, 4, 7)
    runner = make_runner(step_onnx)
    reference = np.array([runner.step(f) for f in frames])
    image = REPO / "build" / "qemu" / "model.elf"
    # int8 is export's default, the blob the band runs: it has the names; float32 beside it
    names = {
        "float32": ("ondevice_vs_onnx_max_deg", "ondevice_float32_"),
        "int8": ("ondevice_int8_vs_onnx_max_deg", "ondevice_"),
    }
    for weights, (error_name, prefix) in names.items():
        blob = blob_from_step_onnx(step_onnx, weights)
        native = float(np.abs(NativeModel(blob).run(frames) - reference).max())
        m7 = run_on_m7(image, blob, frames)
        worst = max(native, float(np.abs(m7.angles - reference).max()))
        report(error_name, worst, f"deg ({weights}, native and M7, 10,000 frames)")
        report(f"{prefix}instructions_per_step", m7.instructions_mean, f"Cortex-M7 ({weights}, QEMU -icount, SysTick)")
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "demo.fmgm"
            path.write_bytes(blob)
            exe = str(REPO / "build" / "bench_model_cost")
            counts = [_callgrind_total([exe, str(path), str(n)], f"model.{n}") for n in (0, 1000)]
        report(
            f"{prefix}native_instructions_per_step", (counts[1] - counts[0]) / 1000, f"x86-64 ({weights}, callgrind)"
        )
        report(f"{prefix}blob_bytes", len(blob), f"bytes ({weights})")
    report("ondevice_bt_max_hz", _bt_angles_max_hz(blob), "Hz (emulated Bluetooth, ANGLES only, 0 dropped)")


def _bt_angles_max_hz(blob: bytes) -> int:
    """The highest START rate the emulated Bluetooth link carries with ANGLES only and nothing dropped,
    from what INFO says fits down: the same weights labelled for each rate (the link carries bytes)."""
    import telefmg
    from hil_sim.simulator import SimConfig, Simulator
    from telefmg.protocol.model_blob import with_rate

    with Simulator(SimConfig(seed=6, faults="throttle=bt", glove=False)) as sim:
        with telefmg.open(sim.port("band"), timeout=3) as band:
            band.upload_model(with_rate(blob, 40))
            band.set_output(data=False, angles=True)
            rate = band.info.rate_link_max
            while rate > 0:
                band.upload_model(with_rate(blob, rate))
                band.reset_stats()
                band.start(rate)
                got = band.read_angles(3 * rate, timeout=8)
                stats = band.device_stats()
                band.stop()
                band.read_angles(10**6, timeout=0.2)
                if len(got) == 3 * rate and stats["frames_dropped"] == 0:
                    return rate
                rate -= 10
    return 0


def bench_ondevice_demo() -> None:
    """The demo twice on the same emulated session: the host's ONNX model, then the band's own (the
    shipped int8 blob in its flash); task success and frame-to-command latency side by side."""
    from teleop.demo import run_demo

    os.environ.setdefault("MUJOCO_GL", "osmesa")
    for on_device, tag in ((False, "host"), (True, "ondevice")):
        with tempfile.TemporaryDirectory() as tmp:
            s = run_demo(tmp, on_device=on_device)
        report(f"demo_{tag}_task_success", int(s["task_success"].split("/")[0]), "of 10 tasks (seed 3)")
        report(f"demo_{tag}_latency_p99_ms", s["latency"]["p99_ms"], "ms (frame bytes read -> command sent)")


def bench_sim() -> None:
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    from hil_sim.simulator import SimConfig, Simulator
    from telefmg.protocol import MsgType, encode_frame

    sim = Simulator(SimConfig(link="memory", realtime=False, minutes=3))
    for d in sim.devices.values():
        d.endpoint.inbox.append(encode_frame(MsgType.START, {"rate_hz": 40, "oversampling": 4}))
    t0 = time.perf_counter()
    sim.run_fast(120.0)
    dt = time.perf_counter() - t0
    sim.stop()
    os.sched_setaffinity(0, set(range(os.cpu_count())))
    report("sim_fast_x_realtime", 120.0 / dt, "x (band + glove at 40 Hz, one core)")


def bench_paper_dataset() -> None:
    """The paper's training set (15 sessions x 25,530 frames) through the full path, both cores."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run(
            [str(Path(sys.executable).with_name("telefmg")), "sim-dataset", "--out", tmp, "--sessions", "15"]
            + ["--minutes", repr(25530 / 40 / 60), "--jobs", "2"],
            check=True,
            capture_output=True,
        )
        report("sim_paper_dataset_s", time.perf_counter() - t0, "s (15 sessions x 25,530 frames, 2 jobs)")


def bench_decode() -> None:
    from telefmg.protocol import MsgType, encode_frame
    from telefmg.protocol.batch import decode_data_frames

    rng = np.random.default_rng(0)
    frames = [
        encode_frame(
            MsgType.DATA,
            {
                "seq": i,
                "t_us": i * 1000,
                "flags": 4,
                "baseline_id": 1,
                "dropped": 0,
                "n": 28,
                "raw": [int(x) for x in rng.integers(0, 4096, 28)],
            },
        )
        for i in range(5000)
    ]
    buf = b"".join(frames) * 100  # 500,000 frames
    decode_data_frames(buf[: 75 * 1000], 28)
    best = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        batch, _, corrupt, _ = decode_data_frames(buf, 28)
        best = max(best, len(batch) / (time.perf_counter() - t0))
        assert len(batch) == 500_000 and corrupt == 0
    report("decode_frames_per_s", best, "frames/s (batch of 500,000)")


def _sim_process(*extra: str):
    """`telefmg sim --no-glove` in its own process (seed 2 unless extra says otherwise): (process, port)."""
    p = subprocess.Popen(
        [str(Path(sys.executable).with_name("telefmg")), "sim", "--no-glove", "--seed", "2", *extra],
        stdout=subprocess.PIPE,
        text=True,
    )
    port = p.stdout.readline().strip().split(": ", 1)[1]
    return p, port


def bench_stream_cpu() -> None:
    import telefmg

    p, port = _sim_process()
    try:
        with telefmg.open(port) as band:
            band.start(1000)
            band.read(1000, timeout=5)
            c0, t0 = time.process_time(), time.perf_counter()
            n = 0
            while time.perf_counter() - t0 < 8.0:
                n += len(band.read(200, timeout=1))
            cpu = (time.process_time() - c0) / (time.perf_counter() - t0) * 100
            lost = band.stats.frames_lost
    finally:
        p.terminate()
        p.wait()
    report("stream_1khz_cpu_percent", cpu, f"% of one core (host process; {n} frames, {lost} lost)")


def bench_inference() -> None:
    import torch

    from model_export.export import export_onnx
    from model_export.registry import build_model, default_config
    from telefmg.inference import make_runner

    torch.manual_seed(0)
    cfg = default_config("tcn")
    model = build_model(cfg).eval()
    norm = {"x_mean": np.zeros(28), "x_std": np.ones(28), "y_mean": np.zeros(10), "y_std": np.ones(10)}
    paths = export_onnx(model, cfg, norm, REPO / "build" / "bench_onnx", 40.0, "bench", "bench")
    step, win = make_runner(paths["step"]), make_runner(paths["window"])
    x = np.random.default_rng(0).normal(0, 100, (4000, 4, 7)).astype(np.float32)
    for i in range(300):
        step.step(x[i])
        win.step(x[i])
    t0 = time.perf_counter()
    for i in range(4000):
        step.step(x[i])
    s = 4000 / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for i in range(400):
        win.step(x[i])
    w = 400 / (time.perf_counter() - t0)
    report("stream_steps_per_s", s, "steps/s (onnxruntime, 1 thread, batch 1)")
    report("window_steps_per_s", w, f"steps/s (full {cfg.window}-frame window each step)")
    report("stream_vs_window_x", s / w, "x")


def bench_training() -> None:
    import torch

    from model_export.config import TrainConfig
    from model_export.data import Normalizer, Session
    from model_export.registry import build_model, default_config
    from model_export.train import Prepared, steps_per_epoch

    torch.set_num_threads(2)
    rng = np.random.default_rng(0)
    sessions = [
        Session(
            f"s{i}",
            "bench",
            rng.normal(0, 1, (25_530, 4, 7)).astype(np.float32),
            rng.normal(0, 1, (25_530, 10)).astype(np.float32),
        )
        for i in range(15)
    ]
    frames = sum(len(s) for s in sessions)  # 382,950: the paper's 15 training sessions
    norm = Normalizer(np.zeros(28), np.ones(28), np.zeros(10), np.ones(10))
    cfg = default_config("tcn")
    tcfg = TrainConfig()
    data = Prepared(sessions, norm, torch.device("cpu"))
    model = build_model(cfg)
    opt = torch.optim.AdamW(model.parameters(), 1e-3)
    loss_fn = torch.nn.MSELoss()
    warm = cfg.receptive_field - 1

    def seq_step():
        xb, yb = data.chunks(rng, tcfg.batch_chunks, tcfg.chunk)
        loss = loss_fn(model(xb)[:, warm:], yb[:, warm:])
        opt.zero_grad()
        loss.backward()
        opt.step()
        return tcfg.batch_chunks * (tcfg.chunk - warm)

    def window_step():  # naive: every target frame gets its own receptive-field window
        xb, yb = data.windows(rng, 64, cfg.receptive_field)
        loss = loss_fn(model(xb)[:, -1], yb)
        opt.zero_grad()
        loss.backward()
        opt.step()
        return 64

    model.train()
    steps = steps_per_epoch(cfg, tcfg, frames)
    t0 = time.perf_counter()
    targets = sum(seq_step() for _ in range(steps))
    epoch_s = time.perf_counter() - t0
    seq_rate = targets / epoch_s
    for _ in range(3):
        window_step()
    t0 = time.perf_counter()
    wt = sum(window_step() for _ in range(40))
    win_rate = wt / (time.perf_counter() - t0)
    report("train_epoch_s_paper_size", epoch_s, f"s (TCN, {frames} frames, {steps} steps, 2 threads)")
    report("train_seq_vs_window_x", seq_rate / win_rate, "x (target frames/s, seq2seq vs per-window)")


def bench_pose_lag() -> None:
    """How far the predicted pose trails the true one on the emulator's natural motion: the shipped TCN
    at 40 Hz, and TCNs trained here at 100 Hz (4 sessions of 3 min, glove labels, one for validation,
    two held out), scored against the virtual hand's true angles. The 100 Hz TCN is trained first
    without label lead; its lag on the validation session becomes the lead of the second training
    (the glove's delay and the model's own, measured where a user would measure them: on data that is
    not the test); two seeds each, medians."""
    import tempfile

    from model_export.config import TrainConfig
    from model_export.data import Normalizer, load_recordings
    from model_export.registry import shipped_checkpoint
    from model_export.trained import TrainedModel
    from research.lag import pose_lag_ms

    cli = str(Path(sys.executable).with_name("telefmg"))
    with tempfile.TemporaryDirectory() as tmp:
        for rate, sessions in ((40, 1), (100, 7)):
            subprocess.run(
                [cli, "sim-dataset", "--out", f"{tmp}/{rate}", "--rate", str(rate), "--sessions", str(sessions)]
                + ["--minutes", "3", "--seed", "900", "--jobs", "2"],
                check=True,
                capture_output=True,
            )
        test40 = load_recordings([f"{tmp}/40/train.h5"], label="true_angles")[0]
        pred = TrainedModel.load(shipped_checkpoint()).predict(test40.x)
        report("pose_lag_ms_40hz", pose_lag_ms(pred[64:], test40.y[64:], 40), "ms (shipped TCN, true angles)")
        glove = load_recordings([f"{tmp}/100/train.h5"])
        truth = load_recordings([f"{tmp}/100/train.h5"], label="true_angles")
        train, val = glove[:4], glove[4:5]
        glove_lag = np.median([pose_lag_ms(g.y, t.y, 100) for g, t in zip(train, truth[:4])])
        report("glove_lag_ms", float(glove_lag), "ms (the glove's labels behind the true angles, training sessions)")
        norm = Normalizer.fit(train)

        def trained(lead_ms: float) -> tuple[float, float, float]:
            """(test lag, test error, validation lag), medians over two seeds."""
            runs = []
            for seed in (0, 1):
                tcfg = TrainConfig(epochs=8, max_steps_per_epoch=150, seed=seed, label_lead_s=lead_ms / 1e3)
                model = TrainedModel.fit("tcn", train, val, tcfg, norm)
                scored = []
                for s in (truth[4], truth[5], truth[6]):
                    pred = model.predict(s.x)
                    scored.append((pose_lag_ms(pred[64:], s.y[64:], 100), float(np.abs(pred[64:] - s.y[64:]).mean())))
                test = np.mean(scored[1:], axis=0)
                runs.append((test[0], test[1], scored[0][0]))
            return tuple(float(v) for v in np.median(runs, axis=0))

        lag0, err0, val_lag0 = trained(0.0)
        what = "TCN at 100 Hz, median of 2 seeds, true angles of 2 held-out sessions"
        report("pose_lag_ms_no_lead", lag0, f"ms ({what}, no label lead)")
        report("pose_lag_mae_deg_no_lead", err0, f"deg ({what}, no label lead)")
        lead = float(max(0.0, round(val_lag0 / 10) * 10))
        lag, err, _ = trained(lead)
        report("pose_lag_lead_ms", lead, "ms (label lead: the first model's lag on the validation session)")
        report("pose_lag_ms", lag, f"ms ({what}, label lead {lead:.0f} ms)")
        report("pose_lag_mae_deg", err, f"deg ({what}, label lead {lead:.0f} ms)")


def bench_latency() -> None:
    import socket

    import telefmg
    from telefmg.inference import check_against_device, default_model_path, make_runner
    from teleop.pipeline import Pipeline
    from teleop.retarget import load_hand
    from teleop.safety import SafetyConfig
    from teleop.sinks import make_sink

    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.setblocking(False)
    runner = make_runner(default_model_path())
    hand = load_hand("allegro")
    sink = make_sink(f"udp://127.0.0.1:{rx.getsockname()[1]}", hand)
    p, port = _sim_process()
    try:
        with telefmg.open(port, low_latency=True) as band:
            check_against_device(runner.meta, band.info, runner.meta["sample_rate_hz"])
            band.start(int(runner.meta["sample_rate_hz"]))
            band.capture_baseline(40, 400)
            log = Pipeline(band, runner, hand, sink, SafetyConfig()).run(30.0)  # 1,200 frames: a p99 of 12
    finally:
        p.terminate()
        p.wait()
    rx.close()
    st = log.latency_stats()
    report(
        "e2e_latency_p99_ms",
        st["p99_ms"],
        f"ms (frame bytes read -> UDP command sent, 40 Hz; p50 {st['p50_ms']:.3f} ms, {st['n']} frames)",
    )


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def _wait_http(port: int, timeout: float = 10.0) -> None:
    import socket

    deadline = time.monotonic() + timeout
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.05)


def _view_cpu(extra: list[str]) -> tuple[float, int, dict]:
    """`telefmg view` on a 1 kHz band (the emulator in its own process) with a page's WebSocket
    watching for 10 s: the view process's CPU (% of one core), the updates seen and the last state."""
    import asyncio
    import socket

    import aiohttp

    p, port = _sim_process()
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        http = s.getsockname()[1]
    view = subprocess.Popen(
        [
            str(Path(sys.executable).with_name("telefmg")),
            "view",
            "--port",
            port,
            "--no-model",
            "--rate",
            "1000",
            "--http-port",
            str(http),
            "--out",
            tempfile.mkdtemp(prefix="telefmg-bench-view-"),
            *extra,
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    token = view.stdout.readline().split("?token=")[1].split()[0]  # the URL the view prints
    _wait_http(http)

    async def watch(seconds: float) -> tuple[int, dict]:
        async with (
            aiohttp.ClientSession() as session,
            session.ws_connect(f"http://127.0.0.1:{http}/ws?token={token}") as ws,
        ):
            n, last, t_end = 0, {}, time.monotonic() + seconds
            while time.monotonic() < t_end:
                msg = await ws.receive(timeout=2)
                last = json.loads(msg.data).get("state", last)
                n += 1
            return n, last

    try:
        asyncio.run(watch(2.0))  # warm up
        c0, t0 = _cpu_seconds(view.pid), time.perf_counter()
        updates, state = asyncio.run(watch(10.0))
        cpu = (_cpu_seconds(view.pid) - c0) / (time.perf_counter() - t0) * 100
    finally:
        view.terminate()
        view.wait()
        p.terminate()
        p.wait()
    return cpu, updates, state


def bench_view() -> None:
    """The view's own work at 1 kHz, every panel's data on (the hand posed, the link's history, the
    plots' strip), and again with --sim-hand (teleop's MuJoCo hand stepped in the view)."""
    cpu, updates, state = _view_cpu([])
    link = state["link"]
    loss = link["frames_lost"] + link["device_dropped"]
    report(
        "view_1khz_cpu_percent",
        cpu,
        f"% of one core (the view process, a page watching {updates} updates, {link['rate_measured']:.0f} frames/s)",
    )
    report("view_frame_loss", loss, f"frames lost or dropped of {link['frames']}")
    cpu, updates, state = _view_cpu(["--sim-hand"])
    report("view_1khz_sim_hand_cpu_percent", cpu, "% of one core, with --sim-hand (MuJoCo hand in the view)")


def bench_view_page() -> None:
    from view_page import page_fps

    drawn, flat_out = page_fps()
    report("view_page_fps", drawn, "frames/s the 3-D hand drew in headless Chromium (glove, --sim-hand, 40 Hz)")
    report("view_page_max_fps", flat_out, "frames/s drawing every animation frame (what the page can draw)")


def _ros_latency(sink, rate_hz: float, seconds: float) -> None:
    """Commands made as frames arrive at rate_hz (retarget, safety, send), each stamped with its frame's
    arrival (teleop stamps the command's own time, a few tenths of a ms later), for a listener to time."""
    from teleop.retarget import load_hand, retarget
    from teleop.safety import SafetyFilter

    hand = load_hand("allegro")
    safety, rng = SafetyFilter(hand), np.random.default_rng(0)
    t_next = time.perf_counter()
    for _ in range(int(rate_hz * seconds)):
        t_next += 1.0 / rate_hz
        while time.perf_counter() < t_next:
            time.sleep(max(0.0, min(t_next - time.perf_counter(), 0.002)))
        arrival = time.time()  # the frame's arrival at the host
        q = safety.update(time.monotonic(), retarget(rng.uniform(0, 60, 10), hand))
        sink.send(q, stamp=arrival)


def _listener_rows(proc) -> list[dict]:
    out = proc.stdout.read()
    proc.wait(timeout=30)
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def bench_ros() -> None:
    """ros1_publish_p99_ms and ros2_publish_p99_ms: from a frame's arrival at the host to a subscriber's
    callback in another process (Debian's rospy; a Cyclone DDS reader), at 40 Hz and 200 Hz."""
    import shutil
    import socket

    from teleop.retarget import load_hand
    from teleop.sinks.ros1_sink import Ros1Sink
    from teleop.sinks.ros2_sink import Ros2Sink

    hand = load_hand("allegro")
    for rate in (40, 200):
        topic = f"bench{rate}/joint_cmd"
        listener = subprocess.Popen(
            [sys.executable, str(REPO / "bench" / "ros2_listener.py"), topic],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert listener.stdout is not None and listener.stdin is not None
        assert listener.stdout.readline().strip() == "ready"
        sink = Ros2Sink(f"ros2://{topic}", hand)
        time.sleep(1.0)  # discovery
        _ros_latency(sink, rate, 8.0)
        time.sleep(0.5)
        listener.stdin.close()
        lat = [1e3 * (r["recv"] - r["stamp"]) for r in _listener_rows(listener)]
        sink.close()
        report(f"ros2_publish_p99_ms_{rate}hz", float(np.percentile(lat, 99)), f"ms ({len(lat)} samples)")
    if shutil.which("rosmaster") is None:
        print("ros1: skipped (no rosmaster: make ros)")
        return
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    master = subprocess.Popen(
        ["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1")
    time.sleep(2.0)
    try:
        for rate in (40, 200):
            topic = f"/bench{rate}/joint_cmd"
            with tempfile.TemporaryFile("w+") as out:
                listener = subprocess.Popen(
                    ["/usr/bin/python3", str(REPO / "tests" / "teleop" / "ros1_listener.py"), topic],
                    stdout=out,
                    text=True,
                    env=env,
                )
                time.sleep(2.0)
                sink = Ros1Sink(f"ros1://127.0.0.1:{port}{topic}", hand)
                time.sleep(1.0)  # the subscriber connects to the new publisher
                _ros_latency(sink, rate, 8.0)
                time.sleep(0.5)
                sink.close()
                listener.terminate()
                listener.wait(timeout=10)
                out.seek(0)
                rows = [json.loads(line) for line in out.read().splitlines() if line.startswith("{")]
            lat = [1e3 * (r["recv"] - r["stamp"]) for r in rows]
            report(f"ros1_publish_p99_ms_{rate}hz", float(np.percentile(lat, 99)), f"ms ({len(lat)} samples)")
    finally:
        master.terminate()
        master.wait(timeout=10)
    for kind in ("ros1", "ros2"):
        worst = max(RESULTS[f"{kind}_publish_p99_ms_{r}hz"] for r in (40, 200))
        report(f"{kind}_publish_p99_ms", worst, "ms (the worse of 40 and 200 Hz)")


def bench_replay() -> None:
    """`telefmg sim --replay` of a 40 Hz session, streamed at 40 Hz in real time: the emulator process's
    CPU (user + system over wall time, % of one core)."""
    from hil_sim.dataset import generate_dataset

    with tempfile.TemporaryDirectory() as tmp:
        rec = generate_dataset(tmp, "train", 1, 1.0, force=True)
        for name, extra in (("replay_cpu_percent", ["--replay", str(rec), "--loop"]), ("sim_40hz_cpu_percent", [])):
            cpu, n = _sim_cpu_at_40hz(extra)
            report(
                name, cpu, f"% of one core (the emulator {'replaying' if extra else 'with its forearm'}; {n} frames)"
            )


def _sim_cpu_at_40hz(extra: list[str]) -> tuple[float, int]:
    """`telefmg sim --no-glove EXTRA` streamed at 40 Hz for 10 s: its process's CPU and the frames read."""
    import telefmg

    p, port = _sim_process(*extra)
    try:
        with telefmg.open(port) as band:
            band.start(40)
            band.read(40, timeout=5)
            c0, t0 = _cpu_seconds(p.pid), time.perf_counter()
            n = 0
            while time.perf_counter() - t0 < 10.0:
                n += len(band.read(40, timeout=2))
            cpu = (_cpu_seconds(p.pid) - c0) / (time.perf_counter() - t0) * 100
    finally:
        p.terminate()
        p.wait()
    return cpu, n


def bench_selftest() -> None:
    """`telefmg selftest --press` on 200 emulated bands with 1-3 random faults and 100 healthy ones."""
    from bench.selftest_bands import measure

    units = {"selftest_false_alarms": "bands", "selftest_wrong_findings": "findings"}
    for name, value in measure(200, 100).items():
        report(name, value, "s" if "seconds" in name else units.get(name, "%"))


def main() -> int:
    only = set(sys.argv[1:])
    benches = [
        bench_core_instructions,
        bench_ondevice,
        bench_ondevice_demo,
        bench_sim,
        bench_paper_dataset,
        bench_decode,
        bench_stream_cpu,
        bench_view,
        bench_view_page,
        bench_inference,
        bench_training,
        bench_pose_lag,
        bench_latency,
        bench_ros,
        bench_selftest,
        bench_replay,
    ]
    for b in benches:
        if only and b.__name__.replace("bench_", "") not in only:
            continue
        b()
    out = REPO / "bench" / "results.json"
    # the figures this run measured replace theirs; the rest stay (make ladder, new-users, studies write them)
    old = json.loads(out.read_text()) if out.exists() else {}
    out.write_text(json.dumps({**old, **RESULTS}, indent=1) + "\n")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
