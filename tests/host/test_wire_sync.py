"""firmware/core/wire.hpp is the one source of the wire constants: every enum member, flag and
constant there has its twin in telefmg.protocol.wire with the same value, and nothing more."""

import re
from enum import Enum
from pathlib import Path

from telefmg.protocol import framing, wire

HPP = (Path(__file__).resolve().parents[2] / "firmware/core/wire.hpp").read_text()


def snake(camel: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", camel).upper()


def cpp_enums() -> dict[str, dict[str, int]]:
    out = {}
    for m in re.finditer(r"enum class (\w+) : \w+ \{(.*?)\};", HPP, re.S):
        members = re.findall(r"k(\w+) = (0x[0-9A-Fa-f]+|\d+)", m.group(2))
        out[m.group(1)] = {snake(name): int(v, 0) for name, v in members}
    flags = HPP[HPP.index("namespace flags") : HPP.index("}  // namespace flags")]
    out["Flag"] = {snake(n): 1 << int(b) for n, b in re.findall(r"k(\w+) = 1u << (\d+);", flags)}
    output = HPP[HPP.index("namespace output") : HPP.index("}  // namespace output")]
    out["Output"] = {snake(n): 1 << int(b) for n, b in re.findall(r"k(\w+) = 1u << (\d+);", output)}
    return out


def cpp_constants() -> dict[str, int]:
    top = re.sub(r"namespace (flags|output) \{.*?\}  // namespace (flags|output)", "", HPP, flags=re.S)
    return {snake(n): int(v, 0) for n, v in re.findall(r"constexpr \w+ k(\w+) = (0x[0-9A-Fa-f]+|\d+);", top)}


def test_every_enum_matches_both_ways():
    enums = cpp_enums()
    assert {"MsgType", "NakCode", "DeviceKind", "LinkKind", "LogLevel", "Flag", "Output"} <= set(enums)
    for name, members in enums.items():
        py = getattr(wire, name)
        assert {m.name: m.value for m in py} == members, name
    py_enums = {
        n
        for n, v in vars(wire).items()
        if isinstance(v, type) and issubclass(v, Enum) and v.__module__ == wire.__name__
    }
    assert py_enums == set(enums)


def test_every_constant_matches_both_ways():
    consts = cpp_constants()
    assert len(consts) >= 6
    py = {n: v for n, v in vars(wire).items() if n.isupper() and isinstance(v, int) and not isinstance(v, Enum)}
    assert py == consts
    assert framing.MAX_ENCODED == consts["MAX_PAYLOAD"] + consts["MAX_PAYLOAD"] // 254 + 1  # kMaxEncoded's formula
    assert "kMaxEncoded = kMaxPayload + kMaxPayload / 254 + 1;" in HPP


def test_the_check_sees_a_drifted_value():
    drifted = HPP.replace("kBaselineMoved = 5", "kBaselineMoved = 6")
    members = re.findall(r"k(\w+) = (0x[0-9A-Fa-f]+|\d+)", drifted[drifted.index("enum class NakCode") :])
    assert {snake(n): int(v, 0) for n, v in members}["BASELINE_MOVED"] != wire.NakCode.BASELINE_MOVED
