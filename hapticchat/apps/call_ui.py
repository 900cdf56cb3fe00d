"""`hapticchat call --ui`: the call view wired to a `CallPeer`.

Three small loops on the event loop: remote frames (polled from `peer.remote` at up to 30 fps,
converted off the loop) go into the `CallView`, which finds the body regions on each one; page
touches (box already hit on the frame that was on screen) become `peer.touch(...)` messages with
the position inside the box; the page's mute button mutes the wearer's jacket and the status bar
follows the call.
"""

from __future__ import annotations

import asyncio

from hapticchat import clock
from hapticchat.apps.call_view import CallView
from hapticchat.call import CallPeer
from hapticchat.settings import Config

__all__ = ["serve_call_view"]


async def _frames(view: CallView, peer: CallPeer) -> None:
    seen = -1
    while True:
        await asyncio.sleep(1.0 / 30.0)
        remote = peer.remote
        if remote.frames == seen:
            continue
        seen = remote.frames
        image = await asyncio.to_thread(remote.image)
        if image is not None:
            view.submit(image, clock.now_ms())


async def _touches(view: CallView, peer: CallPeer) -> None:
    while True:
        touch = await view.touches.get()
        if touch.frame is None:
            continue
        hit = touch.hit
        peer.touch(touch.phase, touch.box, touch.frame.fx, touch.frame.fy,
                   bx=0.5 if hit is None else hit.u_in_box,
                   by=0.5 if hit is None else hit.v_in_box)


async def _controls(view: CallView, peer: CallPeer) -> None:
    while True:
        event = await view.controls.get()
        if event.name == "mute":
            await peer.set_muted(bool(event.value))


async def _status(view: CallView, peer: CallPeer) -> None:
    while True:
        hello = peer.remote_hello
        view.server.set_status(
            call="connected" if peer.connected.is_set() else "waiting",
            peer="peer" if hello is not None else "",
            jacket=("peer's jacket present" if hello and hello.jacket else "peer has no jacket")
            if hello is not None else "")
        await asyncio.sleep(1.0)


async def serve_call_view(config: Config, peer: CallPeer) -> tuple[CallView, list[
        asyncio.Task[None]]]:
    """Start the call view for `peer`; returns it and the tasks to cancel on hang-up."""
    view = CallView(config.ui, config.body)
    await view.start()
    tasks = [asyncio.create_task(loop(view, peer), name=f"call-view-{loop.__name__}")
             for loop in (_frames, _touches, _controls, _status)]
    return view, tasks
