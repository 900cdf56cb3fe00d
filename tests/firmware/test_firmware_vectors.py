"""The firmware's portable C (protocol.c, device.c), built for the host, against the vectors.

The same source files go into the AVR image; here they run in a shared library through ctypes:
CRC and golden frames (the C builder makes exactly the device -> host wire bytes, the C receiver
takes every host -> device frame), every broken stream gives the recorded drop or NAK, and every
`device.json` session, replayed millisecond by millisecond, sends exactly the recorded bytes and
leaves exactly the recorded motor states and changes.
"""

from __future__ import annotations

from typing import Any

import pytest

from firmware_protocol import DropReason, NakCode
from firmware_protocol.sim import build_host_library
from firmware_protocol.vectors import load
from tests.conftest import require_tools
from tests.firmware.hostlib import HostFirmware

pytestmark = pytest.mark.firmware

FRAMES = load("frames.json")["frames"]
BROKEN = [c for c in load("broken.json")["cases"] if c["direction"] == "to_device"]
DEVICE = load("device.json")
# enum jp_drop in protocol.h
C_DROPS = {-1: DropReason.BAD_COBS, -2: DropReason.TOO_SHORT, -3: DropReason.TOO_LONG,
           -4: DropReason.BAD_CRC}

@pytest.fixture(scope="module")
def lib() -> HostFirmware:
    require_tools("cc", "make", install="apt-get install gcc make")
    return HostFirmware(build_host_library())


def test_crc_check_value(lib: HostFirmware) -> None:
    assert lib.crc16(b"123456789") == 0x6F91
    # the PROTOCOL.md example: PING seq 0 -> CRC 0xD8AB over 12 00 + seed
    assert lib.frame_crc(b"\x12\x00") == 0xD8AB


@pytest.mark.parametrize("vector", FRAMES, ids=[f["name"] for f in FRAMES])
def test_golden_frame(lib: HostFirmware, vector: dict[str, Any]) -> None:
    wire = bytes.fromhex(vector["wire"])
    frame = bytes.fromhex(vector["frame"])
    payload = bytes.fromhex(vector["payload"])
    assert lib.frame_build(vector["type"], vector["seq"], payload) == wire
    assert lib.frame_crc(frame[:-2]) == int(vector["crc"], 16)
    assert lib.rx_stream(wire) == [frame]
    if vector["direction"] == "to_device":
        assert lib.check_command(frame) == 0


@pytest.mark.parametrize("case", BROKEN, ids=[c["name"] for c in BROKEN])
def test_broken_stream(lib: HostFirmware, case: dict[str, Any]) -> None:
    got: list[dict[str, Any]] = []
    for result in lib.rx_stream(bytes.fromhex(case["wire"])):
        if isinstance(result, int):
            got.append({"drop": C_DROPS[result].value})
            continue
        code = lib.check_command(result)
        if code:
            got.append({"nak": NakCode(code).label, "code": code, "seq": result[1]})
        else:
            got.append({"frame": {"seq": result[1], "type": result[0] & 0x0F}})
    want = [{"frame": {"seq": e["frame"]["seq"], "type": e["frame"]["type"]}} if "frame" in e
            else e for e in case["expect"]]
    assert got == want


def test_host_build_is_the_reference_build(lib: HostFirmware) -> None:
    cfg = DEVICE["config"]
    assert lib.motor_count == cfg["motor_count"]
    assert lib.limits() == [cfg["max_lease_ms"], cfg["link_watchdog_ms"], cfg["max_active"],
                            cfg["max_on_ms"]]


@pytest.mark.parametrize("session", DEVICE["sessions"], ids=[s["name"] for s in DEVICE["sessions"]])
def test_device_session(lib: HostFirmware, session: dict[str, Any]) -> None:
    boot = session["boot"]
    assert lib.boot(boot["t_ms"], boot["reset_cause"]).hex() == boot["tx"]
    for index, step in enumerate(session["steps"]):
        where = f"step {index} at {step['t_ms']} ms ({step['note']})"
        lib.advance(step["t_ms"])
        lib.feed(bytes.fromhex(step["rx"]))
        assert lib.take_tx().hex() == step["tx"], where
        want_motors = list(zip(step["intensity"], step["lease_end_ms"], strict=True))
        assert lib.motors() == want_motors, where
        want = sorted((c["t_ms"], c["motor"], c["intensity"]) for c in step["changes"])
        assert lib.take_changes() == want, where
