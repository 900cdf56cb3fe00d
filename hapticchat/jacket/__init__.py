"""The wearer's jacket: serial driver, motor mapping, wearer's caps and a Python emulator.

`JacketDriver` speaks `firmware_protocol` over any pyserial URL (or the in-process emulator);
`JacketLayout` maps body boxes to motors, `WearerCaps` limits what is sent, and `JacketSession`
is what the call uses: `touch(box_id, phase, u, v, intensity)` and `stop_all()`.
"""

from __future__ import annotations

from .driver import JacketDriver, JacketInfo, timing_from_settings
from .emulator import ExecutedCommand, JacketEmulator, MotorTimeline, OnInterval
from .link import CommandResult, HostLink, LinkState, LinkStats, LinkTiming, Outcome
from .mapping import JacketLayout, Motor, MotorLevel, WearerCaps, load_layout, render
from .pipe import EmulatorPort, FaultRates, FaultyPort
from .ports import PortInfo, find_board, list_ports, open_serial
from .session import JacketSession, TouchPhase, TouchSent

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
    "JacketLayout",
    "JacketSession",
    "LinkState",
    "LinkStats",
    "LinkTiming",
    "Motor",
    "MotorLevel",
    "MotorTimeline",
    "OnInterval",
    "Outcome",
    "PortInfo",
    "TouchPhase",
    "TouchSent",
    "WearerCaps",
    "find_board",
    "list_ports",
    "load_layout",
    "open_serial",
    "render",
    "timing_from_settings",
]
