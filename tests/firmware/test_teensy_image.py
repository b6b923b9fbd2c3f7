"""The real Teensy 4.1 images that `make teensy` links against the Teensy core: where they load,
the boot headers the core's linker script places, the port's entry points, and the facts of the
core that the port and the emulator rely on (read from the core's own sources)."""

import os
import re
import struct
import subprocess
from pathlib import Path

import pytest
from intelhex import IntelHex

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / "build" / "teensy41"
CORE = Path(os.environ.get("TEENSY_CORE", REPO / "firmware" / "third_party" / "teensy4"))
FLASH_START, FLASH_END = 0x60000000, 0x607C0000  # the Teensy 4.1's 7936 KB of program flash

pytestmark = pytest.mark.skipif(not (BUILD / "band.hex").exists(), reason="run `make teensy` first")


def image(name: str) -> IntelHex:
    return IntelHex(str(BUILD / f"{name}.hex"))


def symbols(name: str) -> dict[str, int]:
    out = subprocess.run(
        ["arm-none-eabi-nm", "-C", str(BUILD / f"{name}.elf")], capture_output=True, text=True, check=True
    ).stdout
    return {m.group(3): int(m.group(1), 16) for m in re.finditer(r"^([0-9a-f]+) (\w) (.+)$", out, re.M)}


@pytest.mark.parametrize("name", ["band", "glove"])
def test_everything_loads_into_the_teensy_41_flash(name):
    hexfile = image(name)
    segments = hexfile.segments()
    assert segments and all(FLASH_START <= a and b <= FLASH_END for a, b in segments)
    assert hexfile.minaddr() == FLASH_START


@pytest.mark.parametrize("name", ["band", "glove"])
def test_the_boot_headers_the_linker_script_places_are_there(name):
    h = image(name)

    def word(addr: int) -> int:
        return struct.unpack("<I", bytes(h.tobinarray(start=addr, size=4)))[0]

    assert word(FLASH_START) == 0x42464346  # FlexSPI NOR config block, tag "FCFB"
    ivt = FLASH_START + 0x1000
    assert word(ivt) == 0x432000D1  # image vector table header (tag 0xD1, length 0x20, version 0x43)
    sym = symbols(name)
    assert word(ivt + 4) & ~1 == sym["ResetHandler"]  # the program entry (bit 0 set: Thumb code)
    boot_data = word(ivt + 16)
    assert word(ivt + 20) == ivt and word(boot_data) == FLASH_START  # IVT self pointer; boot data: image start
    length = word(boot_data + 4)
    assert 0 < length <= FLASH_END - FLASH_START and h.maxaddr() < FLASH_START + length


def test_the_port_is_linked_in_with_its_board():
    band, glove = symbols("band"), symbols("glove")
    for sym in (band, glove):
        for name in (
            "setup",
            "loop",
            "tf::Device::on_rx(unsigned char const*, unsigned int)",
            "tf::teensy::TeensyHal::link_write(unsigned char const*, unsigned int)",
            "tf::teensy::TeensyHal::storage_write(unsigned char const*, unsigned int)",
        ):
            assert name in sym, name
    assert "tf::band_board()" in band and "tf::glove_board()" in glove


def _core(path: str) -> str:
    return (CORE / path).read_text(errors="replace")


def test_what_the_port_relies_on_is_what_the_core_defines():
    pins = (REPO / "firmware/ports/teensy41/pins.hpp").read_text()
    core_tx = int(re.search(r"constexpr size_t kSerial1CoreTxBytes = (\d+);", pins).group(1))
    extra_tx = int(re.search(r"constexpr size_t kSerial1ExtraTxBytes = (\d+);", pins).group(1))
    # Serial1's own transmit buffer, and availableForWrite() = total - 1 - used
    assert int(re.search(r"#define SERIAL1_TX_BUFFER_SIZE\s+(\d+)", _core("HardwareSerial1.cpp")).group(1)) == core_tx
    serial = _core("HardwareSerial.cpp")
    assert "return tx_buffer_total_size_ - 1 - head + tail;" in serial
    assert "tx_buffer_total_size_ = tx_buffer_size_ + length;" in serial  # addMemoryForWrite adds to it
    # USB: free space counted in whole 2048-byte buffers other than the one being filled
    usb = _core("usb_serial.c")
    assert re.search(r"#define TX_NUM\s+4", usb) and re.search(r"#define TX_SIZE\s+2048", usb)
    assert "if (i == tx_head) continue;" in usb
    assert "virtual int availableForWrite() { return usb_serial_write_buffer_free(); }" in _core("usb_serial.h")
    assert "void eeprom_read_block(void *buf, const void *addr, uint32_t len);" in _core("avr_functions.h")
    # the emulator's Bluetooth link offers the same space as the real Serial1 with the added memory
    from hil_sim.devices import BT_TX_SPACE

    assert BT_TX_SPACE == core_tx + extra_tx - 1


MODEL_BUILD = REPO / "build" / "teensy41-model"
SHIPPED_BLOB = REPO / "host" / "src" / "telefmg" / "assets" / "tcn_demo.fmgm"


@pytest.mark.skipif(not (MODEL_BUILD / "band.hex").exists(), reason="run `make teensy-model` first")
def test_a_model_compiled_in_sits_in_flash_byte_for_byte_beside_the_call_that_binds_it_at_boot():
    from telefmg.protocol.model_blob import parse_blob

    blob = SHIPPED_BLOB.read_bytes()
    shape, _ = parse_blob(blob)  # what the band checks at boot: CRC, shapes
    assert shape.weight_type == "int8"
    out = subprocess.run(
        ["arm-none-eabi-nm", "-C", str(MODEL_BUILD / "band.elf")], capture_output=True, text=True, check=True
    ).stdout
    sym = {m.group(3): int(m.group(1), 16) for m in re.finditer(r"^([0-9a-f]+) (\w) (.+)$", out, re.M)}
    start, end = sym["telefmg_builtin_model"], sym["telefmg_builtin_model_end"]
    # in flash (read in place, never copied into RAM), aligned for the core's in-place floats
    assert FLASH_START <= start < end <= FLASH_END and start % 8 == 0 and end - start == len(blob)
    assert bytes(IntelHex(str(MODEL_BUILD / "band.hex")).tobinarray(start=start, size=len(blob))) == blob
    assert "tf::ModelSlot::use_builtin(unsigned char const*, unsigned int, tf::BoardConfig const&)" in sym
    assert "telefmg_builtin_model" not in symbols("band")  # make teensy without MODEL= carries none


def test_the_shipped_blob_is_the_shipped_step_model_exported():
    """make model writes tcn_demo.fmgm beside the ONNX: the two never drift apart."""
    from importlib import resources

    from model_export.device_blob import blob_from_step_onnx

    assert SHIPPED_BLOB.read_bytes() == blob_from_step_onnx(
        resources.files("telefmg") / "assets" / "tcn_demo.step.onnx"
    )
