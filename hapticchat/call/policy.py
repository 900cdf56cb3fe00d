"""The wearer's decision: which incoming touches reach the jacket, and how strongly.

The network is never trusted. `HapticsPolicy` turns validated `haptics/1` messages into actions
for a `HapticSink` (the jacket driver satisfies it; `MemorySink` records in-process): consent
(`ask`/`always`/`never`, or muted) gates everything, intensity and lease are clamped to the
wearer's caps, and a box change releases the old box first. `RateLimiter` is the token bucket that
drops floods before they reach the policy. The policy is pure (time comes in as `t_ms`); the
peer owns the timers: it calls `stop_all` on mute, disconnect, failure, or when a held touch is
not renewed within the watchdog.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol

from hapticchat import clock
from hapticchat.call.schema import Consent, Stop, Touch

__all__ = [
    "Activate",
    "Activation",
    "HapticSink",
    "HapticsCaps",
    "HapticsPolicy",
    "MemorySink",
    "PolicyAction",
    "RateLimiter",
    "Release",
    "StopAll",
]

AcceptMode = Literal["ask", "always", "never"]


@dataclass(frozen=True)
class Activation:
    """One clamped command for the jacket: run `box` at `intensity` (0..1) for `lease_ms`."""

    box: int
    intensity: float
    lease_ms: int
    bx: float = 0.5
    by: float = 0.5
    touch_t_ms: float = 0.0  # the toucher's stamp (comparable in-process only)


class HapticSink(Protocol):
    """What the wearer's side drives: the jacket driver, or `MemorySink`."""

    async def activate(self, activation: Activation) -> bool:
        """Run the box's motors; True once the jacket acknowledged the command, False when
        nothing was sent (a box without motors). Raises `JacketError` when it failed."""
        ...

    async def release(self, box: int) -> None:
        """Stop the box's motors."""
        ...

    async def stop_all(self) -> None:
        """Stop every motor now; must be safe to call at any time, repeatedly."""
        ...


@dataclass(frozen=True)
class HapticsCaps:
    """The wearer's caps on incoming touches (the jacket applies its own `WearerCaps` too)."""

    max_intensity: float = 1.0
    max_lease_ms: int = 1000


@dataclass(frozen=True)
class Activate:
    activation: Activation


@dataclass(frozen=True)
class Release:
    box: int


@dataclass(frozen=True)
class StopAll:
    reason: str


PolicyAction = Activate | Release | StopAll


class RateLimiter:
    """Token bucket: `rate_hz` sustained, `burst` at once."""

    def __init__(self, rate_hz: float, burst: int) -> None:
        self.rate_hz = rate_hz
        self.burst = burst
        self._tokens = float(burst)
        self._t_ms: float | None = None

    def allow(self, t_ms: float) -> bool:
        if self._t_ms is not None:
            self._tokens = min(self.burst,
                               self._tokens + (t_ms - self._t_ms) * self.rate_hz / 1000.0)
        self._t_ms = t_ms
        if self._tokens >= 1.0:
            self._tokens -= 1.0
            return True
        return False


class HapticsPolicy:
    """Consent, caps and the one active box of the wearer's side."""

    def __init__(self, accept: AcceptMode, caps: HapticsCaps) -> None:
        self.accept = accept
        self.caps = caps
        initial: dict[str, Consent] = {"ask": "ask", "always": "granted", "never": "denied"}
        self._consent: Consent = initial[accept]
        self._muted = False
        self.active_box: int | None = None
        self.last_touch_t_ms: float | None = None

    @property
    def consent(self) -> Consent:
        return "muted" if self._muted else self._consent

    def grant(self) -> None:
        if self.accept != "never":
            self._consent = "granted"

    def deny(self) -> list[PolicyAction]:
        self._consent = "denied"
        return self._stop("consent withdrawn")

    def set_muted(self, muted: bool) -> list[PolicyAction]:
        self._muted = muted
        return self._stop("muted") if muted else []

    def reset(self, reason: str) -> list[PolicyAction]:
        """A new call (or the end of one): forget the active box; `ask` asks again."""
        if self.accept == "ask":
            self._consent = "ask"
        return self._stop(reason)

    def timeout(self) -> list[PolicyAction]:
        """A held touch was not renewed in time: stop, keeping the consent given."""
        return self._stop("touch not renewed")

    def _stop(self, reason: str) -> list[PolicyAction]:
        self.active_box = None
        self.last_touch_t_ms = None
        return [StopAll(reason)]

    def on_message(self, message: Touch | Stop, t_ms: float) -> list[PolicyAction]:
        """Actions for one validated message (empty when consent does not allow touches)."""
        if isinstance(message, Stop):
            return self._stop(f"peer stop {message.reason}".strip())
        if self.consent != "granted":
            return []
        actions: list[PolicyAction] = []
        target = message.box if message.phase != "up" else None
        if self.active_box is not None and self.active_box != target:
            actions.append(Release(self.active_box))
            self.active_box = None
        if target is None:
            self.last_touch_t_ms = None
            return actions
        lease_ms = max(1, min(message.lease_ms, self.caps.max_lease_ms))
        intensity = min(message.intensity, self.caps.max_intensity)
        actions.append(Activate(Activation(target, intensity, lease_ms, message.bx, message.by,
                                           message.t_ms)))
        self.active_box = target
        self.last_touch_t_ms = t_ms
        return actions

    def expired(self, t_ms: float, watchdog_ms: float) -> bool:
        """True when a held touch has not been renewed within `watchdog_ms`."""
        return (self.active_box is not None and self.last_touch_t_ms is not None
                and t_ms - self.last_touch_t_ms > watchdog_ms)


@dataclass
class MemorySink:
    """A `HapticSink` that keeps the jacket's state in memory (tests, `--jacket none`)."""

    active: dict[int, Activation] = field(default_factory=dict)
    history: list[tuple[float, str, int]] = field(default_factory=list)
    activations: int = 0
    last_stop_ms: float | None = None

    async def activate(self, activation: Activation) -> bool:
        self.active[activation.box] = activation
        self.activations += 1
        self.history.append((clock.now_ms(), "on", activation.box))
        return True

    async def release(self, box: int) -> None:
        self.active.pop(box, None)
        self.history.append((clock.now_ms(), "off", box))

    async def stop_all(self) -> None:
        self.active.clear()
        self.last_stop_ms = clock.now_ms()
        self.history.append((self.last_stop_ms, "stop", -1))
