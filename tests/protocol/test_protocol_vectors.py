"""The committed vectors are what the generator makes, and the codec and device obey them."""

from __future__ import annotations

from typing import Any

import pytest

from firmware_protocol import (
    MESSAGE_CLASSES,
    Device,
    DeviceConfig,
    Direction,
    DropReason,
    FrameDecoder,
    NakCode,
    ResetCause,
    cobs_decode,
    encode_frame,
    frame_crc,
)
from firmware_protocol.vectors import (
    VECTOR_DIR,
    VECTOR_FILES,
    build_all,
    describe_result,
    dump,
    load,
    message_from_json,
    message_to_json,
)

FRAMES = load("frames.json")["frames"]
BROKEN = load("broken.json")["cases"]
DEVICE = load("device.json")


@pytest.mark.parametrize("name", VECTOR_FILES)
def test_committed_vectors_equal_generated(name: str) -> None:
    committed = (VECTOR_DIR / name).read_text(encoding="utf-8")
    assert committed == dump(build_all()[name]), (
        f"{name} is stale: run `python -m firmware_protocol.vectors` and commit the diff"
    )


def test_every_message_and_error_has_a_vector() -> None:
    golden = {(Direction(f["direction"]), f["type"]) for f in FRAMES}
    assert golden == set(MESSAGE_CLASSES)
    drops = {e["drop"] for c in BROKEN for e in c["expect"] if "drop" in e}
    assert drops == {r.value for r in DropReason}
    naks = {e["nak"] for c in BROKEN for e in c["expect"] if "nak" in e}
    device_naks = {
        r["frame"]["fields"]["error"]
        for s in DEVICE["sessions"] for step in s["steps"] for r in step["responses"]
        if r["frame"]["message"] == "Nak"
    }
    assert naks | {NakCode(c).label for c in device_naks} == {c.label for c in NakCode}


@pytest.mark.parametrize("vector", FRAMES, ids=[f["name"] for f in FRAMES])
def test_golden_frame(vector: dict[str, Any]) -> None:
    direction = Direction(vector["direction"])
    message = message_from_json(vector["direction"], vector["type"], vector["fields"])
    assert type(message).__name__ == vector["message"]
    wire = bytes.fromhex(vector["wire"])
    assert encode_frame(message, vector["seq"]) == wire
    frame = bytes.fromhex(vector["frame"])
    assert cobs_decode(wire[:-1]) == frame
    assert frame[0] == 0x10 | vector["type"] and frame[1] == vector["seq"]
    assert frame[2:-2].hex() == vector["payload"] == bytes(message).hex()
    assert int(vector["crc"], 16) == frame[-2] | frame[-1] << 8 == frame_crc(frame[:-2])
    [decoded] = FrameDecoder(direction).feed(wire)
    assert describe_result(decoded) == {"frame": {
        "seq": vector["seq"], "message": vector["message"], "type": vector["type"],
        "fields": vector["fields"]}}
    assert message_to_json(message) == vector["fields"]


# The first expected result of each broken case, by its name: an independent statement of what
# the generator recorded, so a wrong generator cannot certify itself.
_BY_PREFIX = {
    "bad_crc": {"drop": "bad_crc"}, "bad_cobs": {"drop": "bad_cobs"},
    "too_short": {"drop": "too_short"}, "too_long": {"drop": "too_long"},
    "bad_version": "bad_version", "unknown_type": "unknown_type", "bad_length": "bad_length",
}


@pytest.mark.parametrize("case", BROKEN, ids=[c["name"] for c in BROKEN])
def test_broken_frame(case: dict[str, Any]) -> None:
    direction = Direction(case["direction"])
    wire = bytes.fromhex(case["wire"])
    got = [describe_result(item) for item in FrameDecoder(direction).feed(wire)]
    assert got == case["expect"]
    byte_by_byte = FrameDecoder(direction)
    one_at_a_time = [describe_result(i) for b in wire for i in byte_by_byte.feed(bytes([b]))]
    assert one_at_a_time == case["expect"]
    for prefix, first in _BY_PREFIX.items():
        if case["name"].startswith(prefix + "_"):
            expected = first if isinstance(first, dict) else {"nak": first}
            assert {k: got[0][k] for k in expected} == expected


def test_broken_resync_cases_recover_the_good_frame() -> None:
    cases = {c["name"]: c["expect"] for c in BROKEN}
    assert cases["too_long_then_resync"][0] == {"drop": "too_long"}
    assert cases["too_long_then_resync"][1]["frame"]["message"] == "Ping"
    assert cases["resync_after_garbage"][0] == {"drop": "bad_cobs"}
    assert [list(e) for e in cases["flush_zeros_ignored"]] == [["frame"]]
    assert [e["frame"]["message"] for e in cases["two_frames_one_read"]] == ["Ping", "Play"]


@pytest.mark.parametrize("session", DEVICE["sessions"], ids=[s["name"] for s in DEVICE["sessions"]])
def test_device_session_replays(session: dict[str, Any]) -> None:
    device = Device(DeviceConfig(**DEVICE["config"]))
    boot = session["boot"]
    assert device.boot(boot["t_ms"], ResetCause(boot["reset_cause"])).hex() == boot["tx"]
    assert device.take_changes() == [] and boot["changes"] == []
    for step in session["steps"]:
        if step["rx"]:
            tx = device.feed(bytes.fromhex(step["rx"]), step["t_ms"])
        else:
            device.tick(step["t_ms"])
            tx = b""
        where = f"{session['name']} at {step['t_ms']} ms ({step['note']})"
        assert tx.hex() == step["tx"], where
        assert [m.intensity for m in device.motors] == step["intensity"], where
        assert [m.lease_end_ms for m in device.motors] == step["lease_end_ms"], where
        changes = [{"t_ms": c.t_ms, "motor": c.motor, "intensity": c.intensity,
                    "cause": c.cause.value} for c in device.take_changes()]
        assert changes == step["changes"], where
