"""`JacketSink`: the call's `HapticSink` over the jacket driver.

Each activation is one PLAY the call awaits (so the touch-to-ACK latency is measured on every
command): the box's motors come from the jacket layout (`render`, smooth between neighbouring
motors when `jacket.smooth_rendering` is on), clamped by the jacket's `WearerCaps` (intensity,
lease, motors at once, tightened by the firmware's HELLO). Motors that leave the rendered set are
sent intensity 0 in the same PLAY. The lease is the touch's own (≤ the caps): the toucher renews
a held touch every `call.touch_renew_ms`, so when renewals stop, the firmware ends the lease by
itself even if this process hangs. Release and stop send STOP; `stop_all` also drops whatever
the driver still had queued.
"""

from __future__ import annotations

from hapticchat.call.policy import Activation
from hapticchat.errors import JacketError
from hapticchat.jacket.driver import JacketDriver
from hapticchat.jacket.mapping import JacketLayout, WearerCaps, render

__all__ = ["JacketSink"]


class JacketSink:
    def __init__(self, driver: JacketDriver, layout: JacketLayout, caps: WearerCaps, *,
                 smooth: bool = True) -> None:
        self.driver = driver
        self.layout = layout
        self.caps = caps
        self.smooth = smooth
        self._on: set[int] = set()
        self.last_motors: tuple[int, ...] = ()

    async def activate(self, activation: Activation) -> bool:
        levels = render(self.layout, activation.box, activation.bx, activation.by,
                        activation.intensity, smooth=self.smooth)
        wire, lease_ms = self.caps.apply(levels, activation.lease_ms)
        pairs = {**{motor: 0 for motor in self._on - wire.keys()}, **wire}
        self._on = set(wire)
        self.last_motors = tuple(sorted(wire))
        if not pairs:
            return False
        result = await self.driver.play(pairs, lease_ms)
        if not result.ok:
            raise JacketError(result.describe())
        return True

    async def release(self, box: int) -> None:
        if not self._on:
            return
        self._on.clear()
        result = await self.driver.stop()
        if not result.ok:
            raise JacketError(result.describe())

    async def stop_all(self) -> None:
        self._on.clear()
        self.driver.stop_all()
