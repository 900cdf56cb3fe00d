"""The jacket emulator on real transports: a pseudo-terminal and a TCP socket.

`PtyEmulator` opens a pty in raw mode and serves the emulator on its master side; the driver
opens the stable path `path` (a symlink to the current `/dev/pts/N`) like any serial device.
Output is paced at the baud rate's byte time (10 bits per byte, 8N1) and input is handled when
its last byte would have arrived, so round trips measured over it are what a 115200-baud UART
allows, not what a pty allows. `unplug()` closes the pty and removes the link (the driver's
reads fail with EIO and reopening finds nothing), `replug()` makes a new pty behind the same
path and boots the device. `TcpEmulator` serves one client at a time on
`socket://127.0.0.1:PORT`. Both run one thread and stop with `close()`.
"""

from __future__ import annotations

import contextlib
import os
import select
import socket
import tempfile
import threading
import time
import tty
from pathlib import Path

from firmware_protocol import ResetCause

from .emulator import JacketEmulator

__all__ = ["PtyEmulator", "TcpEmulator"]


class _Pacer:
    """A serial line in one direction: when its last queued byte has gone out."""

    def __init__(self, baud: int | None) -> None:
        self.byte_s = 10.0 / baud if baud else 0.0
        self.free_at = 0.0

    def wait(self, nbytes: int) -> None:
        if not self.byte_s:
            return
        self.free_at = max(time.monotonic(), self.free_at) + nbytes * self.byte_s
        delay = self.free_at - time.monotonic()
        if delay > 0:
            time.sleep(delay)


class PtyEmulator:
    """The emulator behind a pty; `path` is what the driver opens."""

    def __init__(self, emulator: JacketEmulator, *, baud: int | None = 115200,
                 link_dir: str | Path | None = None) -> None:
        self.emulator = emulator
        self.baud = baud
        self._dir = Path(link_dir) if link_dir else Path(tempfile.mkdtemp(prefix="hapticchat-"))
        self.path = str(self._dir / "jacket")
        self._master = -1
        self._slave = -1
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._rx_line = _Pacer(baud)
        self._tx_line = _Pacer(baud)
        self.start()

    @property
    def pts(self) -> str:
        """The current `/dev/pts/N` behind `path`."""
        return os.ttyname(self._slave)

    def start(self) -> None:
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        tmp = self.path + ".new"
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        os.symlink(os.ttyname(self._slave), tmp)
        os.replace(tmp, self.path)
        self.emulator.start_ticker()
        self._send(self.emulator.boot(ResetCause.POWER_ON))
        self._stop.clear()
        self._thread = threading.Thread(target=self._serve, name="jacket-pty", daemon=True)
        self._thread.start()

    def unplug(self) -> None:
        """Pull the cable: the pty goes away, the device loses power."""
        self._halt()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        self.emulator.unplug()

    def replug(self) -> None:
        """Plug it back: a new pty behind the same `path`, the device boots."""
        self.emulator.plugged = True
        self.start()

    def close(self) -> None:
        self._halt()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        with contextlib.suppress(OSError):
            self._dir.rmdir()
        self.emulator.stop_ticker()

    def _halt(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)
            self._thread = None
        for fd in (self._master, self._slave):
            if fd >= 0:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._master = self._slave = -1

    def _serve(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], 0.05)
            if not ready:
                continue
            try:
                data = os.read(self._master, 4096)
            except BlockingIOError:
                continue
            except OSError:  # EIO: nobody has the slave open (we keep it open, so rare)
                time.sleep(0.01)
                continue
            self._rx_line.wait(len(data))
            self._send(self.emulator.receive(data))

    def _send(self, reply: bytes) -> None:
        if not reply:
            return
        self._tx_line.wait(len(reply))
        with contextlib.suppress(BlockingIOError, OSError):  # a full pty drops, as a UART
            os.write(self._master, reply)


class TcpEmulator:
    """The emulator on a loopback TCP port, one client at a time; `url` is socket://…"""

    def __init__(self, emulator: JacketEmulator, port: int = 0, *,
                 baud: int | None = None) -> None:
        self.emulator = emulator
        self._server = socket.create_server(("127.0.0.1", port))
        self.port = self._server.getsockname()[1]
        self.url = f"socket://127.0.0.1:{self.port}"
        self._stop = threading.Event()
        self._line = _Pacer(baud)
        emulator.start_ticker()
        emulator.boot(ResetCause.POWER_ON)
        self._thread = threading.Thread(target=self._serve, name="jacket-tcp", daemon=True)
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self._server.close()
        self.emulator.stop_ticker()

    def _serve(self) -> None:
        self._server.settimeout(0.1)
        while not self._stop.is_set():
            try:
                client, _ = self._server.accept()
            except TimeoutError:
                continue
            with client:
                client.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                client.settimeout(0.1)
                self._serve_client(client)

    def _serve_client(self, client: socket.socket) -> None:
        while not self._stop.is_set():
            try:
                data = client.recv(4096)
            except TimeoutError:
                continue
            except OSError:
                return
            if not data:
                return
            reply = self.emulator.receive(data)
            if reply:
                self._line.wait(len(reply))
                try:
                    client.sendall(reply)
                except OSError:
                    return
