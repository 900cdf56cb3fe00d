"""Finding and opening the jacket's port, with one-line errors a user can act on.

`open_serial(url, baud)` opens anything `serial.serial_for_url` takes (device paths, `loop://`,
`socket://`, `spy://`, `rfc2217://`) and translates pyserial's failures into `JacketError`:
port not found (listing the ports that exist), permission denied (how to join `dialout`), busy,
nothing listening on a socket. `list_ports()` and `find_board()` ("auto") recognise boards by
their USB ids: Arduino Uno/Nano and the usual USB-serial chips of clones (CH340, FTDI, CP210x).
"""

from __future__ import annotations

import errno
from dataclasses import dataclass

import serial
import serial.tools.list_ports

from hapticchat.errors import JacketError

from .pipe import SerialLike

__all__ = ["BOARD_IDS", "PortInfo", "describe_ports", "find_board", "list_ports", "open_serial"]

#: (USB vendor id, product id) -> what it is. Uno/Nano clones use the USB-serial chips.
BOARD_IDS: dict[tuple[int, int], str] = {
    (0x2341, 0x0001): "Arduino Uno",
    (0x2341, 0x0043): "Arduino Uno R3",
    (0x2341, 0x0243): "Arduino Uno R3",
    (0x2A03, 0x0043): "Arduino Uno R3 (arduino.org)",
    (0x2341, 0x0058): "Arduino Nano Every",
    (0x1A86, 0x7523): "CH340 USB serial (Uno/Nano clone)",
    (0x1A86, 0x5523): "CH341 USB serial (Uno/Nano clone)",
    (0x0403, 0x6001): "FTDI FT232R (Arduino Nano)",
    (0x0403, 0x6015): "FTDI FT231X",
    (0x10C4, 0xEA60): "Silicon Labs CP210x",
}


@dataclass(frozen=True)
class PortInfo:
    """A serial port on this machine; `board` names a known USB id, else empty."""

    device: str
    description: str
    vid: int | None
    pid: int | None
    board: str

    def line(self) -> str:
        ids = f" [{self.vid:04x}:{self.pid:04x}]" if self.vid is not None and self.pid else ""
        what = self.board or self.description
        return f"{self.device}: {what}{ids}"


def list_ports() -> list[PortInfo]:
    """Every serial port pyserial sees, known boards first."""
    ports = []
    for p in serial.tools.list_ports.comports():
        board = BOARD_IDS.get((p.vid, p.pid), "") if p.vid is not None else ""
        ports.append(PortInfo(p.device, p.description or "", p.vid, p.pid, board))
    return sorted(ports, key=lambda p: (not p.board, p.device))


def describe_ports() -> str:
    """The ports for an error message: `a (Arduino Uno), b` or `none`."""
    ports = list_ports()
    if not ports:
        return "no serial ports found"
    return "ports here: " + ", ".join(
        f"{p.device} ({p.board})" if p.board else p.device for p in ports)


def find_board() -> str:
    """The device path of the one connected known board ("auto"); JacketError otherwise."""
    boards = [p for p in list_ports() if p.board]
    if not boards:
        raise JacketError(f"no Arduino or USB-serial board found ({describe_ports()}); "
                          "plug the jacket in or give --port")
    if len(boards) > 1:
        names = ", ".join(p.device for p in boards)
        raise JacketError(f"several boards found ({names}); choose one with --port")
    return boards[0].device


def open_serial(url: str, baud: int, *, timeout: float | None = 0.05) -> SerialLike:
    """Open `url` at `baud`; every failure is a one-line `JacketError`."""
    try:
        port: SerialLike = serial.serial_for_url(url, baudrate=baud, timeout=timeout)
        return port
    except ValueError as exc:
        raise JacketError(f"cannot open jacket port {url}: {exc}") from exc
    except (serial.SerialException, OSError) as exc:
        raise _translate(url, exc) from exc


def _translate(url: str, exc: Exception) -> JacketError:
    code = getattr(exc, "errno", None)
    text = str(exc)
    if code == errno.ENOENT or "No such file" in text:
        return JacketError(f"jacket port {url} not found ({describe_ports()})")
    if code == errno.EACCES or "Permission denied" in text:
        return JacketError(
            f"no permission to open {url}: add yourself to the dialout group "
            "(sudo usermod -aG dialout $USER), then log out and in again")
    if code == errno.EBUSY or "busy" in text.lower():
        return JacketError(f"jacket port {url} is busy: close the other program using it "
                           "(serial monitor, another hapticchat)")
    if "Connection refused" in text:
        return JacketError(f"nothing listens at {url}: start the jacket or "
                           "`hapticchat jacket emulate --tcp PORT`")
    return JacketError(f"cannot open jacket port {url}: {text}")
