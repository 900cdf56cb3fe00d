"""The targets the jacket driver suite runs on (see conftest.py): name -> context manager.

To add one (e.g. "simavr": build the firmware, start the simavr harness, yield its pty path),
add a factory to `TARGETS` and its name to `DEFAULT_TARGETS`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import pytest

from hapticchat.jacket.emulator import JacketEmulator
from hapticchat.jacket.emulator_io import PtyEmulator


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


TARGETS: dict[str, Callable[[pytest.Config], contextlib.AbstractContextManager[JacketTarget]]] = {
    "inprocess": _inprocess,
    "pty": _pty,
    "port": _port,
}
DEFAULT_TARGETS = ["inprocess", "pty"]
