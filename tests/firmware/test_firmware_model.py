"""device.c against the reference model (firmware_protocol.Device) on random sessions.

`device.json` records chosen scenarios; this drives both implementations through seeded random
sessions — valid, refused, duplicated and corrupt frames, split reads, gaps past the watchdog,
renewals up to the on-time cap — and requires the same bytes back, the same motor states and the
same intensity changes at the same milliseconds after every step.
"""

from __future__ import annotations

import random
import struct

import pytest

from firmware_protocol import Device, DeviceConfig, encode_raw
from firmware_protocol.sim import build_host_library
from tests.conftest import require_tools
from tests.firmware.hostlib import HostFirmware

pytestmark = pytest.mark.firmware


@pytest.fixture(scope="module")
def lib() -> HostFirmware:
    require_tools("cc", "make", install="apt-get install gcc make")
    return HostFirmware(build_host_library())


def random_frame(rng: random.Random, seq: int) -> bytes:
    """One frame a host might send, or a broken one."""
    kind = rng.choices(["play", "stop", "ping", "status", "hello", "bad", "garbage"],
                       weights=[10, 3, 3, 2, 1, 2, 1])[0]
    if kind == "play":
        pairs = b"".join(bytes((rng.choice([0, 1, 2, 3, 4, 5, 9, 10, 11]),
                                rng.choice([0, 1, 128, 255])))
                         for _ in range(rng.choice([1, 1, 2, 3, 5])))
        lease = rng.choice([0, 1, 50, 300, 1999, 2000, 2001, 65535])
        return encode_raw(0x14, seq, struct.pack("<H", lease) + pairs)
    if kind == "stop":
        return encode_raw(0x15, seq, bytes((rng.choice([0, 2, 9, 10, 0xFF]),)))
    if kind == "ping":
        return encode_raw(0x12, seq, bytes(rng.randrange(256) for _ in range(rng.randrange(6))))
    if kind == "status":
        return encode_raw(0x18, seq, b"")
    if kind == "hello":
        return encode_raw(0x11, seq, b"")
    if kind == "bad":  # wrong version, unknown type, bad length, or a bit flipped
        frame = encode_raw(rng.choice([0x24, 0x1A, 0x16, 0x15]), seq, b"\x01\x02\x03")
        if rng.random() < 0.5:
            i = rng.randrange(len(frame) - 1)
            frame = frame[:i] + bytes((frame[i] ^ (1 << rng.randrange(8)) or 1,)) + frame[i + 1:]
        return frame
    return bytes(rng.randrange(256) for _ in range(rng.randrange(1, 50)))


def renewal(seq: int) -> bytes:
    return encode_raw(0x14, seq, struct.pack("<H", 1500) + b"\x00\xc8")


@pytest.mark.parametrize("seed", range(40))
def test_random_session_matches_the_reference(lib: HostFirmware, seed: int) -> None:
    rng = random.Random(seed)
    model = Device(DeviceConfig())
    t = rng.randrange(0, 5)
    cause = rng.choice([1, 2, 8, 5])
    assert lib.boot(t, cause) == model.boot(t, cause)
    model.take_changes()
    seq = 0
    pending = b""
    hold = seed % 4 == 0  # renew motor 0 back to back until the on-time cap refuses it
    for step in range(150):
        t += rng.choice([0, 1, 7, 40, 150, 499, 500, 501]) if not hold else 300
        if hold or rng.random() < 0.9:
            seq = seq if rng.random() < 0.15 else (seq + 1) & 0xFF  # sometimes a duplicate
            pending += renewal(seq) if hold else random_frame(rng, seq)
        # split reads (not while holding: a silent step there would be a watchdog gap)
        cut = rng.randrange(len(pending) + 1) if not hold and rng.random() < 0.2 else len(pending)
        data, pending = pending[:cut], pending[cut:]
        lib.advance(t)
        lib.feed(data)
        want_tx = model.feed(data, t)
        where = f"seed {seed} step {step} at {t} ms"
        assert lib.take_tx() == want_tx, where
        assert lib.motors() == [(m.intensity, m.lease_end_ms) for m in model.motors], where
        want = sorted((c.t_ms, c.motor, c.intensity) for c in model.take_changes())
        assert lib.take_changes() == want, where
