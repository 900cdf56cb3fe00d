"""Touch events: per-frame touch observations become stable down/move/up events.

The tracker reports, per camera frame, where fingers touch (zero, one or two points); the UI's
mouse and touch input report the same. A `TouchStateMachine` turns that into events with stable
ids: a touch goes down after `down_frames` consecutive frames (rejecting one-frame glitches),
moves with a One-Euro filter against jitter (Casiez et al., CHI 2012: a low-pass whose cutoff
rises with speed, so a still finger is steady and a moving one lags little), and goes up after
`up_frames` frames without it. Its latency cost is `down_frames - 1` frames at touch-down and
`up_frames` frames at lift-off. Time is passed in; positions are screen pixels.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

__all__ = ["OneEuroFilter", "TouchEvent", "TouchSample", "TouchStateMachine"]

Phase = Literal["down", "move", "up"]


@dataclass(frozen=True)
class TouchSample:
    """One observed touch in one frame, in screen pixels."""

    x_px: float
    y_px: float


@dataclass(frozen=True)
class TouchEvent:
    touch_id: int
    phase: Phase
    x_px: float
    y_px: float
    t_ms: float


class OneEuroFilter:
    """The One-Euro filter for one scalar signal (cutoffs in Hz, time in ms)."""

    def __init__(self, *, min_cutoff_hz: float = 1.0, beta: float = 0.01,
                 d_cutoff_hz: float = 1.0) -> None:
        self.min_cutoff_hz = min_cutoff_hz
        self.beta = beta
        self.d_cutoff_hz = d_cutoff_hz
        self._x: float | None = None
        self._dx = 0.0
        self._t_ms = 0.0

    @staticmethod
    def _alpha(cutoff_hz: float, dt_s: float) -> float:
        tau = 1.0 / (2.0 * math.pi * cutoff_hz)
        return 1.0 / (1.0 + tau / dt_s)

    def __call__(self, x: float, t_ms: float) -> float:
        if self._x is None:
            self._x, self._t_ms = x, t_ms
            return x
        dt_s = max(t_ms - self._t_ms, 1e-3) / 1000.0
        self._t_ms = t_ms
        dx = (x - self._x) / dt_s
        self._dx += self._alpha(self.d_cutoff_hz, dt_s) * (dx - self._dx)
        cutoff = self.min_cutoff_hz + self.beta * abs(self._dx)
        self._x += self._alpha(cutoff, dt_s) * (x - self._x)
        return self._x


@dataclass
class _Track:
    touch_id: int
    seen: int
    missing: int = 0
    down: bool = False
    last: TouchSample = field(default_factory=lambda: TouchSample(0.0, 0.0))
    fx: OneEuroFilter = field(default_factory=OneEuroFilter)
    fy: OneEuroFilter = field(default_factory=OneEuroFilter)
    x_px: float = 0.0
    y_px: float = 0.0


class TouchStateMachine:
    """Stable touch ids and down/move/up events from per-frame samples (up to `max_touches`)."""

    def __init__(self, *, down_frames: int = 2, up_frames: int = 3, max_touches: int = 2,
                 max_match_px: float = 120.0, min_cutoff_hz: float = 1.0,
                 beta: float = 0.01) -> None:
        if down_frames < 1 or up_frames < 1:
            raise ValueError("down_frames and up_frames must be at least 1")
        self.down_frames = down_frames
        self.up_frames = up_frames
        self.max_touches = max_touches
        self.max_match_px = max_match_px
        self._filter = (min_cutoff_hz, beta)
        self._tracks: list[_Track] = []
        self._next_id = 0

    @property
    def active_ids(self) -> list[int]:
        return [t.touch_id for t in self._tracks if t.down]

    def update(self, samples: Sequence[TouchSample], t_ms: float) -> list[TouchEvent]:
        """Events for one frame at `t_ms` in which `samples` were observed."""
        events: list[TouchEvent] = []
        unmatched = list(samples[: self.max_touches])
        for track in self._tracks:
            best = min(unmatched, default=None,
                       key=lambda s: math.hypot(s.x_px - track.last.x_px, s.y_px - track.last.y_px))
            near = best is not None and math.hypot(
                best.x_px - track.last.x_px, best.y_px - track.last.y_px) <= self.max_match_px
            if best is not None and near:
                unmatched.remove(best)
                self._observe(track, best, t_ms, events)
            else:
                track.missing += 1
                if not track.down:
                    track.seen = 0  # a pending touch must be seen on consecutive frames
        for sample in unmatched:
            if len(self._tracks) >= self.max_touches:
                break
            cutoff, beta = self._filter
            track = _Track(self._next_id, 0, last=sample,
                           fx=OneEuroFilter(min_cutoff_hz=cutoff, beta=beta),
                           fy=OneEuroFilter(min_cutoff_hz=cutoff, beta=beta))
            self._next_id += 1
            self._tracks.append(track)
            self._observe(track, sample, t_ms, events)
        for track in list(self._tracks):
            if track.down and track.missing >= self.up_frames:
                events.append(TouchEvent(track.touch_id, "up", track.x_px, track.y_px, t_ms))
                self._tracks.remove(track)
            elif not track.down and track.seen == 0:
                self._tracks.remove(track)
        return events

    def _observe(self, track: _Track, sample: TouchSample, t_ms: float,
                 events: list[TouchEvent]) -> None:
        track.seen += 1
        track.missing = 0
        track.last = sample
        track.x_px = track.fx(sample.x_px, t_ms)
        track.y_px = track.fy(sample.y_px, t_ms)
        if track.down:
            events.append(TouchEvent(track.touch_id, "move", track.x_px, track.y_px, t_ms))
        elif track.seen >= self.down_frames:
            track.down = True
            events.append(TouchEvent(track.touch_id, "down", track.x_px, track.y_px, t_ms))

    def reset(self, t_ms: float) -> list[TouchEvent]:
        """Lift every touch now (e.g. the camera was lost)."""
        events = [
            TouchEvent(t.touch_id, "up", t.x_px, t.y_px, t_ms) for t in self._tracks if t.down
        ]
        self._tracks.clear()
        return events
