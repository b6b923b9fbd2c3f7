"""Glove-free calibration from `telefmg view`, over its WebSocket against the emulator's `prompts`
scenario (the virtual arm follows `telefmg calibrate`'s timeline): the page is told each prompt with
its countdown, the fit runs, and the live model becomes the calibrated one."""

import asyncio
import json

import pytest
from loopback import free_port
from view_process import serve_view, token_of

pytestmark = [pytest.mark.emulator, pytest.mark.slow]


async def _calibrate(port: int, token: str, name: str) -> tuple[list[dict], dict, list[dict]]:
    import aiohttp

    async with aiohttp.ClientSession() as session:
        for _ in range(200):
            try:
                ws = await session.ws_connect(
                    f"http://127.0.0.1:{port}/ws?token={token}", headers={"Origin": f"http://127.0.0.1:{port}"}
                )
                break
            except aiohttp.ClientError:
                await asyncio.sleep(0.05)
        replies = []
        for bad in ("me.onnx", ""):  # refused at once, nothing started
            await ws.send_json({"action": "calibrate", "name": bad})
        await ws.send_json({"action": "calibrate", "name": name})
        seen: list[dict] = []
        while True:
            msg = json.loads((await ws.receive(timeout=120)).data)
            if "reply" in msg:
                replies.append(msg["reply"])
                continue
            c = msg["state"]["calibration"]
            if c["phase"] == "idle":  # a state sent before the command took effect
                continue
            if not seen or (c["phase"], c.get("text")) != (seen[-1]["phase"], seen[-1].get("text")):
                seen.append(c)
            if c["phase"] in ("done", "failed"):
                return seen, msg["state"], replies


def test_the_page_prompts_each_pose_and_then_runs_the_calibrated_model(tmp_path):
    from telefmg.hand.poses import PROMPTS

    port = free_port()
    p, url = serve_view(["--port", "sim://?scenario=prompts&user=pop101&seed=5", "--out", str(tmp_path)], port)
    try:
        token = token_of(url)
        seen, state, replies = asyncio.run(asyncio.wait_for(_calibrate(port, token, "me"), 200))
    finally:
        p.terminate()
        p.wait(timeout=10)
    assert [r["ok"] for r in replies] == [False, False, True] and "name the calibrated model" in replies[0]["error"]
    phases = [c["phase"] for c in seen]
    assert phases[0] == "rest" and phases[-2:] == ["fitting", "done"], seen
    prompts = [c for c in seen if c["phase"] == "prompt"]
    assert [c["index"] for c in prompts] == list(range(1, len(PROMPTS) + 1))
    assert all(0 < c["left_s"] <= 5.0 for c in prompts) and prompts[1]["text"].startswith("[2/10] FIST")
    step = tmp_path / "me.step.onnx"
    assert state["calibration"]["model"] == str(step) and step.exists() and (tmp_path / "me.pt").exists()
    assert len(list(tmp_path.glob("me.prompts-*.h5"))) == 1  # the prompts as recorded, kept
    assert "fit" in state["calibration"]["text"] and state["angles"] is not None


def test_a_model_calibrate_cannot_take_is_refused_before_the_prompts():
    from types import SimpleNamespace

    from telefmg_view.guided import GuidedCalibration

    from telefmg.inference import make_runner

    runner = make_runner("tcn_film")  # conditioned on the donning: calibrate refuses it
    guided = GuidedCalibration(SimpleNamespace(runner=runner), "tcn_film")
    reply = guided.start("me")
    assert not reply["ok"] and "adapts by film cannot be calibrated" in reply["error"] and guided.thread is None
