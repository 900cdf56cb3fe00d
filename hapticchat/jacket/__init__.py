"""The wearer's jacket: serial driver, motor mapping, wearer's caps and a Python emulator.

`JacketDriver` speaks `firmware_protocol` over any pyserial URL (or the in-process emulator);
`JacketLayout` maps body boxes to motors, `WearerCaps` limits what is sent, and `JacketSession`
is what the call uses: `touch(box_id, phase, u, v, intensity)` and `stop_all()`.
"""

from __future__ import annotations

from .driver import JacketDriver, JacketInfo, timing_from_settings
from .emulator import ExecutedCommand, JacketEmulator, MotorTimeline, OnInterval
from .link import CommandResult, HostLink, LinkState, LinkStats, LinkTiming, Outcome
from .pipe import EmulatorPort, FaultRates, FaultyPort
from .ports import PortInfo, find_board, list_ports, open_serial

__all__ = [
    "CommandResult",
    "EmulatorPort",
    "ExecutedCommand",
    "FaultRates",
    "FaultyPort",
    "HostLink",
    "JacketDriver",
    "JacketEmulator",
    "JacketInfo",
    "LinkState",
    "LinkStats",
    "LinkTiming",
    "MotorTimeline",
    "OnInterval",
    "Outcome",
    "PortInfo",
    "find_board",
    "list_ports",
    "open_serial",
    "timing_from_settings",
]
