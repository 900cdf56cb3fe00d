"""The wearer's jacket for the apps: `--jacket URL|emulator|simavr|none` -> a `HapticSink`.

`open_wearer(spec, config)` returns a `Wearer`: the sink the call's policy drives (`JacketSink`
over the jacket driver), the caps the policy clamps to (the jacket's caps, tightened by the
firmware's HELLO), the motors each box runs (for the demo's printout), and its close. `emulator`
is the in-process jacket emulator, `emulator-pty` the emulator in its own process behind a pty
paced at the baud rate, `simavr` the real firmware in simavr (its pty), anything else a serial
URL or path; `none` keeps the jacket's state in memory (`MemorySink`): touches are
shown but nothing vibrates, and the peer tells the toucher it has no jacket.
"""

from __future__ import annotations

import contextlib
import importlib
import shutil
import subprocess
import sys
from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import Any, Protocol

from hapticchat.apps.jacketsink import JacketSink
from hapticchat.call.policy import HapticsCaps, HapticSink, MemorySink
from hapticchat.errors import JacketError
from hapticchat.jacket.driver import JacketDriver
from hapticchat.jacket.emulator import JacketEmulator
from hapticchat.jacket.mapping import WearerCaps, load_layout
from hapticchat.paths import project_root
from hapticchat.settings import Config

__all__ = ["Wearer", "open_wearer"]


async def _nothing() -> None:
    return None


def _no_levels() -> tuple[int, ...]:
    return ()


@dataclass(frozen=True)
class Wearer:
    sink: HapticSink
    caps: HapticsCaps
    layout_name: str
    boxes: tuple[int, ...]
    motors_for: Callable[[int], tuple[int, ...]]
    close: Callable[[], Awaitable[None]] = _nothing
    present: bool = True
    #: The jacket's motor intensities now (0..255), where they can be read (emulator).
    motor_levels: Callable[[], tuple[int, ...]] = _no_levels


async def open_wearer(spec: str, config: Config) -> Wearer:
    """Open the jacket named by `spec` (a serial URL, `emulator`, `simavr` or `none`)."""
    settings = config.jacket
    layout = load_layout(settings.layout)
    boxes = tuple(range(1 + layout.box_count))
    if spec == "none":
        caps = HapticsCaps(settings.max_intensity, settings.max_lease_ms)
        return Wearer(MemorySink(), caps, "none", boxes, layout.motors_for, present=False)
    simulation: _Simulation | None = None
    url = spec
    if spec == "simavr":
        simulation = _start_simavr()
        url = simulation.port
    elif spec == "emulator-pty":
        simulation = _EmulatorProcess()
        url = simulation.port
    emulator = JacketEmulator() if spec == "emulator" else None
    try:
        driver = await JacketDriver.open(url, settings, emulator=emulator)
    except BaseException:
        if simulation is not None:
            simulation.close()
        raise
    jacket_caps = WearerCaps.from_settings(settings, driver.hello)
    sink = JacketSink(driver, layout, jacket_caps, smooth=settings.smooth_rendering)

    async def close() -> None:
        await driver.close()
        if simulation is not None:
            simulation.close()

    def levels() -> tuple[int, ...]:
        if driver.emulator is None:
            return ()
        return tuple(m.intensity for m in driver.emulator.motors)

    return Wearer(sink, HapticsCaps(jacket_caps.max_intensity, jacket_caps.max_lease_ms),
                  layout.name, boxes, layout.motors_for, close, True, levels)


class _Simulation(Protocol):
    port: str

    def close(self) -> object: ...


class _EmulatorProcess:
    """`hapticchat jacket emulate` in its own process: a pty paced at the baud rate."""

    def __init__(self) -> None:
        self._process = subprocess.Popen(
            [sys.executable, "-m", "hapticchat", "jacket", "emulate", "--quiet"],
            cwd=project_root(), stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        assert self._process.stdout is not None
        line = self._process.stdout.readline()
        if not line.startswith("jacket emulator: "):
            self.close()
            raise JacketError("--jacket emulator-pty: the jacket emulator did not start")
        self.port = line.split(": ", 1)[1].strip()

    def close(self) -> object:
        self._process.terminate()
        with contextlib.suppress(subprocess.TimeoutExpired):
            return self._process.communicate(timeout=5)
        self._process.kill()
        return self._process.communicate()


def _start_simavr() -> _Simulation:
    """Build the firmware and start it in simavr (its UART on a pty)."""
    try:
        # Imported by name: the simulation package ships with the firmware, which may be absent.
        sim: Any = importlib.import_module("firmware_protocol.sim")
    except ImportError as exc:
        raise JacketError("--jacket simavr: this build has no firmware simulation "
                          "(firmware_protocol.sim); use --jacket emulator") from exc
    missing = [tool for tool in ("avr-gcc", "make", "pkg-config") if shutil.which(tool) is None]
    if missing:
        raise JacketError(f"--jacket simavr needs {', '.join(missing)}: apt-get install gcc-avr "
                          "avr-libc simavr libsimavr-dev libelf-dev pkg-config make")
    try:
        simulation: _Simulation = sim.SimulatedJacket(sim.build_firmware())
        sim_wait = getattr(simulation, "wait_booted", None)
        if sim_wait is not None:
            sim_wait()
    except (sim.BuildError, sim.SimulationError) as exc:
        raise JacketError(f"--jacket simavr: {exc}") from exc
    return simulation
