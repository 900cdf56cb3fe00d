"""ctypes access to the firmware's portable C built for the host (`make host`: host.c).

`HostFirmware` wraps the library: the codec functions of protocol.c, and a device (device.c) on
a simulated millisecond clock: `boot`, `advance(t_ms)` (runs the 1 ms tick for every ms, as the
AVR's timer does), `feed(bytes)`, `take_tx()`, `take_changes()`, `motors()`.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any

__all__ = ["HostFirmware", "buf"]

u8p = ctypes.POINTER(ctypes.c_uint8)


def buf(data: bytes) -> Any:
    """A C byte array holding data (never zero-length)."""
    return (ctypes.c_uint8 * max(1, len(data))).from_buffer_copy(data or b"\0")


class HostFirmware:
    def __init__(self, path: Path) -> None:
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
        self.c = c
        self.motor_count: int = c.jkh_motor_count()

    # -- codec ------------------------------------------------------------------------------

    def frame_crc(self, body: bytes) -> int:
        return int(self.c.jp_frame_crc(buf(body), len(body)))

    def crc16(self, data: bytes) -> int:
        return int(self.c.jp_crc16_update(0xFFFF, buf(data), len(data)))

    def frame_build(self, type_: int, seq: int, payload: bytes) -> bytes:
        out = (ctypes.c_uint8 * 34)()
        n = self.c.jp_frame_build(type_, seq, buf(payload), len(payload), out)
        return bytes(out[:n])

    def check_command(self, frame: bytes) -> int:
        return int(self.c.jp_check_command(buf(frame), len(frame)))

    def rx_stream(self, wire: bytes) -> list[int | bytes]:
        """What a fresh C receiver gives for a stream: decoded frames, or negative drop codes."""
        results = (ctypes.c_int * 16)()
        frames = (ctypes.c_uint8 * (32 * 16))()
        n = self.c.jkh_rx_stream(buf(wire), len(wire), results, frames, 16)
        out: list[int | bytes] = []
        for k in range(n):
            r = results[k]
            out.append(bytes(frames[32 * k: 32 * k + r]) if r > 0 else r)
        return out

    def limits(self) -> list[int]:
        """max_lease_ms, link_watchdog_ms, max_active, max_on_ms of the build."""
        values = (ctypes.c_uint32 * 4)()
        self.c.jkh_limits(values)
        return list(values)

    # -- device -----------------------------------------------------------------------------

    def boot(self, t_ms: int, reset_cause: int) -> bytes:
        self.c.jkh_boot(t_ms, reset_cause)
        self.take_changes()
        return self.take_tx()

    def advance(self, t_ms: int) -> None:
        self.c.jkh_advance(t_ms)

    def feed(self, data: bytes) -> None:
        self.c.jkh_feed(buf(data), len(data))

    def take_tx(self) -> bytes:
        out = (ctypes.c_uint8 * 4096)()
        return bytes(out[: self.c.jkh_take_tx(out, 4096)])

    def take_changes(self) -> list[tuple[int, int, int]]:
        """(t_ms, motor, intensity) of every change since the last call, sorted by t, motor."""
        t = (ctypes.c_uint32 * 1024)()
        m = (ctypes.c_uint8 * 1024)()
        v = (ctypes.c_uint8 * 1024)()
        n = self.c.jkh_take_changes(t, m, v, 1024)
        return sorted((t[i], m[i], v[i]) for i in range(n))

    def motors(self) -> list[tuple[int, int | None]]:
        """(intensity, lease end ms or None) of every motor."""
        end = ctypes.c_uint32()
        states: list[tuple[int, int | None]] = []
        for m in range(self.motor_count):
            value = int(self.c.jkh_motor(m, ctypes.byref(end)))
            states.append((value, end.value if value else None))
        return states
