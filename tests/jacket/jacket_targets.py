"""The targets the jacket driver suite runs on (see conftest.py): name -> context manager.

To add one, add a factory to `TARGETS` and its name to `DEFAULT_TARGETS`. "simavr" is the real
firmware ELF on a simulated ATmega328P (firmware_protocol/sim), reached over its pty.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import pytest

from firmware_protocol.sim import build_firmware, build_harness
from hapticchat.jacket.emulator import JacketEmulator
from hapticchat.jacket.emulator_io import PtyEmulator
from tests.conftest import require_tools
from tests.firmware.fwlink import start_simulation


@dataclass
class JacketTarget:
    name: str
    url: str
    emulator: JacketEmulator | None = None
    unplug: Callable[[], None] | None = None
    replug: Callable[[], None] | None = None


@contextlib.contextmanager
def _inprocess(config: pytest.Config) -> Iterator[JacketTarget]:
    emulator = JacketEmulator()
    yield JacketTarget("inprocess", "emulator", emulator, emulator.unplug, emulator.replug)
    emulator.stop_ticker()


@contextlib.contextmanager
def _pty(config: pytest.Config) -> Iterator[JacketTarget]:
    emulator = JacketEmulator()
    pty = PtyEmulator(emulator)
    try:
        yield JacketTarget("pty", pty.path, emulator, pty.unplug, pty.replug)
    finally:
        pty.close()


@contextlib.contextmanager
def _port(config: pytest.Config) -> Iterator[JacketTarget]:
    yield JacketTarget("port", str(config.getoption("--jacket-port")))


@contextlib.contextmanager
def _simavr(config: pytest.Config) -> Iterator[JacketTarget]:
    require_tools("avr-gcc", "simavr", "make", "cc",
                  install="apt-get install gcc-avr avr-libc simavr libsimavr-dev libelf-dev "
                          "pkg-config make gcc")
    with start_simulation(build_firmware(), build_harness(), pluggable=True) as sim:
        yield JacketTarget("simavr", sim.port, unplug=sim.unplug, replug=sim.replug)


TARGETS: dict[str, Callable[[pytest.Config], contextlib.AbstractContextManager[JacketTarget]]] = {
    "inprocess": _inprocess,
    "pty": _pty,
    "port": _port,
    "simavr": _simavr,
}
DEFAULT_TARGETS = ["inprocess", "pty", "simavr"]
