"""One side of a call: the aiortc peer connection, its data channel and the haptics path.

`CallPeer.run()` joins a room through a `Signaling` (a factory gives a fresh one per stay),
makes or answers the offer the server asks for (complete SDP, VP8 video both ways, the
negotiated `haptics` channel with id 0), and when the call ends for any reason (bye, the peer
left, ICE/DTLS failure, the data channel closed) stops the jacket, closes the connection and
joins the room again to wait for the next call. As toucher it sends `touch` samples and renews a
held touch every `touch_renew_ms`; as wearer it validates every incoming message (size, schema,
rate), applies `HapticsPolicy` and feeds a `HapticSink` through one ordered worker, and stops the
jacket when a held touch is not renewed within `touch_watchdog_ms`.
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import logging
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Literal

from aiortc import (
    RTCConfiguration,
    RTCDataChannel,
    RTCIceServer,
    RTCPeerConnection,
    RTCRtpSender,
    RTCSessionDescription,
)
from aiortc.mediastreams import MediaStreamTrack

from hapticchat import clock
from hapticchat.call.client import Signaling
from hapticchat.call.media import LocalVideo, RemoteVideo
from hapticchat.call.messages import SignalMessage
from hapticchat.call.policy import (
    Activate,
    HapticsCaps,
    HapticSink,
    HapticsPolicy,
    PolicyAction,
    RateLimiter,
    Release,
    StopAll,
)
from hapticchat.call.schema import (
    Hello,
    LayoutBox,
    LayoutShare,
    MessageError,
    Phase,
    Stop,
    Touch,
    decode,
    encode,
)
from hapticchat.errors import HapticChatError, SignalingError
from hapticchat.settings import CallSettings

__all__ = ["CallPeer", "HapticRecord", "PeerStats"]

log = logging.getLogger(__name__)

CHANNEL_LABEL = "haptics"
CHANNEL_ID = 0
# An offer/answer that does not connect by then (the peer vanished mid-setup) is given up.
SETUP_TIMEOUT_MS = 15_000
# aiortc's `close()` waits for a close already begun, and one begun by a task that was then
# cancelled (every task is, when the event loop shuts down) never ends: the wait is bounded.
CLOSE_TIMEOUT_S = 3.0


@dataclass(frozen=True)
class HapticRecord:
    """What the wearer's jacket did for one action (for printing and the bench)."""

    kind: Literal["on", "off", "stop"]
    box: int
    intensity: float = 0.0
    lease_ms: int = 0
    ack_ms: float = 0.0  # touch stamp -> jacket ACK (one machine's monotonic clock)
    reason: str = ""
    acked: bool = False  # the jacket acknowledged it (False: the box has no motors)


@dataclass
class PeerStats:
    calls: int = 0
    messages_in: int = 0
    touches_sent: int = 0
    activations: int = 0
    errors: int = 0
    dropped: collections.Counter[str] = field(default_factory=collections.Counter)
    ack_ms: list[float] = field(default_factory=list)

    @property
    def dropped_total(self) -> int:
        return sum(self.dropped.values())


@dataclass
class _Call:
    pc: RTCPeerConnection
    channel: RTCDataChannel
    ended: asyncio.Event = field(default_factory=asyncio.Event)
    reason: str = ""
    tasks: list[asyncio.Task[None]] = field(default_factory=list)

    def end(self, reason: str) -> None:
        if not self.ended.is_set():
            self.reason = reason
            self.ended.set()


class CallPeer:
    """A call participant: toucher, wearer, or both."""

    def __init__(self, signaling: Callable[[], Signaling], settings: CallSettings, *,
                 video: LocalVideo | None = None, sink: HapticSink | None = None,
                 caps: HapticsCaps | None = None, layout: str = "",
                 boxes: tuple[int, ...] = (),
                 ask_consent: Callable[[], Awaitable[bool]] | None = None,
                 on_haptic: Callable[[HapticRecord], None] | None = None,
                 name: str = "peer") -> None:
        self._signaling_factory = signaling
        self.settings = settings
        self.video = video
        self.sink = sink
        self.policy = HapticsPolicy(settings.haptics_accept, caps or HapticsCaps())
        self.layout = layout
        self.boxes = boxes
        self._ask_consent = ask_consent
        self._on_haptic = on_haptic
        self.name = name
        self.stats = PeerStats()
        self.remote = RemoteVideo()
        self.remote_hello: Hello | None = None
        self.remote_layout: LayoutShare | None = None
        self.connected = asyncio.Event()
        self.waiting = asyncio.Event()
        self._call: _Call | None = None
        self._limiter = RateLimiter(settings.haptics_max_rate_hz, settings.haptics_burst)
        self._actions: asyncio.Queue[PolicyAction] = asyncio.Queue()
        self._seq = 0
        self._held: Touch | None = None
        self._asking = False
        self._closing = False
        self._closed = asyncio.Event()
        self._started = asyncio.Event()
        self._last_drop_log_ms = -1e12
        self._worker: asyncio.Task[None] | None = None

    # --- lifecycle ---------------------------------------------------------------------------

    async def run(self) -> None:
        """Stay in the room, one call after another, until `close()`.

        A refusal when joining (bad token, full room) is raised as `SignalingError`; a call
        that ends for any other reason is followed by a new join.
        """
        worker = asyncio.create_task(self._sink_worker(), name=f"{self.name}-sink")
        self._worker = worker
        try:
            while not self._closing:
                signaling = self._signaling_factory()
                try:
                    # A refusal on join (bad token, full room, no server) ends run().
                    await signaling.connect()
                    self.waiting.set()
                    await self._stay(signaling)
                except SignalingError as exc:
                    if not self.waiting.is_set():
                        raise
                    log.warning("%s: %s; joining again", self.name, exc)
                finally:
                    self.waiting.clear()
                    await signaling.close()
                if not self._closing:
                    await asyncio.sleep(self.settings.rejoin_delay_ms / 1000.0)
        finally:
            await self._stop_jacket("peer closed")
            await self._drain_actions()
            worker.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await worker

    async def close(self) -> None:
        """Leave the call and the room; `run()` returns."""
        self._closing = True
        self._closed.set()

    async def _stay(self, signaling: Signaling) -> None:
        """One stay in the room: wait for a call, run it, return when it ends."""
        self._started.clear()
        reader = asyncio.create_task(self._signal_loop(signaling), name=f"{self.name}-signal")
        waits = [asyncio.create_task(self._started.wait()),
                 asyncio.create_task(self._closed.wait())]
        try:
            await asyncio.wait({reader, *waits}, return_when=asyncio.FIRST_COMPLETED)
            call = self._call
            if call is None:
                return
            waits.append(asyncio.create_task(call.ended.wait()))
            await asyncio.wait({reader, *waits[1:]}, return_when=asyncio.FIRST_COMPLETED)
            if self._closed.is_set():
                call.end("closed")
            if reader.done() and not call.ended.is_set():
                exc = reader.exception()
                call.end(f"signaling lost ({exc})" if exc else "peer left")
            if call.reason not in ("bye", "peer left") and not reader.done():
                with contextlib.suppress(SignalingError):
                    await signaling.send(SignalMessage("bye", reason=call.reason))
            await self._end_call(call)
        finally:
            for task in (reader, *waits):
                task.cancel()
            for task in (reader, *waits):
                # Its failure (signaling lost, an SDP the peer got wrong) already ended the call.
                with contextlib.suppress(asyncio.CancelledError, Exception):
                    await task
            if self._call is not None:  # cancelled mid-call: still close the connection
                self._call.end("cancelled")
                await self._end_call(self._call)

    async def _signal_loop(self, signaling: Signaling) -> None:
        while True:
            message = await signaling.receive()
            if message.type == "start":
                self.waiting.clear()
                call = self._new_call()
                if message.role == "offer":
                    await call.pc.setLocalDescription(await call.pc.createOffer())
                    await signaling.send(SignalMessage("offer", sdp=call.pc.localDescription.sdp))
            elif message.type == "offer" and self._call is not None:
                pc = self._call.pc
                await pc.setRemoteDescription(RTCSessionDescription(message.sdp, "offer"))
                await pc.setLocalDescription(await pc.createAnswer())
                await signaling.send(SignalMessage("answer", sdp=pc.localDescription.sdp))
            elif message.type == "answer" and self._call is not None:
                await self._call.pc.setRemoteDescription(
                    RTCSessionDescription(message.sdp, "answer"))
            elif message.type in ("bye", "peer-left"):
                if self._call is not None:
                    self._call.end("bye" if message.type == "bye" else "peer left")
                return

    def _new_call(self) -> _Call:
        servers = [RTCIceServer(urls=url) for url in self.settings.ice_servers]
        pc = RTCPeerConnection(RTCConfiguration(iceServers=servers))
        channel = pc.createDataChannel(CHANNEL_LABEL, negotiated=True, id=CHANNEL_ID,
                                       ordered=True)
        call = _Call(pc, channel)
        self._call = call
        self.remote = RemoteVideo()
        self.remote_hello = None
        self.remote_layout = None
        self.stats.calls += 1
        self.policy.reset("new call")

        @pc.on("connectionstatechange")
        async def on_state() -> None:
            log.debug("%s: connection %s", self.name, pc.connectionState)
            if pc.connectionState == "connected":
                self.connected.set()
            elif pc.connectionState in ("failed", "closed"):
                call.end(f"connection {pc.connectionState}")

        @pc.on("track")
        def on_track(track: MediaStreamTrack) -> None:
            if track.kind == "video":
                call.tasks.append(asyncio.create_task(self.remote.drain(track)))

        @channel.on("open")
        def on_open() -> None:
            self._send(Hello(jacket=self.sink is not None, layout=self.layout, boxes=self.boxes,
                             max_intensity=self.policy.caps.max_intensity,
                             max_lease_ms=self.policy.caps.max_lease_ms,
                             consent=self.policy.consent))

        @channel.on("message")
        def on_message(data: str | bytes) -> None:
            self._receive(data)

        @channel.on("close")
        def on_close() -> None:
            call.end("data channel closed")

        call.tasks.append(asyncio.create_task(self._watchdog(call)))
        call.tasks.append(asyncio.create_task(self._renewer(call)))
        self._add_video(pc)
        self._started.set()
        return call

    def _add_video(self, pc: RTCPeerConnection) -> None:
        # Both roles add the transceiver up front; the answerer's is matched to the offer's
        # video section. VP8 only (plus its retransmissions): the one codec both ends have.
        transceiver = (pc.addTransceiver(self.video.track(), direction="sendrecv")
                       if self.video is not None
                       else pc.addTransceiver("video", direction="recvonly"))
        transceiver.setCodecPreferences([c for c in RTCRtpSender.getCapabilities("video").codecs
                                         if c.mimeType in ("video/VP8", "video/rtx")])

    async def _end_call(self, call: _Call) -> None:
        log.info("%s: call ended (%s)", self.name, call.reason)
        self.connected.clear()
        self._held = None
        await self._stop_jacket(call.reason)
        for task in call.tasks:
            task.cancel()
        for task in call.tasks:
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await task
        try:
            await asyncio.wait_for(call.pc.close(), CLOSE_TIMEOUT_S)
        except TimeoutError:
            log.warning("%s: the connection did not close within %.0f s; left to the garbage "
                        "collector", self.name, CLOSE_TIMEOUT_S)
        self._call = None

    # --- toucher -----------------------------------------------------------------------------

    def touch(self, phase: Phase, box: int | None, fx: float, fy: float, *, bx: float = 0.5,
              by: float = 0.5, intensity: float = 1.0) -> bool:
        """Send one touch sample; a held touch is renewed until `up`. False when not in a call."""
        self._seq += 1
        message = Touch(seq=self._seq, phase=phase, box=box, fx=fx, fy=fy, bx=bx, by=by,
                        intensity=intensity, lease_ms=self.settings.touch_lease_ms,
                        t_ms=clock.now_ms())
        self._held = message if phase != "up" and box is not None else None
        sent = self._send(message)
        self.stats.touches_sent += int(sent)
        return sent

    def share_layout(self, boxes: tuple[LayoutBox, ...]) -> bool:
        """Tell the peer where our own body boxes are (for a toucher without a detector)."""
        return self._send(LayoutShare(boxes, clock.now_ms()))

    def _send(self, message: Hello | Touch | Stop | LayoutShare) -> bool:
        call = self._call
        if call is None or call.channel.readyState != "open":
            return False
        call.channel.send(encode(message))
        return True

    async def _renewer(self, call: _Call) -> None:
        while True:
            await asyncio.sleep(self.settings.touch_renew_ms / 1000.0)
            held = self._held
            if held is not None and clock.now_ms() - held.t_ms >= self.settings.touch_renew_ms:
                self.touch("move", held.box, held.fx, held.fy, bx=held.bx, by=held.by,
                           intensity=held.intensity)

    # --- wearer ------------------------------------------------------------------------------

    def _drop(self, reason: str) -> None:
        self.stats.dropped[reason] += 1
        now = clock.now_ms()
        if now - self._last_drop_log_ms >= 1000.0:
            self._last_drop_log_ms = now
            log.warning("%s: dropped incoming haptics messages (%s; totals %s)", self.name,
                        reason, dict(self.stats.dropped))

    def _receive(self, data: str | bytes) -> None:
        self.stats.messages_in += 1
        now = clock.now_ms()
        if not self._limiter.allow(now):
            self._drop("rate")
            return
        try:
            message = decode(data)
        except MessageError as exc:
            self._drop(str(exc).split(":")[0])
            return
        if isinstance(message, Hello):
            self.remote_hello = message
            return
        if isinstance(message, LayoutShare):
            self.remote_layout = message
            return
        if isinstance(message, Touch) and self.sink is None:
            self._drop("no jacket")
            return
        if isinstance(message, Touch) and self.policy.consent == "ask":
            self._start_asking()
        actions = self.policy.on_message(message, now)
        if isinstance(message, Touch) and not actions and self.policy.consent != "granted":
            self._drop(f"consent {self.policy.consent}")
        self._enqueue(actions)

    def _start_asking(self) -> None:
        if self._asking:
            return
        if self._ask_consent is None:
            self._enqueue(self.policy.deny())
            return
        self._asking = True

        async def ask(asker: Callable[[], Awaitable[bool]]) -> None:
            try:
                if await asker():
                    self.policy.grant()
                else:
                    self._enqueue(self.policy.deny())
            finally:
                self._asking = False
            self._send(Hello(jacket=self.sink is not None, layout=self.layout,
                             boxes=self.boxes, max_intensity=self.policy.caps.max_intensity,
                             max_lease_ms=self.policy.caps.max_lease_ms,
                             consent=self.policy.consent))

        if self._call is not None:
            self._call.tasks.append(asyncio.create_task(ask(self._ask_consent)))

    def _enqueue(self, actions: list[PolicyAction]) -> None:
        for action in actions:
            if isinstance(action, StopAll):
                # A stop overtakes everything still waiting: the jacket stops at once.
                while not self._actions.empty():
                    self._actions.get_nowait()
            self._actions.put_nowait(action)

    async def set_muted(self, muted: bool) -> None:
        """Mute (the jacket stops at once and touches are dropped) or unmute."""
        self._enqueue(self.policy.set_muted(muted))
        await self._drain_actions()

    async def _stop_jacket(self, reason: str) -> None:
        self._enqueue(self.policy.reset(reason))
        await self._drain_actions()

    async def _drain_actions(self) -> None:
        """Return when every queued action has been applied.

        The sink worker applies them; when it is not running (cancelled with every other task
        when the event loop shuts down) they are applied here, so the stops of a closing call
        still reach the jacket and the wait cannot hang."""
        worker = self._worker
        if worker is not None and not worker.done():
            joined = asyncio.ensure_future(self._actions.join())
            try:
                await asyncio.wait({joined, worker}, return_when=asyncio.FIRST_COMPLETED)
            finally:
                joined.cancel()
            if not worker.done():
                return          # actions queued since are the worker's, in their order
        while not self._actions.empty():
            await self._apply_logged(self._actions.get_nowait())
            self._actions.task_done()

    async def _watchdog(self, call: _Call) -> None:
        tick_s = min(0.05, self.settings.touch_watchdog_ms / 4000.0)
        setup_ends_ms = clock.now_ms() + SETUP_TIMEOUT_MS
        while True:
            await asyncio.sleep(tick_s)
            if call.pc.connectionState != "connected" and not self.connected.is_set() and (
                    clock.now_ms() > setup_ends_ms):
                call.end(f"no connection within {SETUP_TIMEOUT_MS / 1000:.0f} s")
                return
            if self.policy.expired(clock.now_ms(), self.settings.touch_watchdog_ms):
                log.info("%s: touch not renewed for %d ms: stopping the jacket", self.name,
                         self.settings.touch_watchdog_ms)
                self._enqueue(self.policy.timeout())

    async def _sink_worker(self) -> None:
        while True:
            action = await self._actions.get()
            try:
                await self._apply_logged(action)
            finally:
                self._actions.task_done()

    async def _apply_logged(self, action: PolicyAction) -> None:
        try:
            await self._apply(action)
        except HapticChatError as exc:
            self.stats.errors += 1
            log.warning("%s: jacket: %s", self.name, exc)

    async def _apply(self, action: PolicyAction) -> None:
        if self.sink is None:
            return
        if isinstance(action, Activate):
            a = action.activation
            acked = await self.sink.activate(a)
            ack_ms = clock.now_ms() - a.touch_t_ms
            if acked:
                self.stats.activations += 1
                self.stats.ack_ms.append(ack_ms)
            self._emit(HapticRecord("on", a.box, a.intensity, a.lease_ms,
                                    ack_ms if acked else 0.0, acked=acked))
        elif isinstance(action, Release):
            await self.sink.release(action.box)
            self._emit(HapticRecord("off", action.box))
        else:
            await self.sink.stop_all()
            self._emit(HapticRecord("stop", -1, reason=action.reason))

    def _emit(self, record: HapticRecord) -> None:
        if self._on_haptic is not None:
            self._on_haptic(record)
