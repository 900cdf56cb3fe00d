"""The jacket driver: `HostLink` on a real port, run by threads, awaited from asyncio.

One engine thread owns the port and the `HostLink`; a reader thread per opened port blocks in
`read()` and hands bytes (stamped with their arrival time) to the engine through a queue, so
the asyncio loop never blocks: `play`/`stop` put a request in the queue and await a future the
engine resolves with `loop.call_soon_threadsafe`. The engine waits until the link's next
deadline (retransmission, PING, lease renewal), so timing does not depend on the event loop.
On an I/O error or a silent device it closes the port, fails what was in flight and queued
(reported to the caller as a `CommandResult`, never dropped), and reopens with backoff until
`close()`. `JacketDriver.open(url, settings)` raises `JacketError` for a port that cannot be
opened or a device that sends no HELLO; later losses only reconnect.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import logging
import queue
import threading
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from firmware_protocol import ALL_MOTORS, DeviceConfig, Hello, MotorIntensity, Play, Status, Stop
from hapticchat import clock
from hapticchat.errors import JacketError
from hapticchat.settings import JacketSettings

from .emulator import JacketEmulator
from .link import (
    CommandDone,
    CommandResult,
    Connected,
    DeviceRebooted,
    HandshakeFailed,
    HoldFailed,
    HostLink,
    LinkEvent,
    LinkLost,
    LinkStats,
    LinkTiming,
    StatusReceived,
)
from .pipe import EmulatorPort, SerialLike
from .ports import find_board, open_serial

__all__ = ["JacketDriver", "JacketInfo", "timing_from_settings"]

log = logging.getLogger(__name__)

PortFactory = Callable[[], SerialLike]
_READ_TIMEOUT_S = 0.05
_BACKOFF_S = (0.1, 0.2, 0.5, 1.0, 2.0)


@dataclass(frozen=True)
class JacketInfo:
    """A snapshot of the link (`JacketDriver.info()`)."""

    url: str
    state: str
    hello: Hello | None
    stats: LinkStats
    reconnects: int
    last_error: str


def timing_from_settings(settings: JacketSettings) -> LinkTiming:
    return LinkTiming(
        ack_timeout_ms=float(settings.ack_timeout_ms),
        tries=settings.retries,
        hello_timeout_ms=float(settings.hello_timeout_ms),
        ping_interval_ms=min(150.0, settings.link_watchdog_ms / 3),
        silence_ms=2.0 * settings.link_watchdog_ms,
    )


class JacketDriver:
    """The jacket link; make one with `await JacketDriver.open(...)`."""

    def __init__(self, port_factory: PortFactory, *, url: str, timing: LinkTiming,
                 baud: int = 115200, emulator: JacketEmulator | None = None,
                 on_event: Callable[[LinkEvent], None] | None = None) -> None:
        self.url = url
        self.baud = baud
        self.emulator = emulator
        self.on_event = on_event
        self._factory = port_factory
        self._link = HostLink(timing)
        self._inbox: queue.SimpleQueue[tuple[Any, ...]] = queue.SimpleQueue()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._futures: dict[int, asyncio.Future[Any]] = {}
        self._port: SerialLike | None = None
        self._generation = 0
        self._reader: threading.Thread | None = None
        self._engine: threading.Thread | None = None
        self._opened: asyncio.Future[Hello] | None = None
        self._ever_connected = False
        self._closing = False
        self._reopen_at_ms: float | None = None
        self._backoff = 0
        self.reconnects = 0
        self.last_error = ""

    # -- opening ----------------------------------------------------------------------------

    @classmethod
    async def open(cls, url: str | None = None, settings: JacketSettings | None = None, *,
                   timing: LinkTiming | None = None, emulator: JacketEmulator | None = None,
                   on_event: Callable[[LinkEvent], None] | None = None) -> JacketDriver:
        """Open `url` (default `settings.port`) and wait for the device's HELLO.

        `url` is a pyserial URL or path, `auto` (a known USB board) or `emulator` (an
        in-process jacket emulator, `driver.emulator`, or the one passed in).
        """
        settings = settings or JacketSettings()
        url = url or settings.port
        timing = timing or timing_from_settings(settings)
        factory: PortFactory
        if url == "emulator":
            emulator = emulator or JacketEmulator(DeviceConfig())
            emulator.start_ticker()
            emu = emulator
            factory = lambda: EmulatorPort(emu, timeout=_READ_TIMEOUT_S)  # noqa: E731
        elif url == "auto":
            factory = lambda: open_serial(find_board(), settings.baud)  # noqa: E731
        elif url == "none":
            raise JacketError("jacket.port is none: no jacket is configured")
        else:
            factory = lambda: open_serial(url, settings.baud)  # noqa: E731
        driver = cls(factory, url=url, timing=timing, baud=settings.baud, emulator=emulator,
                     on_event=on_event)
        await driver.start()
        return driver

    async def start(self) -> Hello:
        """Start the threads, open the port and wait for HELLO (JacketError on failure)."""
        self._loop = asyncio.get_running_loop()
        self._opened = self._loop.create_future()
        self._engine = threading.Thread(target=self._run, name="jacket-engine", daemon=True)
        self._engine.start()
        try:
            return await self._opened
        except BaseException:
            await self.close()
            raise

    # -- the asyncio API --------------------------------------------------------------------

    @property
    def hello(self) -> Hello | None:
        return self._link.hello

    @property
    def connected(self) -> bool:
        return self._link.state.value == "ready"

    async def play(self, pairs: Sequence[MotorIntensity] | Mapping[int, int],
                   lease_ms: int) -> CommandResult:
        """Run motors (motor -> intensity 0..255) for `lease_ms`; the ACK/NAK/failure."""
        if isinstance(pairs, Mapping):
            pairs = [MotorIntensity(m, v) for m, v in pairs.items()]
        return await self._command(Play(min(lease_ms, 0xFFFF), tuple(pairs)))

    async def stop(self, motor: int | None = None) -> CommandResult:
        """Stop one motor, or every motor (None)."""
        return await self._command(Stop(ALL_MOTORS if motor is None else motor))

    async def status(self, timeout_s: float = 0.5) -> Status:
        """The device's STATUS (uptime, running motors, counters)."""
        future = self._future()
        self._inbox.put(("status", future))
        try:
            result: Status = await asyncio.wait_for(future, timeout_s)
        except TimeoutError as exc:
            raise JacketError(f"no STATUS from the jacket at {self.url}") from exc
        return result

    def hold(self, key: Hashable, levels: Mapping[int, int], lease_ms: int) -> None:
        """Keep `levels` running (renewed before each lease ends) until `release(key)`."""
        self._inbox.put(("hold", key, dict(levels), lease_ms))

    def release(self, key: Hashable) -> None:
        self._inbox.put(("release", key))

    def stop_all(self) -> None:
        """Drop every hold and queued command and stop every motor now."""
        self._inbox.put(("stop_all",))

    def info(self) -> JacketInfo:
        link = self._link
        return JacketInfo(self.url, link.state.value, link.hello, dataclasses.replace(link.stats),
                          self.reconnects, self.last_error)

    async def close(self) -> None:
        """Stop every motor (if connected), close the port and end the threads."""
        engine = self._engine
        if engine is not None and not self._closing:
            if self.connected:
                with contextlib.suppress(JacketError):
                    await asyncio.wait_for(self.stop(), 0.5)
            self._inbox.put(("close",))
        if engine is not None and engine.is_alive():
            await asyncio.get_running_loop().run_in_executor(None, engine.join, 2.0)
        if self.emulator is not None and self.url == "emulator":
            self.emulator.stop_ticker()

    async def _command(self, command: Play | Stop) -> CommandResult:
        future = self._future()
        self._inbox.put(("submit", command, future, clock.now_ms()))
        result: CommandResult = await future
        return result

    def _future(self) -> asyncio.Future[Any]:
        if self._loop is None or self._closing:
            raise JacketError("the jacket driver is closed")
        return self._loop.create_future()

    # -- the engine thread ------------------------------------------------------------------

    def _run(self) -> None:
        try:
            self._open_port()
            while not self._closing:
                now = clock.now_ms()
                deadlines = [d for d in (self._link.next_deadline_ms(), self._reopen_at_ms)
                             if d is not None]
                wait_s = min([0.5, *((d - now) / 1000.0 for d in deadlines)])
                try:
                    item = self._inbox.get(timeout=max(wait_s, 0.0))
                    while True:
                        self._handle(item)
                        item = self._inbox.get_nowait()
                except queue.Empty:
                    pass
                if self._closing:
                    break
                now = clock.now_ms()
                if self._reopen_at_ms is not None and now >= self._reopen_at_ms:
                    self._open_port()
                self._link.poll(now)
                self._pump()
        except Exception as exc:  # a bug: fail loudly to whoever waits
            log.exception("jacket engine failed")
            self._fail_opened(JacketError(f"jacket driver failed: {exc}"))
        finally:
            self._closing = True
            self._fail_opened(JacketError(f"jacket driver for {self.url} closed"))
            self._link.lose("driver closed")
            self._pump()
            self._close_port()

    def _handle(self, item: tuple[Any, ...]) -> None:
        kind, now = item[0], clock.now_ms()
        link = self._link
        if kind == "rx":
            if item[1] == self._generation:
                link.receive(item[2], item[3])
        elif kind == "err":
            if item[1] == self._generation:
                self._lost(f"port error: {item[2]}")
        elif kind == "submit":
            self._futures[link.submit(item[1], now, issued_ms=item[3])] = item[2]
        elif kind == "status":
            self._futures[link.request_status(now)] = item[1]
        elif kind == "hold":
            link.hold(item[1], item[2], item[3], now)
        elif kind == "release":
            link.release(item[1], now)
        elif kind == "stop_all":
            link.stop_all(now)
        elif kind == "close":
            self._closing = True
        self._pump()

    def _pump(self) -> None:
        data = self._link.take_output()
        if data and self._port is not None:
            try:
                self._port.write(data)
            except Exception as exc:  # pyserial raises SerialException, sockets OSError
                self._lost(f"port error: {exc}")
        for event in self._link.take_events():
            self._on_link_event(event)

    def _on_link_event(self, event: LinkEvent) -> None:
        if isinstance(event, CommandDone):
            self._resolve(self._futures.pop(event.ticket, None), event.result)
            return
        if isinstance(event, StatusReceived):
            self._resolve(self._futures.pop(event.ticket, None), event.status)
            return
        if isinstance(event, Connected):
            self._backoff = 0
            self.last_error = ""
            if not self._ever_connected:
                self._ever_connected = True
                self._resolve(self._opened, event.hello)
            else:
                log.info("jacket %s reconnected", self.url)
        elif isinstance(event, HandshakeFailed):
            message = (f"no HELLO from the jacket at {self.url} within "
                       f"{self._link.timing.hello_timeout_ms:.0f} ms: wrong baud rate "
                       f"({self.baud} expected) or not the hapticchat jacket firmware")
            if not self._ever_connected:
                self._fail_opened(JacketError(message))
                self._closing = True
            else:
                self._lost(message)
        elif isinstance(event, LinkLost):
            if not self._closing:
                log.warning("jacket %s: link lost (%s); reconnecting", self.url, event.reason)
            if self._port is not None:
                self._lost(event.reason)
        elif isinstance(event, HoldFailed):
            log.warning("jacket %s: %s", self.url, event.result.describe())
        elif isinstance(event, DeviceRebooted):
            log.warning("jacket %s rebooted (reset cause 0x%02x)", self.url,
                        event.hello.reset_cause)
        self._notify(event)

    def _notify(self, event: LinkEvent) -> None:
        if self.on_event is not None and self._loop is not None:
            with contextlib.suppress(RuntimeError):
                self._loop.call_soon_threadsafe(self.on_event, event)

    def _resolve(self, future: asyncio.Future[Any] | None, value: Any) -> None:
        if future is not None and self._loop is not None:
            with contextlib.suppress(RuntimeError):  # the loop is gone: nobody waits
                self._loop.call_soon_threadsafe(_set_result, future, value)

    def _fail_opened(self, exc: BaseException) -> None:
        if self._opened is not None and self._loop is not None:
            with contextlib.suppress(RuntimeError):
                self._loop.call_soon_threadsafe(_set_exception, self._opened, exc)

    # -- the port ---------------------------------------------------------------------------

    def _open_port(self) -> None:
        self._reopen_at_ms = None
        try:
            port = self._factory()
        except JacketError as exc:
            if not self._ever_connected:
                self._fail_opened(exc)
                self._closing = True
                return
            self.last_error = str(exc)
            self._schedule_reopen()
            return
        except Exception as exc:  # a custom factory's own error
            if not self._ever_connected:
                self._fail_opened(JacketError(f"cannot open jacket port {self.url}: {exc}"))
                self._closing = True
                return
            self.last_error = str(exc)
            self._schedule_reopen()
            return
        self._port = port
        self._generation += 1
        if self._ever_connected:
            self.reconnects += 1
        reader = threading.Thread(target=self._read_loop, args=(port, self._generation),
                                  name="jacket-reader", daemon=True)
        self._reader = reader
        reader.start()
        self._link.start(clock.now_ms())
        self._pump()

    def _read_loop(self, port: SerialLike, generation: int) -> None:
        while generation == self._generation and not self._closing:
            try:
                data = port.read(port.in_waiting or 1)
            except Exception as exc:
                if generation == self._generation and not self._closing:
                    self._inbox.put(("err", generation, exc))
                return
            if data:
                self._inbox.put(("rx", generation, data, clock.now_ms()))

    def _lost(self, reason: str) -> None:
        self.last_error = reason
        self._link.lose(reason)
        self._close_port()
        self._schedule_reopen()
        for event in self._link.take_events():
            self._on_link_event(event)

    def _schedule_reopen(self) -> None:
        delay_s = _BACKOFF_S[min(self._backoff, len(_BACKOFF_S) - 1)]
        self._backoff += 1
        self._reopen_at_ms = clock.now_ms() + delay_s * 1000.0

    def _close_port(self) -> None:
        port, self._port = self._port, None
        self._generation += 1  # the old reader's bytes and errors are ignored from now on
        if port is None:
            return
        cancel = getattr(port, "cancel_read", None)
        with contextlib.suppress(Exception):
            if cancel is not None:
                cancel()
            port.close()
        reader, self._reader = self._reader, None
        if reader is not None and reader is not threading.current_thread():
            reader.join(timeout=1.0)


def _set_result(future: asyncio.Future[Any], value: Any) -> None:
    if not future.done():
        future.set_result(value)


def _set_exception(future: asyncio.Future[Any], exc: BaseException) -> None:
    if not future.done():
        future.set_exception(exc)
