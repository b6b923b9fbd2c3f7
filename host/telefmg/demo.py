"""`telefmg demo`: emulated band -> baseline -> shipped streaming TCN -> Allegro hand in MuJoCo,
through scripted gestures and grasps; writes a GIF, a PNG strip and a summary."""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from .inference import check_against_device, default_model_path, make_runner
from .retarget import load_hand, retarget
from .safety import SafetyConfig

__all__ = ["run_demo", "score_tasks"]

POSE_TOLERANCE_RAD = 0.3


def score_tasks(segments, t_cmd: np.ndarray, q_robot: np.ndarray, hand, truth_fn) -> list[dict]:
    """Per task segment: success if, for at least 1 s of the hold, the robot's joints are within
    POSE_TOLERANCE_RAD (mean absolute) of the task pose retargeted onto the same hand."""
    rows = []
    for start, end, name in segments:
        if name in ("relax",):
            continue
        hold = (t_cmd >= start + 1.2) & (t_cmd <= end - 0.9)
        if hold.sum() < 3:
            continue
        goal = retarget(truth_fn(np.array([(start + end) / 2]))[0], hand)
        err = np.abs(q_robot[hold] - goal).mean(1)
        dt = np.median(np.diff(t_cmd[hold])) if hold.sum() > 1 else 0
        ok_s = float((err < POSE_TOLERANCE_RAD).sum() * dt)
        rows.append({"task": name, "success": ok_s >= 1.0, "best_pose_error_rad": float(err.min()),
                     "seconds_within_tolerance": ok_s})
    return rows


def run_demo(out_dir: str = "telefmg-demo", hand: str = "allegro", seed: int = 3, user: str = "train",
             model: str | None = None) -> dict:
    from .device import open as open_device
    from .sinks.mujoco_sink import MujocoSink
    from .teleop import Pipeline
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.time()
    runner = make_runner(model or default_model_path())
    rate = int(runner.meta["sample_rate_hz"])
    hand_cfg = load_hand(hand)
    sink = MujocoSink(hand_cfg)
    url = f"sim://?scenario=tasks&minutes=1.0&seed={seed}&user={user}"
    print(f"demo: starting the emulated band ({url})", file=sys.stderr)
    with open_device(url, low_latency=True) as band:
        check_against_device(runner.meta, band.info, rate)
        band.start(rate)
        print("demo: capturing the relaxed-arm baseline", file=sys.stderr)
        band.capture_baseline(60, 150)
        scenario = band.simulator.scenario
        t0_dev = band.simulator.devices["band"].t_s
        duration = scenario.duration_s - t0_dev
        print(f"demo: streaming {duration:.0f} s of gestures and grasps through the model to the {hand} hand",
              file=sys.stderr)
        pipe = Pipeline(band, runner, hand_cfg, sink, SafetyConfig())
        robot_q, robot_t = [], []

        def on_frame(part, i, angles):
            robot_q.append(sink.joint_positions())
            robot_t.append(part.t_device_us[i] / 1e6)
        log = pipe.run(duration, on_frame=on_frame)
        stats = band.stats.as_dict()
    t_dev = np.array(log.t_device_us) / 1e6
    pred = np.array(log.angles)
    truth = scenario.sample(t_dev).angles
    warm = 64
    err = float(np.abs(pred[warm:] - truth[warm:]).mean())
    tasks = score_tasks([s for s in scenario.segments if s[0] >= t0_dev], np.array(robot_t), np.array(robot_q),
                        hand_cfg, lambda t: scenario.sample(t).angles)
    _angles_png(t_dev, pred, truth, out / "angles.png")
    try:
        gif = sink.write_gif(str(out / "demo.gif"))
        strip = _strip(sink, scenario, out / "strip.png", t0_dev, robot_t, robot_q)
    except Exception as e:  # no offscreen OpenGL here: the run and its numbers still stand
        gif = strip = (f"not rendered ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}); "
                       "install libosmesa6 (MUJOCO_GL=osmesa) or use MUJOCO_GL=egl")
        print(f"demo: {gif}", file=sys.stderr)
    summary = {"angle_error_deg": err, "latency": log.latency_stats(),
               "task_success": f"{sum(r['success'] for r in tasks)}/{len(tasks)}", "tasks": tasks,
               "frames": len(pred), "host_stats": {k: stats[k] for k in ("frames", "crc_errors", "frames_lost")},
               "files": {"gif": gif, "strip": str(strip), "angles": str(out / "angles.png"),
                         "summary": str(out / "summary.json")},
               "seconds": time.time() - t_start}
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    (out / "summary.md").write_text(_markdown(summary))
    return summary


def _strip(sink, scenario, path: Path, t0_dev: float, robot_t, robot_q) -> Path:
    from PIL import Image, ImageDraw
    t = np.array(robot_t)
    tiles = []
    full_q = sink.frames_q
    # one tile per task: the recorded state closest to the middle of its hold
    sim_times = np.array(sink.frames_t) - sink.frames_t[0] if sink.frames_t else np.zeros(0)
    for start, end, name in scenario.segments:
        if name == "relax" or start < t0_dev or len(sim_times) == 0:
            continue
        target = (start + end) / 2 - 0.3 - t0_dev
        k = int(np.argmin(np.abs(sim_times - (target - (t[0] - t0_dev if len(t) else 0)))))
        img = Image.fromarray(sink.render([full_q[k]], 200, 160)[0])
        ImageDraw.Draw(img).text((6, 4), name.replace("_", " "), fill=(255, 255, 255))
        tiles.append(img)
    if not tiles:
        tiles = [Image.new("RGB", (200, 160))]
    cols = min(len(tiles), 5)
    rows = (len(tiles) + cols - 1) // cols
    sheet = Image.new("RGB", (200 * cols, 160 * rows))
    for i, tile in enumerate(tiles):
        sheet.paste(tile, (200 * (i % cols), 160 * (i // cols)))
    sheet.save(path)
    return path


def _angles_png(t, pred, truth, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from .joints import JOINT_NAMES
    fig, axes = plt.subplots(5, 2, figsize=(10, 8), sharex=True)
    for j in range(10):
        ax = axes[j % 5, j // 5]
        ax.plot(t, truth[:, j], color="0.5", lw=1, label="virtual hand")
        ax.plot(t, pred[:, j], color="tab:red", lw=1, label="TCN (streaming ONNX)")
        ax.set_ylabel(JOINT_NAMES[j], fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("device time (s)")
    axes[-1, 1].set_xlabel("device time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _markdown(s: dict) -> str:
    lines = ["# TeleFMG demo", "", f"- mean angle error: {s['angle_error_deg']:.2f} deg over {s['frames']} frames",
             f"- latency (frame bytes read -> hand command sent): p50 {s['latency'].get('p50_ms', 0):.2f} ms, "
             f"p99 {s['latency'].get('p99_ms', 0):.2f} ms", f"- task success (pose within tolerance): {s['task_success']}",
             "", "| task | success | best pose error (rad) |", "|---|---|---|"]
    lines += [f"| {r['task']} | {'yes' if r['success'] else 'no'} | {r['best_pose_error_rad']:.2f} |" for r in s["tasks"]]
    return "\n".join(lines) + "\n"
