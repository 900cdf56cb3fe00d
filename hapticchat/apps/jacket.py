"""`hapticchat jacket ports|info|pulse|test|emulate` and `hapticchat bench jacket`.

Each function opens what it needs (a driver on `--port`, an emulator), does one job and returns
the text to print; errors are `JacketError` lines. `--port emulator` is the in-process
emulator; `bench jacket` also takes `emulator-pty`, which starts `hapticchat jacket emulate` in
a separate process (its pty paced at the baud rate) and measures against that.
"""

from __future__ import annotations

import asyncio
import contextlib
import signal
import statistics
import subprocess
import sys
import threading
from collections.abc import Iterator

from firmware_protocol import MotorChange
from hapticchat.errors import JacketError
from hapticchat.jacket.driver import JacketDriver
from hapticchat.jacket.emulator import JacketEmulator
from hapticchat.jacket.emulator_io import PtyEmulator, TcpEmulator
from hapticchat.jacket.mapping import WearerCaps, load_layout, render
from hapticchat.jacket.ports import list_ports
from hapticchat.paths import project_root
from hapticchat.settings import Config

__all__ = ["bench", "emulate", "info", "ports", "pulse", "test"]


def ports() -> str:
    found = list_ports()
    if not found:
        return "no serial ports found (use --port emulator for the built-in jacket emulator)"
    return "\n".join(p.line() for p in found)


def info(config: Config, port: str | None) -> str:
    async def run() -> str:
        driver = await JacketDriver.open(port, config.jacket)
        try:
            hello, status = driver.hello, await driver.status()
            assert hello is not None
            return "\n".join([
                f"port: {driver.url}",
                f"firmware: {hello.fw_major}.{hello.fw_minor}, protocol {hello.protocol}",
                f"motors: {hello.motor_count} (at most {hello.max_active} at once)",
                f"max lease: {hello.max_lease_ms} ms, max on-time: {hello.max_on_ms} ms",
                f"link watchdog: {hello.link_watchdog_ms} ms",
                f"reset cause: 0x{hello.reset_cause:02x}",
                f"uptime: {status.uptime_ms} ms, frames ok {status.rx_ok}, bad {status.rx_bad}",
            ])
        finally:
            await driver.close()
    return asyncio.run(run())


def pulse(config: Config, port: str | None, box_id: int, intensity: float, ms: int) -> str:
    """Run box `box_id`'s motors (layout, caps) for `ms` and report the ACK."""
    layout = load_layout(config.jacket.layout)
    if not 0 <= box_id <= layout.box_count:
        raise JacketError(f"box {box_id} is not 0..{layout.box_count} in layout {layout.name}")

    async def run() -> str:
        driver = await JacketDriver.open(port, config.jacket)
        try:
            caps = WearerCaps.from_settings(config.jacket, driver.hello)
            rendered = render(layout, box_id, 0.5, 0.5, intensity, smooth=False)
            levels, lease_ms = caps.apply(rendered, ms)
            if not levels:
                return f"box {box_id} runs no motor in layout {layout.name}"
            result = await driver.play(levels, lease_ms)
            if not result.ok:
                raise JacketError(f"jacket refused the pulse: {result.describe()}")
            await asyncio.sleep(lease_ms / 1000.0)
            motors = ", ".join(f"{layout.motors[m].name} ({m}) at {v}"
                               for m, v in levels.items())
            return f"box {box_id}: {motors} for {lease_ms} ms ({result.describe()})"
        finally:
            await driver.close()
    return asyncio.run(run())


def test(config: Config, port: str | None, ms: int = 300) -> str:
    """Run every motor in turn for `ms`; one line per motor; JacketError if any fails."""
    async def run() -> str:
        driver = await JacketDriver.open(port, config.jacket)
        lines, failed = [], 0
        try:
            assert driver.hello is not None
            for motor in range(driver.hello.motor_count):
                result = await driver.play({motor: 255}, ms)
                failed += not result.ok
                lines.append(f"motor {motor}: {result.describe()}")
                print(lines[-1], file=sys.stderr)
                await asyncio.sleep(ms / 1000.0)
        finally:
            await driver.close()
        if failed:
            raise JacketError(f"{failed} of {len(lines)} motors failed: see above")
        return f"all {len(lines)} motors acknowledged"
    return asyncio.run(run())


def emulate(config: Config, tcp_port: int | None, *, quiet: bool = False) -> int:
    """Serve the emulator on a pty (and TCP) until Ctrl-C, printing each motor change."""
    emulator = JacketEmulator()
    if not quiet:
        emulator.subscribe(_print_change)
    pty = PtyEmulator(emulator, baud=config.jacket.baud)
    tcp = TcpEmulator(emulator, tcp_port, baud=config.jacket.baud) if tcp_port is not None \
        else None
    print(f"jacket emulator: {pty.path}", flush=True)
    if tcp is not None:
        print(f"jacket emulator: {tcp.url}", flush=True)
    print("Ctrl-C to stop", file=sys.stderr, flush=True)
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    try:
        # Woken every 0.2 s: the kernel may hand Ctrl-C to one of the emulator's threads, and
        # Python runs its handler in the main thread only once that runs again (a wait without
        # a timeout then never returned: CI, the emulator killed 10 s after SIGINT).
        while not done.wait(0.2):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        if tcp is not None:
            tcp.close()
        pty.close()
    return 0


def _print_change(change: MotorChange) -> None:
    print(f"{change.t_ms} ms: motor {change.motor} -> {change.intensity} ({change.cause.value})",
          flush=True)


def bench(config: Config, port: str, count: int) -> str:
    """Command -> ACK round trip over `port`: p50/p95/max of `count` PLAYs."""
    with _port_for_bench(port) as url:
        async def run() -> tuple[list[float], list[float], int]:
            driver = await JacketDriver.open(url, config.jacket)
            link_ms: list[float] = []
            caller_ms: list[float] = []
            failed = 0
            loop = asyncio.get_running_loop()
            try:
                for i in range(count):
                    start = loop.time()
                    result = await driver.play({i % 4: 128}, 50)
                    caller_ms.append((loop.time() - start) * 1000.0)
                    if result.ok and result.round_trip_ms is not None:
                        link_ms.append(result.round_trip_ms)
                    else:
                        failed += 1
                    if i % 100 == 99:
                        print(f"\r{i + 1}/{count}", end="", file=sys.stderr, flush=True)
                print(file=sys.stderr)
            finally:
                await driver.close()
            return link_ms, caller_ms, failed
        link_ms, caller_ms, failed = asyncio.run(run())
    if not link_ms:
        raise JacketError(f"no command was acknowledged on {url}")
    line = "in process, no serial timing" if port == "emulator" else f"{config.jacket.baud} baud"
    return "\n".join([
        f"jacket round trip over {port} ({line}), {count} PLAYs ({failed} failed):",
        f"  command -> ACK (driver):  {_stats(link_ms)}",
        f"  await play() (caller):    {_stats(caller_ms)}",
    ])


def _stats(values: list[float]) -> str:
    ordered = sorted(values)
    q = statistics.quantiles(ordered, n=100) if len(ordered) > 1 else ordered * 99
    return f"p50 {q[49]:.2f} ms, p95 {q[94]:.2f} ms, max {ordered[-1]:.2f} ms"


@contextlib.contextmanager
def _port_for_bench(port: str) -> Iterator[str]:
    if port != "emulator-pty":
        yield port
        return
    process = subprocess.Popen(
        [sys.executable, "-m", "hapticchat", "jacket", "emulate", "--quiet"],
        cwd=project_root(), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        assert process.stdout is not None
        line = process.stdout.readline()
        if not line.startswith("jacket emulator: "):
            raise JacketError("the jacket emulator did not start")
        yield line.split(": ", 1)[1].strip()
    finally:
        process.terminate()
        process.wait(timeout=5)
