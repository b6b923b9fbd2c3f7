"""`telefmg demo`: emulated band -> baseline -> shipped streaming TCN -> Allegro hand in MuJoCo,
through one attempt at each of the paper's five gestures and five grasps; each attempt is then scored
as in Table III (grasps: the object held against gravity for 2 s); writes a GIF, a PNG strip and a
summary. With on_device the band runs the model itself (the shipped blob in its flash, as
`make teensy MODEL=` builds it) and the host only retargets its ANGLES: no onnxruntime."""

from __future__ import annotations

import json
import sys
import time
from importlib import resources
from pathlib import Path

import numpy as np

from hil_sim.scenarios import ATTEMPT, attempts_round_s
from hil_sim.simulator import SimConfig, Simulator
from telefmg.driver import open_band
from telefmg.errors import TeleFMGError
from telefmg.hand.poses import GRASPS
from telefmg.inference import check_against_device, default_model_path, make_runner
from telefmg.progress import Progress

from .retarget import load_hand
from .safety import SafetyConfig

__all__ = ["run_demo"]


def run_demo(
    out_dir: str = "telefmg-demo",
    hand: str = "allegro",
    seed: int = 3,
    user: str = "train",
    model: str | None = None,
    on_device: bool = False,
) -> dict:
    from .pipeline import Pipeline
    from .sinks.mujoco_sink import MujocoSink
    from .taskeval import score_attempts

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.time()
    if on_device:
        blob = Path(model) if model else resources.files("telefmg") / "assets" / "tcn_demo.fmgm"
        runner, sim_model = None, str(blob)
    else:
        runner, sim_model = make_runner(model or default_model_path()), ""
        rate = int(runner.meta["sample_rate_hz"])
    hand_cfg = load_hand(hand)
    sink = MujocoSink(hand_cfg)
    minutes = (8.0 + attempts_round_s() + 1.0) / 60.0  # relax, then one attempt at each of the ten tasks
    # The demo holds the emulator itself: the virtual user's motion is the truth the model is scored on.
    print(f"demo: starting the emulated band (user {user}, seed {seed})", file=sys.stderr)
    with (
        Simulator(
            SimConfig(user=user, seed=seed, scenario="attempts", minutes=minutes, glove=False, model=sim_model)
        ) as sim,
        open_band(sim.port("band"), low_latency=True) as band,
    ):
        if runner is None:
            rate = band.start_angles(None)  # ANGLES only, at the model's own rate
        else:
            check_against_device(runner.meta, band.info, rate)
            band.start(rate)
        print("demo: capturing the relaxed-arm baseline", file=sys.stderr)
        band.capture_baseline()  # the shared relaxed-arm defaults (telefmg.driver.info)
        scenario = sim.scenario
        t0_dev = sim.devices["band"].t_s
        duration = scenario.duration_s - t0_dev
        print(
            f"demo: streaming {duration:.0f} s of gestures and grasps through the model to the {hand} hand",
            file=sys.stderr,
        )
        pipe = Pipeline(band, runner, hand_cfg, sink, SafetyConfig())
        with Progress(duration, "demo: streaming") as bar:
            progress = lambda part, i, _: bar.update_to(part.t_device_us[i] / 1e6 - t0_dev)  # noqa: E731
            if runner is None:
                band.drop_waiting_angles()
                band.stream_angles(pipe.on_device_frame(progress), lambda: pipe.emit(None, -1), duration)
            else:
                pipe.run(duration, on_frame=progress)
        log = pipe.log
        stats = band.stats.as_dict()
        if runner is None:  # the host saw ANGLES only: their sequence gaps are the frames lost
            stats["frames"], stats["frames_lost"] = band.angle_stream.frames, band.angle_stream.lost
    t_dev = np.array(log.t_device_us) / 1e6
    pred = np.array(log.angles)
    truth = scenario.sample(t_dev).angles
    warm = 64
    err = float(np.abs(pred[warm:] - truth[warm:]).mean())
    print("demo: scoring each attempt (grasps: object held against gravity for 2 s)", file=sys.stderr)
    from .taskworld import task_worlds

    worlds = task_worlds(hand_cfg)
    record: dict = {}
    results = score_attempts(
        t_dev,
        pred,
        truth,
        [s for s in scenario.segments if s[0] >= t0_dev],
        hand_cfg,
        worlds,
        ATTEMPT,
        record,
        preshaped=set(GRASPS) - set(worlds),
    )
    tasks: list[dict] = [
        {"task": name, "success": ok[0], "scored_by": "physics" if name in worlds else "pose"}
        for name, ok in results.items()
    ]
    _angles_png(t_dev, pred, truth, out / "angles.png", summary_label(on_device))
    try:
        gif, strip = _pictures(worlds, record, {r["task"]: r["success"] for r in tasks}, out)
    except TeleFMGError as e:  # no offscreen OpenGL here: the run and its numbers still stand
        gif = strip = f"not rendered: {e.message}"
        print(f"demo: {gif}", file=sys.stderr)
    except Exception as e:  # an OpenGL library that is there but does not work
        gif = strip = f"not rendered ({type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''})"
        print(f"demo: {gif}; try MUJOCO_GL=egl or MUJOCO_GL=osmesa with libosmesa6", file=sys.stderr)
    summary = {
        "model": _which_model(model, on_device),
        "output": "the continuous predicted angles, no pose snapper: on Table III's validation seeds the "
        "snapper holds fewer tasks (docs/RESULTS.md, where the tasks are lost)",
        "angle_error_deg": err,
        "latency": log.latency_stats(),
        "task_success": f"{sum(r['success'] for r in tasks)}/{len(tasks)}",
        "tasks": tasks,
        "frames": len(pred),
        "host_stats": {k: stats[k] for k in ("frames", "crc_errors", "frames_lost")},
        "files": {
            "gif": gif,
            "strip": str(strip),
            "angles": str(out / "angles.png"),
            "summary": str(out / "summary.json"),
        },
        "seconds": time.time() - t_start,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    (out / "summary.md").write_text(_markdown(summary))
    return summary


def _outcome(success: bool, physics: bool) -> tuple[str, tuple]:
    if physics:
        return ("held", (90, 230, 110)) if success else ("dropped", (255, 90, 80))
    return ("pose matched", (90, 230, 110)) if success else ("pose missed", (255, 90, 80))


def _pictures(worlds: dict, record: dict, success: dict, out: Path, size=(240, 200)) -> tuple[str, str]:
    """A GIF of every attempt and a strip with one tile per task (grasps once lifted, gestures held),
    rendered in the worlds that scored them, so the objects are in the picture; each tile says how
    the attempt was scored (held or dropped; pose matched or missed)."""
    from PIL import Image, ImageDraw

    frames, tiles = [], []
    for name, attempts in record.items():
        states = attempts[0]
        world = worlds.get(name, worlds[None])
        images = [Image.fromarray(im) for im in world.render(states[::2], *size)]
        for im in images:
            ImageDraw.Draw(im).text((6, 4), name.replace("_", " "), fill=(255, 255, 255))
        frames += images
        tile = images[int(len(images) * (0.85 if name in worlds else 0.6))].copy()
        label, color = _outcome(bool(success.get(name)), name in worlds)
        draw = ImageDraw.Draw(tile)
        draw.rectangle((0, size[1] - 18, size[0], size[1]), fill=(20, 20, 24))
        draw.text((6, size[1] - 15), label, fill=color)
        tiles.append(tile)
    if not frames:
        raise RuntimeError("nothing was simulated")
    gif = out / "demo.gif"
    frames[0].save(gif, save_all=True, append_images=frames[1:], duration=120, loop=0)
    cols = min(len(tiles), 5)
    rows = (len(tiles) + cols - 1) // cols
    sheet = Image.new("RGB", (size[0] * cols, size[1] * rows))
    for i, tile in enumerate(tiles):
        sheet.paste(tile, (size[0] * (i % cols), size[1] * (i // cols)))
    sheet.save(out / "strip.png")
    return str(gif), str(out / "strip.png")


def summary_label(on_device: bool) -> str:
    return "TCN on the band (ANGLES)" if on_device else "TCN (streaming ONNX)"


def _angles_png(t, pred, truth, path: Path, label: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from telefmg.hand.joints import JOINT_NAMES

    fig, axes = plt.subplots(5, 2, figsize=(10, 8), sharex=True)
    for j in range(10):
        ax = axes[j % 5, j // 5]
        ax.plot(t, truth[:, j], color="0.5", lw=1, label="virtual hand")
        ax.plot(t, pred[:, j], color="tab:red", lw=1, label=label)
        ax.set_ylabel(JOINT_NAMES[j], fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("device time (s)")
    axes[-1, 1].set_xlabel("device time (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _which_model(model: str | None, on_device: bool) -> str:
    """The model the demo ran, where, and why the shipped one (the summary says it)."""
    where = "on the band (its own ANGLES)" if on_device else "on the host (streaming ONNX)"
    if model:
        return f"{Path(model).name}, {where}"
    return (
        f"tcn_demo, the shipped plain TCN, {where}: it holds more tasks than the shipped donning-adapted "
        "tcn_film, whose angles are closer (docs/RESULTS.md, the shipped models on the tasks)"
    )


def _markdown(s: dict) -> str:
    lines = [
        "# TeleFMG demo",
        "",
        f"- model: {s['model']}",
        f"- output: {s['output']}",
        f"- mean angle error: {s['angle_error_deg']:.2f} deg over {s['frames']} frames",
        f"- latency (frame bytes read -> hand command sent): p50 {s['latency'].get('p50_ms', 0):.2f} ms, "
        f"p99 {s['latency'].get('p99_ms', 0):.2f} ms",
        f"- task success: {s['task_success']}",
        "",
        "| task | success | scored by |",
        "|---|---|---|",
    ]
    lines += [
        f"| {r['task'].replace('_', ' ')} | {'yes' if r['success'] else 'no'} | {r['scored_by']} |" for r in s["tasks"]
    ]
    return "\n".join(lines) + "\n"
