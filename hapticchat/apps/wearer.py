"""The wearer's jacket for the apps: `--jacket URL|emulator|simavr|none` -> a `HapticSink`.

`open_wearer(spec, config)` returns a `Wearer`: the sink the call's policy drives, a function
naming the motors a box runs (for the demo's printout), and its close. `none` keeps the jacket's
state in memory (`MemorySink`): touches are shown but nothing vibrates.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from dataclasses import dataclass

from hapticchat.call.policy import HapticSink, MemorySink, WearerCaps
from hapticchat.errors import JacketError
from hapticchat.settings import Config

__all__ = ["Wearer", "open_wearer"]


async def _nothing() -> None:
    return None


def _no_levels() -> tuple[int, ...]:
    return ()


@dataclass(frozen=True)
class Wearer:
    sink: HapticSink
    caps: WearerCaps
    layout_name: str
    boxes: tuple[int, ...]
    motors_for: Callable[[int], tuple[int, ...]]
    close: Callable[[], Awaitable[None]] = _nothing
    present: bool = True
    #: The jacket's motor intensities now (0..255), where they can be read (emulator).
    motor_levels: Callable[[], tuple[int, ...]] = _no_levels


async def open_wearer(spec: str, config: Config) -> Wearer:
    """Open the jacket named by `spec` (a serial URL, `emulator`, `simavr` or `none`)."""
    caps = WearerCaps(max_intensity=config.jacket.max_intensity,
                      max_lease_ms=config.jacket.max_lease_ms)
    boxes = tuple(range(1 + config.body.rows * config.body.columns))
    if spec == "none":
        return Wearer(MemorySink(), caps, "none", boxes, lambda box: (), present=False)
    raise JacketError(f"--jacket {spec}: the jacket driver is not available in this build; "
                      "use --jacket none")
