"""The jacket firmware on a simulated ATmega328P: build it, run it in simavr, read its pins.

`jacket_sim.c` (built by this folder's Makefile) runs the firmware ELF in real time with UART0 on
a pty and logs every motor pin change as JSON; `runner` builds the firmware and harness with make
and wraps a running simulation (`SimulatedJacket`: its pty path, pin events in simulated us).
Stdlib only, like the rest of `firmware_protocol`; the serial port is the caller's business.
"""

from __future__ import annotations

from .runner import (
    FIRMWARE_DIR,
    SIM_DIR,
    BuildError,
    PinEvent,
    SimulatedJacket,
    SimulationError,
    build_firmware,
    build_harness,
    build_host_library,
    high_fraction,
)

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
