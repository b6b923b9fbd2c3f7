"""sim:// is an ordinary pyserial URL owned by the emulator; every option works or is refused."""

import shutil

import pytest
import serial

import telefmg
from hil_sim.qemu import default_image
from hil_sim.urlhandler.protocol_sim import Serial as SimSerial
from telefmg.driver.transport import url_schemes
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import MsgType, decode_frame, encode_frame

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)


def test_the_emulator_registers_sim_through_an_entry_point():
    assert url_schemes()["sim"] == "hil_sim.urlhandler"
    assert "hil_sim.urlhandler" in serial.protocol_handler_packages


def test_serial_for_url_gives_a_port_like_any_other():
    url_schemes()
    port = serial.serial_for_url("sim://?user=user2&seed=4", timeout=1.0)
    try:
        assert isinstance(port, SimSerial) and port.is_open
        port.write(encode_frame(MsgType.PING, {"token": 77}))
        replies = []
        while not any(m.type == MsgType.ACK for m in replies):  # the device may log at boot first
            block = port.read_until(b"\x00")
            assert block.endswith(b"\x00"), "no reply within the port's timeout"
            replies.append(decode_frame(block))
        m = next(m for m in replies if m.type == MsgType.ACK)
        assert m["cmd_type"] == MsgType.PING and m["value"] == 77
        assert all(r.type in (MsgType.ACK, MsgType.LOG) for r in replies)
        assert port.simulator.cfg.user == "user2"
    finally:
        port.close()
    assert port.simulator.stopped  # the last port closed: the emulator is gone


def test_band_and_glove_urls_share_one_virtual_hand():
    url_schemes()
    band = serial.serial_for_url("sim://?seed=11")
    glove = serial.serial_for_url("sim://?seed=11&device=glove")
    other = serial.serial_for_url("sim://?seed=12")
    try:
        assert band.simulator is glove.simulator and band.simulator is not other.simulator
    finally:
        for p in (band, glove, other):
            p.close()


@pytest.mark.parametrize(
    "url, words",
    [
        ("sim://?minutes=-1", "minutes"),
        ("sim://?minutes=nan", "minutes"),
        ("sim://?minutes=inf", "minutes"),
        ("sim://?seed=-3", "seed"),
        ("sim://?seed=1.5", "seed"),
        ("sim://?user=nobody", "user"),
        ("sim://?scenario=dance", "scenario"),
        ("sim://?device=mouse", "device"),
        ("sim://?realtime=maybe", "realtime"),
        ("sim://?firmware=fpga", "firmware"),
        ("sim://?colour=red", "unknown"),
        ("sim://?faults=loss=300", "loss"),
        ("sim://?seed=1&seed=2", "twice"),
        ("sim://?firmware=qemu&device=glove", "qemu"),
        ("sim://?firmware=qemu&faults=loss=1", "qemu"),
        ("sim://?firmware=qemu&realtime=0", "qemu"),
    ],
)
def test_a_bad_option_is_refused_with_what_is_allowed(url, words):
    with pytest.raises(TeleFMGError) as e:
        telefmg.open(url)
    assert e.value.code == ErrorCode.BAD_ARGUMENT and words in str(e.value)


def test_realtime_off_runs_virtual_time_faster_than_the_clock():
    with telefmg.open("sim://?seed=3&realtime=0") as band:  # 600 min of scenario: it runs out after a minute or so
        band.start(1000)
        frames = band.read(4000, timeout=3.8)
    assert len(frames) == 4000  # 4 s of device time in less wall time (3 s on an idle machine; CI is not)


@pytest.mark.qemu
@pytest.mark.skipif(
    shutil.which("qemu-system-arm") is None or not default_image().exists(),
    reason="needs qemu-system-arm and the image from `make qemu-images`",
)
def test_firmware_qemu_runs_the_cortex_m7_image():
    with telefmg.open("sim://?firmware=qemu&seed=2", timeout=3.0) as band:
        assert band.info.link.name == "UART"  # the QEMU port's link, not the native emulator's USB
        band.start(40)
        assert len(band.read(20, timeout=10)) == 20
