"""`hapticchat demo`: a complete haptic call on one machine, with no hardware.

In one process: the signaling server on 127.0.0.1 (room tokens on), peer B (the wearer: the
committed astronaut clip as chat video, the jacket from `--jacket`) and peer A (the toucher),
joined over loopback WebRTC. A runs body regions on B's live video and a scripted finger touches
B's face and shoulder boxes, each stroke computed from the layout A currently sees; the touch
reaches the screen through a `TouchSensor` (`hapticchat.apps.touchsource`): by default the
synthetic touch camera renders the finger over B's live frame as A's screen shows it and the
tracker locates it (calibrated once at start); `--touch truth` skips both. Every stroke prints
one line with the tracked-vs-true error; the run ends with a summary (`--json`: one JSON line).
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import json
import logging
import math
import secrets
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TextIO

import cv2
import numpy as np

from hapticchat import clock
from hapticchat.apps.callparts import RemoteRegions, Toucher, frame_to_screen
from hapticchat.apps.media import demo_clip
from hapticchat.apps.signal import start_server
from hapticchat.apps.touchsource import (
    RendererTruthSensor,
    Sensed,
    TouchSensor,
    TrackedSensor,
)
from hapticchat.apps.wearer import Wearer, open_wearer
from hapticchat.body import BodyLayout
from hapticchat.call import (
    CallPeer,
    HapticRecord,
    LocalVideo,
    WebSocketSignaling,
    make_token,
    restore_ice_addresses,
    restrict_ice_to_loopback,
)
from hapticchat.call.schema import Phase
from hapticchat.errors import CallError
from hapticchat.settings import CallSettings, Config
from hapticchat.sources import ImageClipSource

__all__ = ["DemoOptions", "DemoSummary", "run_demo", "run_demo_async"]

DEFAULT_BOXES = (0, 1, 5)


@dataclass(frozen=True)
class DemoOptions:
    duration_s: float = 20.0
    as_json: bool = False
    jacket: str = "emulator"
    boxes: tuple[int, ...] = DEFAULT_BOXES
    hold_ms: float = 700.0
    gap_ms: float = 250.0
    touch: str = "tracker"  # or "truth": the renderer's ground truth, nothing rendered
    sample_hz: float = 8.0
    ui: bool = False  # also show A's call view (B full-screen, regions, touches) in a browser


@dataclass
class DemoSummary:
    touches: int = 0
    hits: Counter[str] = field(default_factory=Counter)
    activations: int = 0
    jacket_ack_ms: list[float] = field(default_factory=list)
    video_fps: dict[str, float] = field(default_factory=dict)
    dropped_messages: int = 0
    errors: int = 0
    missed: list[str] = field(default_factory=list)
    failed_strokes: int = 0  # the jacket never ran, or was still running after the lift
    touch_error_mm: list[float] = field(default_factory=list)
    touch_source: str = ""

    def to_dict(self) -> dict[str, Any]:
        acks = sorted(self.jacket_ack_ms)
        errs = sorted(self.touch_error_mm)
        return {
            "touches": self.touches,
            "hits": dict(sorted(self.hits.items())),
            "activations": self.activations,
            "jacket_ack_ms": {"p50": round(_percentile(acks, 50), 2),
                              "p95": round(_percentile(acks, 95), 2)},
            "video_fps": {k: round(v, 1) for k, v in self.video_fps.items()},
            "dropped_messages": self.dropped_messages,
            "errors": self.errors,
            "touch_error_mm": {"p50": round(_percentile(errs, 50), 2),
                               "p95": round(_percentile(errs, 95), 2)},
            "touch_source": self.touch_source,
        }


def _percentile(sorted_values: list[float], pct: float) -> float:
    if not sorted_values:
        return 0.0
    rank = max(0, math.ceil(pct / 100 * len(sorted_values)) - 1)
    return sorted_values[rank]


def toucher_image() -> ImageClipSource:
    """Peer A's chat video: a plain frame saying who it is (the demo has no webcam)."""
    image = np.full((480, 640, 3), (70, 60, 50), np.uint8)
    cv2.putText(image, "peer A (toucher)", (150, 250), cv2.FONT_HERSHEY_SIMPLEX, 1.2,
                (230, 230, 230), 2, cv2.LINE_AA)
    return ImageClipSource([image], loop=True)


def _stroke_points(layout: BodyLayout, box_id: int, progress: float) -> tuple[float, float]:
    """A small circle inside the box, so the finger moves while it touches."""
    box = layout.box(box_id)
    angle = 2 * math.pi * progress
    return box.cx + 0.2 * box.w * math.cos(angle), box.cy + 0.2 * box.h * math.sin(angle)


class _Script:
    def __init__(self, toucher: Toucher, regions: RemoteRegions, sensor: TouchSensor,
                 wearer: Wearer, options: DemoOptions, summary: DemoSummary,
                 records: list[HapticRecord], say: Callable[[str], None],
                 pool: concurrent.futures.ThreadPoolExecutor) -> None:
        self.pool = pool
        self.toucher = toucher
        self.regions = regions
        self.sensor = sensor
        self.wearer = wearer
        self.options = options
        self.summary = summary
        self.records = records
        self.say = say

    async def stroke(self, box_id: int) -> None:
        layout = self.regions.layout
        if layout is None:
            return
        loop = asyncio.get_running_loop()
        screen = self.toucher.screen
        width_px, height_px = self.toucher.frame_size()
        first_record = len(self.records)
        started = clock.now_ms()
        phase: Phase = "down"
        down_sent = False
        first: Sensed | None = None
        hit_label = ""
        target = f"{box_id:02d}"
        hit_box = ""
        while True:
            now = clock.now_ms()
            progress = (now - started) / self.options.hold_ms
            layout = self.regions.layout or layout
            if progress >= 1.0:
                phase = "up"
            fx, fy = _stroke_points(layout, box_id, min(progress, 1.0))
            x_mm, y_mm = frame_to_screen(fx, fy, screen, width_px, height_px)
            displayed = self.toucher.peer.remote.image()
            # Rendering takes tens of ms: off the event loop; held touches renew meanwhile.
            sensed = await loop.run_in_executor(self.pool, self.sensor.sense, phase, x_mm,
                                                y_mm, now, displayed)
            if sensed is not None and (down_sent or sensed.phase != "up"):
                send_phase: Phase = sensed.phase if down_sent else "down"
                sent = self.toucher.feed(send_phase, sensed.x_mm, sensed.y_mm)
                down_sent = True
                if sensed.error_mm is not None:
                    self.summary.touch_error_mm.append(sensed.error_mm)
                if first is None:
                    first = sensed
                    self.summary.touches += 1
                if sent.hit is not None and send_phase != "up" and hit_box != target:
                    hit_label, hit_box = sent.hit.box.label, sent.hit.box.number
            if phase == "up":
                break
            phase = "move"
            # Sample the path no faster than the renderer sustains (`sample_hz`).
            await asyncio.sleep(max(0.0, 1 / self.options.sample_hz
                                    - (clock.now_ms() - now) / 1000))
        if hit_box:
            self.summary.hits[hit_box] += 1
        # Wait briefly for the wearer's jacket to report the release (a tracked stroke may
        # cross into a neighbouring box first: that box's "off" is not the release).
        for _ in range(60):
            if any(r.kind in ("off", "stop") for r in self.records[first_record:]) and \
                    not any(level > 0 for level in self.wearer.motor_levels()):
                break
            await asyncio.sleep(0.005)
        ons = [r for r in self.records[first_record:] if r.kind == "on"]
        acked = [r for r in ons if r.acked]
        where = "nowhere (the tracker never saw the finger)"
        if first is not None:
            where = f"{first.x_mm:.1f},{first.y_mm:.1f} mm"
            if first.error_mm is not None:
                where += f" ({first.error_mm:.1f} mm from true)"
        if not hit_label:
            self.say(f"touch {where} -> no box (layout moved?)")
            return
        if not ons:
            self.summary.errors += 1
            self.summary.failed_strokes += 1
            self.say(f"touch {where} -> box {hit_label} -> the wearer's jacket got nothing")
            return
        motors = self.wearer.motors_for(ons[0].box)
        if not acked:
            self.say(f"touch {where} -> box {hit_label} -> no motor under that box in "
                     f"{self.wearer.layout_name}")
            return
        still_on = [m for m, level in enumerate(self.wearer.motor_levels()) if level > 0]
        if still_on:
            self.summary.errors += 1
            self.summary.failed_strokes += 1
        off = f"off, {acked[0].ack_ms:.1f} ms" if not still_on else (
            f"STILL ON ({','.join(map(str, still_on))})")
        jacket = f"motors {','.join(map(str, motors))}" if motors else "jacket"
        self.say(f"touch {where} -> box {hit_label} -> {jacket} on … {off}")

    async def run(self, until_ms: float) -> None:
        while clock.now_ms() < until_ms:
            for box_id in self.options.boxes:
                if clock.now_ms() >= until_ms:
                    return
                await self.stroke(box_id)
                await asyncio.sleep(self.options.gap_ms / 1000)


async def run_demo_async(config: Config, options: DemoOptions, *,
                         sensor: TouchSensor | None = None,
                         out: TextIO = sys.stdout) -> DemoSummary:
    """Run the demo; returns its summary (also printed)."""
    if sensor is None:
        if options.touch == "truth":
            sensor = RendererTruthSensor(config)
        else:
            print("demo: calibrating the touch camera (triangle pattern, reference touches)",
                  file=sys.stderr, flush=True)
            sensor = await asyncio.to_thread(TrackedSensor, config)
    started_ms = clock.now_ms()
    deadline_ms = started_ms + options.duration_s * 1000

    def progress(text: str) -> None:
        print(f"demo: {text}", file=sys.stderr, flush=True)

    def say(text: str) -> None:
        if not options.as_json:
            print(text, file=out, flush=True)

    if logging.getLogger().getEffectiveLevel() > logging.DEBUG:
        # The per-step lines are the output; library chatter only with --verbose.
        for name in ("aioice", "aiortc", "hapticchat.call", "hapticchat.apps.signal"):
            logging.getLogger(name).setLevel(logging.WARNING)
    restrict_ice_to_loopback()
    secret = secrets.token_hex(32).encode("ascii")
    room = "demo"
    settings = CallSettings(**{**config.call.__dict__, "ice_servers": (),
                               "haptics_accept": "always"})
    summary = DemoSummary(touch_source=options.touch)
    pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="touch-camera")
    records: list[HapticRecord] = []
    runner = await start_server(settings, host="127.0.0.1", port=0, secret=secret)
    try:
        port = runner.addresses[0][1]
        url = f"ws://127.0.0.1:{port}/ws"
        progress(f"signaling on {url}")
        wearer = await open_wearer(options.jacket, config)

        def signaling() -> WebSocketSignaling:
            token = make_token(secret, room, ttl_s=3600, now_s=time.time())
            return WebSocketSignaling(url, room, token)

        b = CallPeer(signaling, settings, video=LocalVideo(demo_clip()), sink=wearer.sink,
                     caps=wearer.caps, layout=wearer.layout_name, boxes=wearer.boxes,
                     on_haptic=records.append, name="B")
        a = CallPeer(signaling, settings, video=LocalVideo(toucher_image()), name="A")
        tasks = [asyncio.create_task(b.run()), asyncio.create_task(a.run())]
        regions = RemoteRegions(a, config.body)
        view_tasks: list[asyncio.Task[None]] = []
        view = None
        try:
            if options.ui:
                from hapticchat.apps.call_ui import serve_call_view

                view, view_tasks = await serve_call_view(config, a)
                progress(f"A's call view at {view.server.url} (clicks there touch B too)")
            await asyncio.wait_for(asyncio.gather(a.connected.wait(), b.connected.wait()), 15)
            progress(f"call connected in {clock.now_ms() - started_ms:.0f} ms; touches via "
                     f"{sensor.name}; jacket: {options.jacket}")
            regions.start()
            while regions.layout is None:
                if clock.now_ms() > deadline_ms:
                    raise CallError("demo: no face found on B's video; check the demo clip")
                await asyncio.sleep(0.05)
            script = _Script(Toucher(a, regions, config.screen), regions, sensor, wearer,
                             options, summary, records, say, pool)
            await script.run(deadline_ms)
            unseen, samples = getattr(sensor, "unseen", 0), getattr(sensor, "samples", 0)
            if unseen:
                progress(f"{unseen} of {samples} touch samples: the touch camera did not "
                         "see the finger")
            summary.video_fps = {"a_to_b": b.remote.mean_fps(), "b_to_a": a.remote.mean_fps()}
        finally:
            for view_task in view_tasks:
                view_task.cancel()
            if view is not None:
                await view.stop()
            await regions.close()
            for peer in (a, b):
                await peer.close()
            for task in tasks:
                with contextlib.suppress(asyncio.CancelledError):
                    await asyncio.wait_for(task, 10)
            await wearer.close()
        summary.activations = b.stats.activations
        summary.jacket_ack_ms = list(b.stats.ack_ms)
        summary.dropped_messages = a.stats.dropped_total + b.stats.dropped_total
        summary.errors = a.stats.errors + b.stats.errors
        summary.missed = [f"{box:02d}" for box in options.boxes
                          if summary.hits[f"{box:02d}"] == 0]
    finally:
        await runner.cleanup()
        restore_ice_addresses()
        pool.shutdown(wait=True)
    data = summary.to_dict()
    if options.as_json:
        print(json.dumps(data, separators=(",", ":")), file=out, flush=True)
    else:
        acks = data["jacket_ack_ms"]
        print(f"summary: {summary.touches} touches, hits {data['hits']}, "
              f"{summary.activations} activations, jacket ack p50 {acks['p50']} ms / p95 "
              f"{acks['p95']} ms, video {data['video_fps']['a_to_b']} fps A->B, "
              f"{data['video_fps']['b_to_a']} fps B->A, {summary.dropped_messages} dropped, "
              f"{summary.errors} errors", file=out, flush=True)
    return summary


def run_demo(config: Config, options: DemoOptions) -> int:
    """Exit status 0 when every scripted box was hit and every stroke ran and stopped the
    jacket; a single failed command the next renewal repaired only shows in `errors`."""
    summary = asyncio.run(run_demo_async(config, options))
    if summary.missed:
        print(f"demo: scripted boxes never hit: {', '.join(summary.missed)}", file=sys.stderr)
        return 1
    if summary.failed_strokes:
        print(f"demo: {summary.failed_strokes} strokes did not run or did not stop the jacket",
              file=sys.stderr)
        return 1
    return 0
