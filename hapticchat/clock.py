"""The one clock: monotonic milliseconds.

Algorithms never read the clock; they take `t_ms` from their caller. The edges that do need the
time (the live tracker loop, the jacket driver, the call) call `now_ms()` through this module, so a
test can replace it with `monkeypatch.setattr(hapticchat.clock, "now_ms", fake)`.
"""

from __future__ import annotations

import time

__all__ = ["now_ms"]


def now_ms() -> float:
    """Monotonic time in milliseconds (arbitrary origin)."""
    return time.monotonic_ns() / 1e6
