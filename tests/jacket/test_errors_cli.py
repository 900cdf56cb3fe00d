"""One-line errors a user can act on, and the jacket CLI as a user runs it."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import serial
import serial.tools.list_ports
from serial.tools.list_ports_common import ListPortInfo

from hapticchat.errors import JacketError
from hapticchat.jacket import JacketDriver
from hapticchat.jacket.ports import _translate, find_board, list_ports, open_serial
from hapticchat.settings import JacketSettings

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "XDG_CONFIG_HOME": "/nonexistent"}
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=timeout, check=False)


def test_missing_port_lists_the_ports_that_exist() -> None:
    with pytest.raises(JacketError) as info:
        open_serial("/dev/ttyNOPE0", 115200)
    message = str(info.value)
    assert message.startswith("jacket port /dev/ttyNOPE0 not found (")
    for port in list_ports():
        assert port.device in message


def test_permission_denied_says_how_to_join_dialout() -> None:
    exc = serial.SerialException(errno.EACCES, "could not open port /dev/ttyACM0: "
                                 "[Errno 13] Permission denied: '/dev/ttyACM0'")
    message = str(_translate("/dev/ttyACM0", exc))
    assert "dialout" in message and "usermod -aG dialout" in message and "\n" not in message


async def test_no_hello_names_baud_rate_and_firmware() -> None:
    with pytest.raises(JacketError, match=r"no HELLO .* wrong baud rate \(115200 expected\) "
                                          r"or not the hapticchat jacket firmware"):
        await JacketDriver.open("loop://", JacketSettings(hello_timeout_ms=300))


def test_cli_errors_are_one_line_with_exit_1() -> None:
    for port, text in (("/dev/ttyNOPE0", "not found"), ("socket://127.0.0.1:9", "nothing listens"),
                       ("bogus://x", "cannot open jacket port bogus://x")):
        result = run("jacket", "info", "--port", port)
        assert result.returncode == 1, result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and text in lines[0], result.stderr


def test_cli_pulse_and_test_against_the_emulator() -> None:
    result = run("jacket", "pulse", "8", "--port", "emulator", "--intensity", "0.5", "--ms", "80")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("box 8: centre-chest (7) at 128 for 80 ms (PLAY seq 1: "
                                    "executed")
    result = run("jacket", "test", "--port", "emulator")
    assert result.returncode == 0 and "all 10 motors acknowledged" in result.stdout
    assert len([ln for ln in result.stderr.splitlines() if "executed" in ln]) == 10


def test_cli_emulate_serves_a_pty_that_info_can_open() -> None:
    process = subprocess.Popen([sys.executable, "-m", "hapticchat", "jacket", "emulate",
                                "--tcp", "0"], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        assert process.stdout is not None
        path = process.stdout.readline().split(": ", 1)[1].strip()
        url = process.stdout.readline().split(": ", 1)[1].strip()
        assert Path(path).exists() and url.startswith("socket://127.0.0.1:")
        for port in (path, url):
            result = run("jacket", "info", "--port", port)
            assert result.returncode == 0, result.stderr
            assert "motors: 10 (at most 4 at once)" in result.stdout
        result = run("jacket", "pulse", "2", "--port", path, "--ms", "50")
        assert result.returncode == 0, result.stderr
        process.send_signal(signal.SIGINT)
        out, _ = process.communicate(timeout=10)
        assert process.returncode == 0
        assert "motor 1 -> 255 (play)" in out and "motor 1 -> 0 (lease)" in out
        assert not Path(path).exists()
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()


def test_bench_jacket_measures_round_trips_over_an_emulator_pty() -> None:
    result = run("bench", "jacket", "--count", "60")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    assert lines[0] == ("jacket round trip over emulator-pty (115200 baud), 60 PLAYs "
                        "(0 failed):")
    # 18 bytes (PLAY + ACK) at 86.8 us each: no round trip can beat the line itself.
    p50 = float(lines[1].split("p50 ")[1].split(" ms")[0])
    assert p50 >= 1.5


def fake_port(device: str, vid: int | None, pid: int | None) -> ListPortInfo:
    info = ListPortInfo(device, skip_link_detection=True)
    info.vid, info.pid, info.description = vid, pid, "usb serial" if vid else "n/a"
    return info


def test_auto_picks_the_one_known_board_by_usb_id(monkeypatch: pytest.MonkeyPatch) -> None:
    # No board is plugged into the test machine: the enumeration is the one thing faked.
    ports = [fake_port("/dev/ttyS0", None, None), fake_port("/dev/ttyUSB3", 0x1A86, 0x7523)]
    monkeypatch.setattr(serial.tools.list_ports, "comports", lambda: ports)
    assert find_board() == "/dev/ttyUSB3"
    assert list_ports()[0].board.startswith("CH340")
    ports.append(fake_port("/dev/ttyACM0", 0x2341, 0x0043))
    with pytest.raises(JacketError, match=r"several boards found .*ttyACM0.*ttyUSB3"):
        find_board()
    del ports[1:]
    with pytest.raises(JacketError, match=r"no Arduino or USB-serial board found \(ports here: "
                                          r"/dev/ttyS0\)"):
        find_board()
