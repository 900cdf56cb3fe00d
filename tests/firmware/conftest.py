"""Fixtures for the firmware suite: build once per session, one fresh simulation per test.

`simavr_jacket` yields a `SimulatedJacket` running the release ELF (its `port` is the pty path,
`pin_events` the motor pin log in simulated us); a driver suite can parametrise over it the same
way (build with `build_firmware()`/`build_harness()` from `firmware_protocol.sim`). `SerialLink`
(in fwlink.py) is the test's side of the wire: pyserial on the pty plus the real `FrameDecoder`.
"""

from __future__ import annotations

import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest

from firmware_protocol.sim import SimulatedJacket, build_firmware, build_harness
from tests.conftest import require_tools
from tests.firmware.fwlink import SerialLink, start_simulation

TOOLS_INSTALL = "apt-get install gcc-avr avr-libc simavr libsimavr-dev libelf-dev pkg-config make"


@pytest.fixture(scope="session")
def firmware_tools() -> None:
    require_tools("avr-gcc", "avr-size", "simavr", "pkg-config", "make", "cc",
                  install=TOOLS_INSTALL)
    # the harness needs the library's headers, which the simavr executable does not bring
    found = subprocess.run(["pkg-config", "--exists", "simavr"], check=False).returncode == 0
    if not found:
        message = f"libsimavr-dev is missing: install with `{TOOLS_INSTALL}`"
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(message)
        pytest.skip(message)


@pytest.fixture(scope="session")
def firmware_elf(firmware_tools: None) -> Path:
    return build_firmware()


@pytest.fixture(scope="session")
def hang_elf(firmware_tools: None) -> Path:
    return build_firmware("hang")


@pytest.fixture(scope="session")
def harness(firmware_tools: None) -> Path:
    return build_harness()


@pytest.fixture
def simavr_jacket(firmware_elf: Path, harness: Path) -> Iterator[SimulatedJacket]:
    sim = start_simulation(firmware_elf, harness)
    yield sim
    sim.close()


@pytest.fixture
def link(simavr_jacket: SimulatedJacket) -> Iterator[SerialLink]:
    port = SerialLink(simavr_jacket.port)
    yield port
    port.close()
