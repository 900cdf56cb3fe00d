"""The touch state machine and One-Euro filter: debounce, stable ids, jitter, latency."""

from __future__ import annotations

import numpy as np

from hapticchat.touch.events import OneEuroFilter, TouchEvent, TouchSample, TouchStateMachine

FRAME_MS = 1000.0 / 30.0


def run(machine: TouchStateMachine, frames: list[list[TouchSample]]) -> list[TouchEvent]:
    events: list[TouchEvent] = []
    for i, samples in enumerate(frames):
        events += machine.update(samples, i * FRAME_MS)
    return events


def test_down_after_k_frames_up_after_m_missing() -> None:
    s = TouchSample(100.0, 200.0)
    events = run(TouchStateMachine(down_frames=3, up_frames=2), [[s]] * 5 + [[]] * 3)
    assert [(e.phase, round(e.t_ms / FRAME_MS)) for e in events] == [
        ("down", 2), ("move", 3), ("move", 4), ("up", 6)]
    assert all(e.touch_id == 0 for e in events)


def test_single_frame_glitches_never_go_down() -> None:
    s = TouchSample(10.0, 10.0)
    frames = [[s], [], [s], [], [s], []]
    assert run(TouchStateMachine(down_frames=2, up_frames=3), frames) == []


def test_one_missed_frame_does_not_lift_the_touch() -> None:
    s = TouchSample(50.0, 60.0)
    events = run(TouchStateMachine(down_frames=2, up_frames=3), [[s], [s], [], [s], [s]])
    assert [e.phase for e in events] == ["down", "move", "move"]


def test_two_fingers_keep_stable_ids() -> None:
    machine = TouchStateMachine(down_frames=1, up_frames=1)
    frames = []
    for i in range(6):
        pair = [TouchSample(100.0 + 5 * i, 300.0), TouchSample(600.0 - 5 * i, 300.0)]
        frames.append(pair if i % 2 else pair[::-1])  # the tracker's order is not stable
    events = run(machine, frames)
    by_id: dict[int, list[float]] = {}
    for e in events:
        by_id.setdefault(e.touch_id, []).append(e.x_px)
    assert sorted(by_id) == [0, 1]
    left, right = sorted(by_id.values(), key=lambda xs: xs[0])
    assert all(np.diff(left) > 0) and all(np.diff(right) < 0)


def test_one_euro_reduces_jitter_of_a_still_finger_and_follows_a_moving_one() -> None:
    rng = np.random.default_rng(3)
    still = 400.0 + rng.normal(0.0, 2.0, 300)
    f = OneEuroFilter(min_cutoff_hz=1.0, beta=0.01)
    out = np.array([f(float(x), i * FRAME_MS) for i, x in enumerate(still)])
    assert out[30:].std() < 0.4 * still[30:].std()
    # A finger sliding at 300 px/s: the filtered position lags by less than 10 px.
    g = OneEuroFilter(min_cutoff_hz=1.0, beta=0.01)
    moving = [g(300.0 * i * FRAME_MS / 1000.0, i * FRAME_MS) for i in range(90)]
    assert abs(moving[-1] - 300.0 * 89 * FRAME_MS / 1000.0) < 10.0


def test_reset_lifts_every_touch() -> None:
    machine = TouchStateMachine(down_frames=1)
    machine.update([TouchSample(1.0, 1.0), TouchSample(500.0, 1.0)], 0.0)
    assert machine.active_ids == [0, 1]
    assert [e.phase for e in machine.reset(10.0)] == ["up", "up"]
    assert machine.active_ids == []
