"""The test's side of the simulated jacket's wire: pyserial on the pty, the Python codec.

`start_simulation` starts `jacket_sim` and waits until the boot HELLO has gone out (an Uno would
reset when the port opens; a pty cannot, so the tests ask for HELLO instead). `SerialLink` sends
messages with `encode_frame` and decodes what comes back with `FrameDecoder(TO_HOST)`.
"""

from __future__ import annotations

import time
from pathlib import Path

import serial

from firmware_protocol import (
    DecodedFrame,
    Direction,
    FrameDecoder,
    FrameError,
    Message,
    encode_frame,
)
from firmware_protocol.sim import SimulatedJacket

__all__ = ["SerialLink", "start_simulation"]


def start_simulation(elf: Path, harness: Path, *, pluggable: bool = False) -> SimulatedJacket:
    """Start a simulation and let its boot HELLO go out before anyone opens the port."""
    sim = SimulatedJacket(elf, harness, pluggable=pluggable)
    try:
        sim.wait_booted()
    except Exception:
        sim.close()
        raise
    return sim


class SerialLink:
    """pyserial on the simulator's pty, decoding what the device sends with the Python codec."""

    def __init__(self, port: str) -> None:
        self.serial = serial.Serial(port, 115200, timeout=0.01)
        self.decoder = FrameDecoder(Direction.TO_HOST)
        self.received: list[DecodedFrame | FrameError] = []

    def send(self, message: Message, seq: int) -> None:
        self.write(encode_frame(message, seq))

    def write(self, data: bytes) -> None:
        self.serial.write(data)
        self.serial.flush()

    def poll(self) -> None:
        data = self.serial.read(4096)
        if data:
            self.received += self.decoder.feed(data)

    def frames(self, count: int, timeout_s: float = 2.0) -> list[DecodedFrame | FrameError]:
        """Wait until `count` results arrived; return and forget them."""
        deadline = time.monotonic() + timeout_s
        while len(self.received) < count and time.monotonic() < deadline:
            self.poll()
        got, self.received = self.received[:count], self.received[count:]
        assert len(got) == count, f"got {len(got)} of {count} frames from the device: {got}"
        return got

    def request(self, message: Message, seq: int, timeout_s: float = 2.0) -> DecodedFrame:
        self.send(message, seq)
        [reply] = self.frames(1, timeout_s)
        assert isinstance(reply, DecodedFrame), f"device sent a broken frame: {reply}"
        return reply

    def until(self, seq: int, timeout_s: float = 5.0) -> list[DecodedFrame | FrameError]:
        """Everything received up to and including the first intact frame with `seq`."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for index, item in enumerate(self.received):
                if isinstance(item, DecodedFrame) and item.seq == seq:
                    got, self.received = self.received[: index + 1], self.received[index + 1:]
                    return got
            self.poll()
        raise AssertionError(f"no frame with seq {seq} within {timeout_s} s: {self.received}")

    def quiet(self, wait_s: float) -> list[DecodedFrame | FrameError]:
        """Everything the device sends within wait_s (for 'answers nothing')."""
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline:
            self.poll()
        got, self.received = self.received, []
        return got

    def close(self) -> None:
        self.serial.close()
