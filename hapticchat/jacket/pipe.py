"""In-process byte pipes with pyserial's interface: the emulator as a port, and a faulty wire.

`EmulatorPort` is the in-process transport of the jacket emulator: `write` hands the bytes to
the device at once and its reply is what `read` returns, with pyserial's `timeout` semantics,
so `JacketDriver` runs over it unchanged (`port: emulator`). Opening it resets the device the
way an Arduino Uno resets when its port opens. `FaultyPort` wraps any such port and drops,
corrupts (one bit flipped) or duplicates bytes in both directions at given rates, from a seeded
generator, counting what it did; the fault-injection tests and `bench jacket --faults` use it.
"""

from __future__ import annotations

import random
import threading
from dataclasses import dataclass
from typing import Any, Protocol

import serial

from firmware_protocol import ResetCause

from .emulator import JacketEmulator

__all__ = ["EmulatorPort", "FaultCounts", "FaultRates", "FaultyPort", "SerialLike"]


class SerialLike(Protocol):
    """The part of `serial.Serial` the driver uses."""

    timeout: float | None

    @property
    def is_open(self) -> bool: ...

    @property
    def in_waiting(self) -> int: ...

    def read(self, size: int = 1) -> bytes: ...

    def write(self, data: bytes) -> int | None: ...

    def close(self) -> None: ...

    def reset_input_buffer(self) -> None: ...


class EmulatorPort:
    """A pyserial-compatible port whose other end is a `JacketEmulator`, in this process."""

    port = "emulator"

    def __init__(self, emulator: JacketEmulator, *, timeout: float | None = None,
                 reset_on_open: bool = True) -> None:
        self.emulator = emulator
        self.timeout = timeout
        self._cond = emulator.condition
        self._rx = bytearray()
        self._open = True
        self._cancel = False
        with self._cond:
            if not emulator.plugged:
                raise serial.SerialException(
                    "could not open port emulator: [Errno 2] No such file or directory")
            self._generation = emulator.boots
            if reset_on_open:
                self._rx += emulator.boot(ResetCause.EXTERNAL)
                self._generation = emulator.boots

    @property
    def is_open(self) -> bool:
        return self._open

    @property
    def in_waiting(self) -> int:
        with self._cond:
            self._check()
            return len(self._rx)

    def _check(self) -> None:
        if not self._open:
            raise serial.PortNotOpenError()
        if not self.emulator.plugged or self.emulator.boots != self._generation:
            raise serial.SerialException("read failed: [Errno 5] Input/output error (unplugged)")

    def read(self, size: int = 1) -> bytes:
        with self._cond:
            self._cancel = False
            self._check()
            if not self._rx and self.timeout != 0:
                self._cond.wait_for(
                    lambda: bool(self._rx) or self._cancel or not self._open
                    or not self.emulator.plugged or self.emulator.boots != self._generation,
                    timeout=self.timeout)
            if not self._rx and self._open and not self._cancel:
                self._check()
            data = bytes(self._rx[:size])
            del self._rx[:size]
            return data

    def write(self, data: bytes) -> int:
        with self._cond:
            self._check()
            self._rx += self.emulator.receive(bytes(data))
            self._cond.notify_all()
            return len(data)

    def cancel_read(self) -> None:
        with self._cond:
            self._cancel = True
            self._cond.notify_all()

    def reset_input_buffer(self) -> None:
        with self._cond:
            self._rx.clear()

    def flush(self) -> None:
        pass

    def close(self) -> None:
        with self._cond:
            self._open = False
            self._cond.notify_all()


@dataclass(frozen=True)
class FaultRates:
    """Per-byte probabilities, applied independently in each direction."""

    drop: float = 0.0
    corrupt: float = 0.0
    duplicate: float = 0.0


@dataclass
class FaultCounts:
    bytes_seen: int = 0
    dropped: int = 0
    corrupted: int = 0
    duplicated: int = 0


class FaultyPort:
    """Wraps a port; every byte written or read may be dropped, bit-flipped or doubled."""

    def __init__(self, inner: SerialLike, rates: FaultRates, *, seed: int = 0) -> None:
        self.inner = inner
        self.rates = rates
        self.counts = FaultCounts()
        self._rng = random.Random(seed)
        self._lock = threading.Lock()

    def _mangle(self, data: bytes) -> bytes:
        rates, counts = self.rates, self.counts
        out = bytearray()
        with self._lock:
            for byte in data:
                counts.bytes_seen += 1
                r = self._rng.random()
                if r < rates.drop:
                    counts.dropped += 1
                elif r < rates.drop + rates.corrupt:
                    counts.corrupted += 1
                    out.append(byte ^ (1 << self._rng.randrange(8)))
                elif r < rates.drop + rates.corrupt + rates.duplicate:
                    counts.duplicated += 1
                    out += bytes((byte, byte))
                else:
                    out.append(byte)
        return bytes(out)

    def write(self, data: bytes) -> int:
        self.inner.write(self._mangle(data))
        return len(data)

    def read(self, size: int = 1) -> bytes:
        return self._mangle(self.inner.read(size))

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "timeout":
            self.inner.timeout = value
        else:
            super().__setattr__(name, value)

    @property
    def timeout(self) -> float | None:
        return self.inner.timeout
