"""Build the jacket firmware and its simavr harness, and run the real ELF on a pty.

`build_firmware()` / `build_harness()` / `build_host_library()` run make in
`firmware_protocol/firmware` and `firmware_protocol/sim` (artefacts under their git-ignored
`build/` folders) and return the file they made. `SimulatedJacket` starts `jacket_sim` on an ELF,
reads its start line for the pty path, and collects its JSON lines in a background thread:
motor pin changes (`PinEvent`, simulated us), the moments the firmware read a frame delimiter
(`rx_end_us`) or wrote one (`tx_end_us`), a simulated-time heartbeat, and "behind" reports when
the simulation could not keep up with the wall clock. The process is stopped on `close()`.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any

from ..errors import ProtocolError

__all__ = [
    "FIRMWARE_DIR",
    "SIM_DIR",
    "BuildError",
    "PinEvent",
    "SimulatedJacket",
    "SimulationError",
    "build_firmware",
    "build_harness",
    "build_host_library",
    "high_fraction",
]

SIM_DIR = Path(__file__).resolve().parent
FIRMWARE_DIR = SIM_DIR.parent / "firmware"


class BuildError(ProtocolError):
    """make failed (missing toolchain, compile error)."""


class SimulationError(ProtocolError):
    """The simulator did not start, died, or did not show what was waited for."""


@dataclass(frozen=True)
class PinEvent:
    """Motor `motor`'s pin (`pin`, e.g. "PD2") became `level` (1 = driven high) at `t_us`."""

    t_us: int
    motor: int
    pin: str
    level: int


def _make(directory: Path, *args: str) -> None:
    cmd = ["make", "-s", "-C", str(directory), *args]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, check=False, timeout=300)
    except FileNotFoundError as exc:
        raise BuildError("make not found: install make (apt-get install make)") from exc
    if done.returncode != 0:
        tail = (done.stderr or done.stdout).strip().splitlines()[-5:]
        raise BuildError(f"{' '.join(cmd)} failed: " + " | ".join(tail))


def build_firmware(variant: str = "", config: str = "") -> Path:
    """Build jacket.elf/.hex (variant "" = the release image, "hang" = the watchdog test build;
    `config` = extra -D flags for config.h); return the ELF path."""
    args = [f"VARIANT={variant}"] if variant else []
    build = FIRMWARE_DIR / "build" / (variant or "")
    if config:
        args.append(f"CONFIG={config}")
        build = FIRMWARE_DIR / "build" / ("cfg-" + (variant or "release") + "-" + _slug(config))
    args.append(f"BUILD={build}")
    _make(FIRMWARE_DIR, *args, "all")
    return build / "jacket.elf"


def build_harness() -> Path:
    """Build the simavr harness; return its executable."""
    _make(SIM_DIR)
    return SIM_DIR / "build" / "jacket_sim"


def build_host_library() -> Path:
    """Build protocol.c + device.c for the host (ctypes); return the shared library."""
    _make(FIRMWARE_DIR, "host")
    return FIRMWARE_DIR / "build" / "host" / "libjacket_host.so"


def _symbol(elf: Path, name: str) -> int | None:
    """Address of a symbol of the ELF (avr-nm), or None when it or avr-nm is missing."""
    try:
        out = subprocess.run(["avr-nm", str(elf)], capture_output=True, text=True, check=False,
                             timeout=30).stdout
    except FileNotFoundError:
        return None
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] == name:
            return int(parts[0], 16)
    return None


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text)[:60]


def high_fraction(events: Sequence[PinEvent], start_us: int, end_us: int) -> float:
    """Fraction of [start_us, end_us) that the pin of these events (one motor) was high."""
    if end_us <= start_us:
        raise ValueError("end_us must be after start_us")
    level = 0
    for event in events:
        if event.t_us > start_us:
            break
        level = event.level
    high = 0
    t = start_us
    for event in events:
        if event.t_us <= start_us:
            continue
        if event.t_us >= end_us:
            break
        if level:
            high += event.t_us - t
        t, level = event.t_us, event.level
    if level:
        high += end_us - t
    return high / (end_us - start_us)


class SimulatedJacket:
    """A running `jacket_sim` on one ELF: `port` is the pty to open at 115200 baud.

    With `pluggable=True`, `port` is a stable link to the current pty and `unplug()` /
    `replug()` pull and reinsert the USB cable of a bus-powered board (the chip loses power and
    powers on again), so a driver's reconnect can be tested on the real firmware.
    """

    def __init__(self, elf: Path, harness: Path | None = None, *, mcusr: int = 0x01,
                 pluggable: bool = False, start_timeout_s: float = 10.0) -> None:
        exe = harness or build_harness()
        if not Path(elf).is_file():
            raise SimulationError(f"firmware {elf} does not exist: build it with make")
        # --exit-on-eof: if this process dies, its pipe closes and the simulation ends too
        args = [str(exe), "--mcusr", f"{mcusr:x}", "--exit-on-eof"]
        self._link_dir: str | None = None
        if pluggable:
            self._link_dir = tempfile.mkdtemp(prefix="jacket-sim-")
            args += ["--link", os.path.join(self._link_dir, "tty")]
        heap_start = _symbol(Path(elf), "__heap_start")
        if heap_start is not None:  # the firmware paints free RAM from there: stack high-water
            args += ["--stack-from", f"{heap_start & 0xFFFF:x}"]
        # stderr to a file: nobody reads it while running, and a full pipe would stall the sim
        self._stderr = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115 (closed in close())
        self._proc = subprocess.Popen(
            [*args, str(elf)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, text=True)
        assert self._proc.stdout is not None
        self._lock = threading.Condition()
        self.pin_events: list[PinEvent] = []
        self.rx_end_us: list[int] = []
        self.tx_end_us: list[int] = []
        self.behind: list[tuple[int, int]] = []
        self.exit_info: dict[str, Any] | None = None
        self.plug_events: list[tuple[int, str]] = []  # (t_us, "unplug" | "replug")
        self._sync_sent = 0
        self._sync_seen = 0
        self.now_us = 0
        start = self._read_start(start_timeout_s)
        self.port: str = start["link"] or start["pty"]
        self.motor_pins: dict[int, str] = {m["motor"]: m["pin"] for m in start["motors"]}
        self._reader = threading.Thread(target=self._read_events, daemon=True)
        self._reader.start()

    def _read_start(self, timeout_s: float) -> dict[str, Any]:
        stdout = self._proc.stdout
        assert stdout is not None
        box: list[str] = []
        thread = threading.Thread(target=lambda: box.append(stdout.readline()), daemon=True)
        thread.start()
        thread.join(timeout_s)
        if not box or not box[0]:
            self._proc.kill()
            self._proc.wait()
            raise SimulationError(f"jacket_sim did not start: {self.stderr_text()[-300:]}")
        start: dict[str, Any] = json.loads(box[0])
        if start.get("event") != "start":
            raise SimulationError(f"jacket_sim: unexpected first line {box[0]!r}")
        return start

    def _read_events(self) -> None:
        assert self._proc.stdout is not None
        for line in self._proc.stdout:
            item = json.loads(line)
            with self._lock:
                t_us = item.get("t_us", self.now_us)
                self.now_us = max(self.now_us, t_us)
                if "motor" in item:
                    self.pin_events.append(
                        PinEvent(item["t_us"], item["motor"], item["pin"], item["level"]))
                else:
                    kind = item.get("event")
                    if kind == "rx_end":
                        self.rx_end_us.append(t_us)
                    elif kind == "tx_end":
                        self.tx_end_us.append(t_us)
                    elif kind == "behind":
                        self.behind.append((t_us, item["lag_us"]))
                    elif kind == "sync":
                        self._sync_seen = max(self._sync_seen, item["id"])
                    elif kind in ("unplug", "replug"):
                        self.plug_events.append((t_us, kind))
                    elif kind == "exit":
                        self.exit_info = item
                self._lock.notify_all()

    # -- queries ----------------------------------------------------------------------------

    def events_for(self, motor: int) -> list[PinEvent]:
        with self._lock:
            return [e for e in self.pin_events if e.motor == motor]

    def wait_for(self, predicate: Callable[[], bool], timeout_s: float, what: str) -> None:
        """Wait (wall time) until predicate() holds; it runs under the event lock."""
        deadline = time.monotonic() + timeout_s
        with self._lock:
            while not predicate():
                left = deadline - time.monotonic()
                if left <= 0 or self._proc.poll() is not None:
                    raise SimulationError(f"timed out after {timeout_s} s waiting for {what}")
                self._lock.wait(min(left, 0.05))

    def wait_booted(self, timeout_s: float = 5.0) -> None:
        """Wait until the firmware has sent its boot HELLO since the last (re)plug, plus 5 ms
        for it to reach the pty. Bytes sent before the firmware enables its UART are lost, as
        on a real chip."""
        with self._lock:
            since = self.plug_events[-1][0] if self.plug_events else -1
        self.wait_for(lambda: any(t > since for t in self.tx_end_us), timeout_s, "the boot HELLO")
        with self._lock:
            first = min(t for t in self.tx_end_us if t > since)
        self.wait_sim_us(first + 5000, timeout_s)

    def wait_sim_us(self, t_us: int, timeout_s: float = 10.0) -> None:
        """Wait until the simulation has run past simulated time t_us."""
        self.wait_for(lambda: self.now_us >= t_us, timeout_s, f"simulated time {t_us} us")

    def sync(self, timeout_s: float = 5.0) -> None:
        """Wait until every event the harness logged so far has been read here. The harness
        writes its log before any byte reaches the pty, so after a sync nothing the host has
        received is missing from the log."""
        assert self._proc.stdin is not None
        self._sync_sent += 1
        wanted = self._sync_sent
        self._proc.stdin.write(f"{wanted}\n")
        self._proc.stdin.flush()
        self.wait_for(lambda: self._sync_seen >= wanted, timeout_s, "the harness's sync marker")

    def rx_mark(self) -> int:
        """How many frame delimiters the firmware has read so far (take it before sending)."""
        self.sync()
        with self._lock:
            return len(self.rx_end_us)

    def rx_end_since(self, mark: int, count: int = 1, timeout_s: float = 5.0) -> int:
        """Simulated time of the `count`-th delimiter read after `mark`, waiting for its log
        line (the device's answer can reach the host before the harness flushes that line)."""
        self.wait_for(lambda: len(self.rx_end_us) >= mark + count, timeout_s,
                      f"delimiter {mark + count} read by the firmware")
        with self._lock:
            return self.rx_end_us[mark + count - 1]

    def unplug(self, timeout_s: float = 5.0) -> None:
        """Pull the cable: the chip loses power (pins low), the port hangs up."""
        self._plug(signal.SIGUSR1, "unplug", timeout_s)

    def replug(self, timeout_s: float = 5.0) -> None:
        """Plug it back: a new pty behind `port`, a power-on reset, HELLO."""
        self._plug(signal.SIGUSR2, "replug", timeout_s)

    def _plug(self, sig: signal.Signals, kind: str, timeout_s: float) -> None:
        if self._link_dir is None:
            raise SimulationError("start the simulation with pluggable=True to pull its cable")
        with self._lock:
            count = sum(1 for _, k in self.plug_events if k == kind)
        self._proc.send_signal(sig)
        self.wait_for(lambda: sum(1 for _, k in self.plug_events if k == kind) > count,
                      timeout_s, f"the {kind}")

    def stderr_text(self) -> str:
        """What the harness and libsimavr printed (diagnostics)."""
        self._stderr.seek(0)
        return self._stderr.read()

    # -- lifetime ---------------------------------------------------------------------------

    def close(self) -> dict[str, Any] | None:
        """Stop the simulation; return its exit line (reason, max_lag_us, stack_peak_bytes)."""
        if self._proc.stdin is not None:
            self._proc.stdin.close()
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._reader.join(timeout=5)
        if self._proc.stdout is not None:
            self._proc.stdout.close()
        self._stderr.close()
        if self._link_dir is not None:
            shutil.rmtree(self._link_dir, ignore_errors=True)
            self._link_dir = None
        return self.exit_info

    def __enter__(self) -> SimulatedJacket:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()
