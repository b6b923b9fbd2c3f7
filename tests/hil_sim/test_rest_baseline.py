"""The emulator's rest passes the band's own baseline check, for every seed of the train user and of 20
generated users, with the defaults every command captures with; a moving arm is still refused. The
check is the firmware core's (native port), fed by the virtual forearm in virtual time."""

import subprocess

import pytest

from hil_sim.dataset import _HostSide
from hil_sim.simulator import SimConfig, Simulator
from telefmg import TeleFMGError
from telefmg.cli import build_parser
from telefmg.driver.info import RELAXED_FRAMES, RELAXED_MAX_SPREAD
from telefmg.protocol import BAND_CHANNELS, BAND_GRID, MsgType, encode_frame

pytestmark = pytest.mark.emulator
RATE_HZ = 40
USERS = ["train"] + [f"pop{k}" for k in range(20)]
CAPTURE_AT_S = 1.0  # a command captures once the band is open and streaming, about a second in


def capture(user: str, seed: int, at_s: float) -> str | None:
    """None when the band accepts a baseline captured from at_s on, else its refusal."""
    sim = Simulator(SimConfig(user=user, seed=seed, minutes=1, realtime=False, link="memory", glove=False))
    band, host = sim.devices["band"], _HostSide(BAND_CHANNELS, BAND_GRID, 0.0)
    band.endpoint.inbox.append(encode_frame(MsgType.START, {"rate_hz": RATE_HZ, "oversampling": 4}))
    t, sent = 0.0, False
    try:
        while t < at_s + RELAXED_FRAMES / RATE_HZ + 1.0:
            t += 0.25
            if not sent and t >= at_s:
                cmd = {"frames": RELAXED_FRAMES, "max_spread": RELAXED_MAX_SPREAD}
                band.endpoint.inbox.append(encode_frame(MsgType.CAPTURE_BASELINE, cmd))
                sent = True
            sim.step(t)
            try:
                host.feed(bytes(band.endpoint.outbox))
            except TeleFMGError as e:  # the NAK of a refused capture
                return str(e)
            band.endpoint.outbox.clear()
    finally:
        sim.stop()
    return None if host.baselines else "no baseline came back"


@pytest.mark.parametrize("user", USERS)
def test_the_relaxed_start_passes_the_baseline_check_at_every_seed(user):
    refused = {seed: why for seed in range(50) if (why := capture(user, seed, CAPTURE_AT_S))}
    assert refused == {}


def test_a_moving_arm_is_still_refused():
    # 20 s in, the protocol moves one finger at a time
    refused = [capture(user, seed, 20.0) for user in ("train", "pop3") for seed in range(10)]
    assert all(why is not None for why in refused)


def test_every_command_captures_with_the_shared_defaults():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, frames_opt in (
        ("record", "baseline_frames"),
        ("infer", "baseline_frames"),
        ("baseline", "baseline_frames"),
    ):
        p = sub.choices[name]
        assert p.get_default(frames_opt) == RELAXED_FRAMES, name
        assert p.get_default("max_spread") == RELAXED_MAX_SPREAD, name
    for name in ("teleop", "calibrate"):
        assert sub.choices[name].get_default("max_spread") == RELAXED_MAX_SPREAD, name


def test_record_on_the_default_emulator_captures_its_baseline(telefmg_cmd, tmp_path):
    # the command the issue saw refused at seed 0 and with no seed
    for url in ("sim://?seed=0", "sim://"):
        out = tmp_path / f"s{len(url)}.h5"
        r = subprocess.run(
            telefmg_cmd + ["record", "--port", url, "--out", str(out), "--duration", "2"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert r.returncode == 0, r.stderr
        assert out.exists()
