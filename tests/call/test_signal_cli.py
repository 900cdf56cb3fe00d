"""`hapticchat signal token` and `hapticchat signal` through the real CLI."""

from __future__ import annotations

import json
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from hapticchat.call.tokens import load_or_create_secret, verify_token
from hapticchat.errors import SignalingError
from hapticchat.paths import project_root


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], cwd=project_root(),
                          capture_output=True, text=True, timeout=60)


def test_token_command_signs_with_the_secret_file(tmp_path: Path) -> None:
    secret_file = tmp_path / "secret"
    result = run_cli("signal", "token", "kitchen", "--ttl", "120", "--secret-file",
                     str(secret_file))
    assert result.returncode == 0, result.stderr
    token = result.stdout.strip()
    secret = load_or_create_secret(secret_file)
    verify_token(secret, token, "kitchen", now_s=time.time() + 100)
    with pytest.raises(SignalingError, match="expired"):
        verify_token(secret, token, "kitchen", now_s=time.time() + 130)


def test_server_answers_health_and_a_taken_port_is_one_line(tmp_path: Path) -> None:
    import socket

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    server = subprocess.Popen(
        [sys.executable, "-m", "hapticchat", "signal", "--port", str(port), "--secret-file",
         str(tmp_path / "secret")], cwd=project_root(), stderr=subprocess.PIPE, text=True)
    try:
        assert server.stderr is not None
        banner = server.stderr.readline()
        assert f"ws://127.0.0.1:{port}/ws, room tokens required" in banner
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/health", timeout=5) as response:
            assert json.load(response) == {"status": "ok", "rooms": 0, "peers": 0, "open": False}
        second = run_cli("signal", "--port", str(port), "--open")
        assert second.returncode == 1
        assert second.stderr.strip().startswith(f"cannot listen on 127.0.0.1:{port}")
        assert "Traceback" not in second.stderr
    finally:
        server.terminate()
        server.communicate(timeout=10)
