"""The firmware's portable C (protocol.c, device.c), built for the host, against the vectors.

The same source files go into the AVR image; here they run in a shared library through ctypes:
CRC and golden frames (the C builder makes exactly the device -> host wire bytes, the C receiver
takes every host -> device frame), every broken stream gives the recorded drop or NAK, and every
`device.json` session, replayed millisecond by millisecond, sends exactly the recorded bytes and
leaves exactly the recorded motor states and changes.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any

import pytest

from firmware_protocol import DropReason, NakCode
from firmware_protocol.sim import build_host_library
from firmware_protocol.vectors import load
from tests.conftest import require_tools

pytestmark = pytest.mark.firmware

FRAMES = [f for f in load("frames.json")["frames"]]
BROKEN = [c for c in load("broken.json")["cases"] if c["direction"] == "to_device"]
DEVICE = load("device.json")
# enum jp_drop in protocol.h
C_DROPS = {-1: DropReason.BAD_COBS, -2: DropReason.TOO_SHORT, -3: DropReason.TOO_LONG,
           -4: DropReason.BAD_CRC}

u8p = ctypes.POINTER(ctypes.c_uint8)


@pytest.fixture(scope="module")
def lib() -> ctypes.CDLL:
    require_tools("cc", "make", install="apt-get install gcc make")
    path: Path = build_host_library()
    c = ctypes.CDLL(str(path))
    c.jp_frame_crc.restype = ctypes.c_uint16
    c.jp_frame_crc.argtypes = [u8p, ctypes.c_size_t]
    c.jp_crc16_update.restype = ctypes.c_uint16
    c.jp_crc16_update.argtypes = [ctypes.c_uint16, u8p, ctypes.c_size_t]
    c.jp_frame_build.restype = ctypes.c_size_t
    c.jp_frame_build.argtypes = [ctypes.c_uint8, ctypes.c_uint8, u8p, ctypes.c_size_t, u8p]
    c.jp_check_command.restype = ctypes.c_uint8
    c.jp_check_command.argtypes = [u8p, ctypes.c_size_t]
    c.jkh_rx_stream.restype = ctypes.c_size_t
    c.jkh_rx_stream.argtypes = [u8p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_int), u8p,
                                ctypes.c_size_t]
    c.jkh_boot.argtypes = [ctypes.c_uint32, ctypes.c_uint8]
    c.jkh_advance.argtypes = [ctypes.c_uint32]
    c.jkh_feed.argtypes = [u8p, ctypes.c_size_t]
    c.jkh_take_tx.restype = ctypes.c_size_t
    c.jkh_take_tx.argtypes = [u8p, ctypes.c_size_t]
    c.jkh_take_changes.restype = ctypes.c_size_t
    c.jkh_take_changes.argtypes = [ctypes.POINTER(ctypes.c_uint32), u8p, u8p, ctypes.c_size_t]
    c.jkh_motor.restype = ctypes.c_int
    c.jkh_motor.argtypes = [ctypes.c_uint8, ctypes.POINTER(ctypes.c_uint32)]
    return c


def buf(data: bytes) -> Any:
    return (ctypes.c_uint8 * max(1, len(data))).from_buffer_copy(data or b"\0")


def rx_stream(lib: ctypes.CDLL, wire: bytes) -> list[int | bytes]:
    """What a fresh C receiver gives for a byte stream: decoded frames or negative drop codes."""
    results = (ctypes.c_int * 16)()
    frames = (ctypes.c_uint8 * (32 * 16))()
    n = lib.jkh_rx_stream(buf(wire), len(wire), results, frames, 16)
    out: list[int | bytes] = []
    for k in range(n):
        r = results[k]
        out.append(bytes(frames[32 * k: 32 * k + r]) if r > 0 else r)
    return out


def test_crc_check_value(lib: ctypes.CDLL) -> None:
    assert lib.jp_crc16_update(0xFFFF, buf(b"123456789"), 9) == 0x6F91
    # the PROTOCOL.md example: PING seq 0 -> CRC 0xD8AB over 12 00 + seed
    assert lib.jp_frame_crc(buf(b"\x12\x00"), 2) == 0xD8AB


@pytest.mark.parametrize("vector", FRAMES, ids=[f["name"] for f in FRAMES])
def test_golden_frame(lib: ctypes.CDLL, vector: dict[str, Any]) -> None:
    wire = bytes.fromhex(vector["wire"])
    frame = bytes.fromhex(vector["frame"])
    payload = bytes.fromhex(vector["payload"])
    out = (ctypes.c_uint8 * 34)()
    n = lib.jp_frame_build(vector["type"], vector["seq"], buf(payload), len(payload), out)
    assert bytes(out[:n]) == wire
    assert lib.jp_frame_crc(buf(frame[:-2]), len(frame) - 2) == int(vector["crc"], 16)
    assert rx_stream(lib, wire) == [frame]
    if vector["direction"] == "to_device":
        assert lib.jp_check_command(buf(frame), len(frame)) == 0


@pytest.mark.parametrize("case", BROKEN, ids=[c["name"] for c in BROKEN])
def test_broken_stream(lib: ctypes.CDLL, case: dict[str, Any]) -> None:
    got: list[dict[str, Any]] = []
    for result in rx_stream(lib, bytes.fromhex(case["wire"])):
        if isinstance(result, int):
            got.append({"drop": C_DROPS[result].value})
            continue
        code = lib.jp_check_command(buf(result), len(result))
        if code:
            got.append({"nak": NakCode(code).label, "code": code, "seq": result[1]})
        else:
            got.append({"frame": {"seq": result[1], "type": result[0] & 0x0F}})
    want = [{"frame": {"seq": e["frame"]["seq"], "type": e["frame"]["type"]}} if "frame" in e
            else e for e in case["expect"]]
    assert got == want


def test_host_build_is_the_reference_build(lib: ctypes.CDLL) -> None:
    cfg = DEVICE["config"]
    assert lib.jkh_motor_count() == cfg["motor_count"]
    limits = (ctypes.c_uint32 * 4)()
    lib.jkh_limits(limits)
    assert list(limits) == [cfg["max_lease_ms"], cfg["link_watchdog_ms"], cfg["max_active"],
                            cfg["max_on_ms"]]


def take_changes(lib: ctypes.CDLL) -> list[tuple[int, int, int]]:
    t = (ctypes.c_uint32 * 1024)()
    m = (ctypes.c_uint8 * 1024)()
    v = (ctypes.c_uint8 * 1024)()
    n = lib.jkh_take_changes(t, m, v, 1024)
    return sorted((t[i], m[i], v[i]) for i in range(n))


def take_tx(lib: ctypes.CDLL) -> bytes:
    out = (ctypes.c_uint8 * 4096)()
    return bytes(out[: lib.jkh_take_tx(out, 4096)])


@pytest.mark.parametrize("session", DEVICE["sessions"], ids=[s["name"] for s in DEVICE["sessions"]])
def test_device_session(lib: ctypes.CDLL, session: dict[str, Any]) -> None:
    count = DEVICE["config"]["motor_count"]
    boot = session["boot"]
    lib.jkh_boot(boot["t_ms"], boot["reset_cause"])
    assert take_tx(lib).hex() == boot["tx"]
    take_changes(lib)
    for index, step in enumerate(session["steps"]):
        where = f"step {index} at {step['t_ms']} ms ({step['note']})"
        lib.jkh_advance(step["t_ms"])
        rx = bytes.fromhex(step["rx"])
        lib.jkh_feed(buf(rx), len(rx))
        assert take_tx(lib).hex() == step["tx"], where
        end = ctypes.c_uint32()
        intensity, lease_end = [], []
        for m in range(count):
            value = lib.jkh_motor(m, ctypes.byref(end))
            intensity.append(value)
            lease_end.append(end.value if value else None)
        assert intensity == step["intensity"], where
        assert lease_end == step["lease_end_ms"], where
        want = sorted((c["t_ms"], c["motor"], c["intensity"]) for c in step["changes"])
        assert take_changes(lib) == want, where
