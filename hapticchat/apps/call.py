"""`hapticchat call`: join a room and hold a haptic video call with the peer who joins it.

Composition only: the chat camera (`--chat-camera`: index, video file, frame folder or `demo`)
becomes the outgoing video; the remote video feeds body regions off the event loop; incoming
touches pass the wearer's policy (in `ask` mode consent is asked in the call view with `--ui`,
else on this terminal) and drive the jacket from `--jacket`. Touches of our own come from the
call view (`--ui`): the page's mouse or touch screen, and with `--touch-camera N --calib PATH`
the webcam tracker of the calibration's method (a folder: best, told the remote video as the
view shows it; a YAML file: the paper's), whose screen pixels land on the full-screen view
exactly as a click would.
Status lines go to stderr every few seconds; Ctrl-C hangs up.
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from hapticchat import clock
from hapticchat.apps.callparts import LayoutSharer, RemoteRegions
from hapticchat.apps.media import chat_source
from hapticchat.apps.wearer import open_wearer
from hapticchat.call import (
    CallPeer,
    HapticRecord,
    LocalVideo,
    WebSocketSignaling,
    restrict_ice_to_loopback,
)
from hapticchat.errors import CallError
from hapticchat.settings import CallSettings, Config

if TYPE_CHECKING:
    from hapticchat.apps.call_view import CallView
    from hapticchat.apps.camera_touch import CameraTouches
    from hapticchat.ui.server import UIServer
    from hapticchat.ui.view import LatestFrame

__all__ = ["CallOptions", "run_call"]


@dataclass(frozen=True)
class CallOptions:
    room: str
    signal_url: str
    token: str = ""
    touch_camera: str | None = None
    calib: Path | None = None
    chat_camera: str = "0"
    jacket: str = "emulator"
    duration_s: float | None = None
    loopback: bool = False
    ui: bool = False


def _status(text: str) -> None:
    print(f"call: {text}", file=sys.stderr, flush=True)


async def _ask_on_terminal() -> bool:
    if not sys.stdin.isatty():
        _status("the peer wants to touch you; no terminal to ask, so refused "
                "(set call.haptics_accept: always to accept without asking)")
        return False
    answer = await asyncio.to_thread(input, "The peer wants to send touches to your jacket. "
                                     "Accept? [y/N] ")
    return answer.strip().lower() in ("y", "yes")


async def _ask(views: list[CallView]) -> bool:
    if views:
        return await views[0].server.ask_consent("the peer")
    return await _ask_on_terminal()


class _HapticPrinter:
    """One status line per box the jacket starts, and one when it stops (not per renewal)."""

    def __init__(self) -> None:
        self._box: int | None = None

    def __call__(self, record: HapticRecord) -> None:
        if record.kind == "on" and record.box != self._box:
            self._box = record.box
            _status(f"jacket: box {record.box:02d} on at {record.intensity:.2f}, lease "
                    f"{record.lease_ms} ms" + ("" if record.acked else " (no motor there)"))
        elif record.kind in ("off", "stop") and self._box is not None:
            self._box = None
            _status("jacket: off" + (f" ({record.reason})" if record.reason else ""))


async def _run(config: Config, options: CallOptions) -> None:
    if options.touch_camera is not None and (options.calib is None or not options.ui):
        raise CallError("--touch-camera needs --calib PATH (from `hapticchat calibrate`) and "
                        "--ui (the call view is the screen your finger touches)")
    if options.loopback:
        restrict_ice_to_loopback()
    settings = CallSettings(**{**config.call.__dict__, "signal_url": options.signal_url,
                               "room": options.room, "token": options.token})
    video = LocalVideo(chat_source(options.chat_camera, width_px=settings.video_width_px,
                                   height_px=settings.video_height_px, fps=settings.video_fps),
                       width_px=settings.video_width_px, height_px=settings.video_height_px,
                       fps=settings.video_fps)
    wearer = await open_wearer(options.jacket, config)
    views: list[CallView] = []  # the call view, once it runs, asks for consent on screen
    peer = CallPeer(lambda: WebSocketSignaling(settings.signal_url, settings.room,
                                               settings.token),
                    settings, video=video, sink=wearer.sink if wearer.present else None,
                    caps=wearer.caps, layout=wearer.layout_name, boxes=wearer.boxes,
                    ask_consent=lambda: _ask(views), on_haptic=_HapticPrinter(), name="call")
    task = asyncio.create_task(peer.run())
    regions = RemoteRegions(peer, config.body)
    regions.start()
    # A browser toucher has no face detector: tell it where our own boxes are.
    sharer = LayoutSharer(peer, video, config.body)
    sharer.start()
    started_ms = clock.now_ms()
    _status(f"joining room {settings.room!r} at {settings.signal_url}")
    view_tasks: list[asyncio.Task[None]] = []
    view = None
    if options.ui:
        from hapticchat.apps.call_ui import serve_call_view

        view, view_tasks = await serve_call_view(config, peer)
        views.append(view)
        _status(f"call view at {view.server.url}")
    camera = None
    if options.touch_camera is not None and options.calib is not None and view is not None:
        camera, method = _camera_touches(config, options.touch_camera, options.calib,
                                         view.server, view.frames)
        camera.start()
        _status(f"touch camera {options.touch_camera}: touches from the tracker ({method})")
    try:
        was_connected = False
        while not task.done():
            await asyncio.sleep(0.25 if not was_connected else 5.0)
            if options.duration_s is not None and (
                    clock.now_ms() - started_ms > options.duration_s * 1000):
                break
            if peer.connected.is_set():
                layout = regions.layout
                hello = peer.remote_hello
                _status(f"in a call: video in {peer.remote.fps():.1f} fps; "
                        f"{'face + ' + str(len(layout.boxes)) + ' boxes' if layout else 'no face'}"
                        f"; peer's jacket {'present' if hello and hello.jacket else 'absent'}"
                        f", consent {hello.consent if hello else '?'}")
                was_connected = True
            elif peer.waiting.is_set() and was_connected:
                _status("the call ended; waiting in the room for the next one")
                was_connected = False
        if task.done():
            task.result()  # a refusal on join: one clear line
    finally:
        if camera is not None:
            await camera.stop()
        for view_task in view_tasks:
            view_task.cancel()
        if view is not None:
            await view.stop()
        await sharer.close()
        await regions.close()
        await peer.close()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await asyncio.wait_for(task, 10)
        await video.close()
        await wearer.close()


def _camera_touches(config: Config, spec: str, calib: Path, server: UIServer,
                    shown: LatestFrame | None) -> tuple[CameraTouches, str]:
    """Webcam -> tracker -> touch events on the call view (and its bumped-camera warning);
    also the method that runs (the calibration's: a folder is best, a YAML file paper).

    `shown` is the view's frames: the best tracker is told each camera frame what the screen
    shows (the latest remote frame, letterboxed as the page draws it)."""
    from hapticchat.apps.calibration_store import load_tracker
    from hapticchat.apps.camera_touch import (
        CameraTouches,
        ViewOnScreen,
        border_warning,
        ui_touch_sink,
    )
    from hapticchat.apps.touch_camera import open_touch_camera

    loaded = load_tracker(calib, config.tracker)
    note = loaded.note(config.tracker.method)
    if note is not None:
        _status(note)
    displayed = None
    if shown is not None and loaded.method == "best":
        displayed = ViewOnScreen(shown, config.screen)
    touches = CameraTouches(open_touch_camera(config, spec), loaded.tracker,
                            ui_touch_sink(server, config.screen),
                            on_frame=border_warning(server, loaded.border_v_px),
                            displayed=displayed)
    return touches, loaded.method


def run_call(config: Config, options: CallOptions) -> int:
    with contextlib.suppress(KeyboardInterrupt):
        asyncio.run(_run(config, options))
    return 0
