"""The wearer's side of a call: touches on body boxes in, held motor activations out.

`JacketSession` is the one object the call uses. `touch(box_id, phase, u, v, intensity)` maps a
remote touch through the layout (`render`) and the wearer's caps, then `down`/`move` hold those
motors (the driver renews the lease before it ends, so a held touch keeps running and a lost
host stops within one lease or the firmware's link watchdog) and `up` releases them.
`stop_all()` stops every motor at once (call it when the peer disconnects or the wearer
revokes consent). Nothing here blocks: the driver's engine thread does the talking, and a
failed command is logged and counted in `failures` (and reported through `on_failure`).
"""

from __future__ import annotations

import enum
import logging
from collections.abc import Callable
from dataclasses import dataclass

from hapticchat.errors import JacketError
from hapticchat.settings import JacketSettings

from .driver import JacketDriver
from .emulator import JacketEmulator
from .link import CommandResult, DeviceRebooted, HoldFailed, LinkEvent
from .mapping import JacketLayout, WearerCaps, load_layout, render

__all__ = ["JacketSession", "TouchPhase", "TouchSent"]

log = logging.getLogger(__name__)


class TouchPhase(enum.Enum):
    DOWN = "down"
    MOVE = "move"
    UP = "up"


@dataclass(frozen=True)
class TouchSent:
    """What one `touch` asked the jacket for: motor -> wire intensity, and the lease."""

    touch_id: int
    levels: dict[int, int]
    lease_ms: int


class JacketSession:
    """Touches -> motors on one jacket (or on nothing, with `driver=None`: port "none")."""

    def __init__(self, driver: JacketDriver | None, layout: JacketLayout, caps: WearerCaps, *,
                 smooth: bool = True,
                 on_failure: Callable[[CommandResult], None] | None = None) -> None:
        self.driver = driver
        self.layout = layout
        self.caps = caps
        self.smooth = smooth
        self.on_failure = on_failure
        self.failures = 0
        self._active: set[int] = set()
        if driver is not None:
            driver.on_event = self._on_event

    @classmethod
    async def open(cls, settings: JacketSettings, *, url: str | None = None,
                   emulator: JacketEmulator | None = None,
                   on_failure: Callable[[CommandResult], None] | None = None) -> JacketSession:
        """Load the layout, open the jacket (`url` or `settings.port`; "none" = no jacket)."""
        layout = load_layout(settings.layout)
        url = url or settings.port
        driver = None
        if url != "none":
            driver = await JacketDriver.open(url, settings, emulator=emulator)
            if driver.hello is not None and driver.hello.motor_count < len(layout.motors):
                await driver.close()
                raise JacketError(
                    f"jacket layout {layout.name} has {len(layout.motors)} motors but the "
                    f"jacket at {url} has {driver.hello.motor_count}: choose jacket.layout")
        caps = WearerCaps.from_settings(settings, driver.hello if driver else None)
        return cls(driver, layout, caps, smooth=settings.smooth_rendering, on_failure=on_failure)

    def touch(self, box_id: int, phase: TouchPhase | str, u_in_box: float = 0.5,
              v_in_box: float = 0.5, intensity: float = 1.0, *,
              touch_id: int = 0, mirrored: bool = False) -> TouchSent:
        """A touch event on `box_id` at (u, v) in [0, 1] inside the box; never blocks.

        `down` and `move` hold the rendered motors (a move replaces the touch's motors),
        `up` releases them. Unknown boxes and zero intensity run nothing (and release).
        Box ids as `hapticchat.body` numbers them on an unmirrored view (box 1 = the wearer's
        right shoulder); `mirrored=True` if the toucher's ids came from a mirrored view.
        """
        phase = TouchPhase(phase)
        levels: dict[int, int] = {}
        lease_ms = self.caps.max_lease_ms
        if phase is not TouchPhase.UP:
            rendered = render(self.layout, box_id, u_in_box, v_in_box, intensity,
                              smooth=self.smooth, mirrored=mirrored)
            levels, lease_ms = self.caps.apply(rendered, lease_ms)
        if self.driver is not None:
            if levels:
                self.driver.hold(touch_id, levels, lease_ms)
                self._active.add(touch_id)
            elif touch_id in self._active:
                self.driver.release(touch_id)
                self._active.discard(touch_id)
        return TouchSent(touch_id, levels, lease_ms)

    def stop_all(self) -> None:
        """Every motor off now, every touch forgotten."""
        self._active.clear()
        if self.driver is not None:
            self.driver.stop_all()

    async def close(self) -> None:
        if self.driver is not None:
            self.stop_all()
            await self.driver.close()

    def _on_event(self, event: LinkEvent) -> None:
        if isinstance(event, HoldFailed):
            self.failures += 1
            if self.on_failure is not None:
                self.on_failure(event.result)
        elif isinstance(event, DeviceRebooted):
            log.info("jacket rebooted; held touches are sent again")
