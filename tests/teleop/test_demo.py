"""`telefmg demo` end to end (the README's main job): emulated band, baseline, shipped streaming
model, Allegro hand; every task attempted once and scored; pictures and summary written."""

import json

import pytest

pytest.importorskip("mujoco")

from teleop.demo import run_demo  # noqa: E402 (imported after the importorskip/sys.path line above)

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)


def test_demo_runs_every_task_and_writes_its_pictures(tmp_path):
    from PIL import Image

    s = run_demo(str(tmp_path / "demo"))
    assert [t["task"] for t in s["tasks"]] == [
        "open_hand",
        "close_hand",
        "index_point",
        "thumbs_up",
        "v_sign",
        "ball",
        "bottle",
        "pole",
        "pinch",
        "four_finger_lift",
    ]
    assert {t["scored_by"] for t in s["tasks"][5:]} == {"physics"}
    assert s["model"].startswith("tcn_demo, the shipped plain TCN, on the host")  # it says which model ran
    assert sum(t["success"] for t in s["tasks"]) >= 7, s["tasks"]
    # the emulator is calibrated to the paper's errors (its TCN: 9.76 deg on a real arm); the shipped TCN
    # is at about 12 deg here, and a model that does not fit this emulator (the one trained on the
    # earlier, easier one) at about 21
    assert s["angle_error_deg"] < 15.0 and s["host_stats"]["crc_errors"] == 0 and s["frames"] > 2500
    gif = Image.open(s["files"]["gif"])
    assert gif.n_frames > 50
    assert Image.open(s["files"]["strip"]).size == (5 * 240, 2 * 200)
    assert json.loads((tmp_path / "demo" / "summary.json").read_text())["task_success"] == s["task_success"]
    assert "| pinch |" in (tmp_path / "demo" / "summary.md").read_text()
