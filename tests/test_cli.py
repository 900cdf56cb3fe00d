"""The command line as a user runs it: real subprocesses, exit codes and one-line errors."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import yaml

from hapticchat.config import default_config_path

ROOT = Path(__file__).resolve().parent.parent


def run(*args: str, home: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "XDG_CONFIG_HOME": str(home)}
    return subprocess.run(
        [sys.executable, "-m", "hapticchat", *args],
        capture_output=True, text=True, cwd=ROOT, env=env, timeout=60, check=False,
    )


def test_config_check_default_exits_0(tmp_path: Path) -> None:
    result = run("config", "check", str(default_config_path()), home=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().endswith(": ok")


def test_config_show_prints_the_merged_yaml(tmp_path: Path) -> None:
    user = tmp_path / "u.yaml"
    user.write_text("ui:\n  port: 9123\n")
    result = run("config", "show", "--config", str(user), home=tmp_path)
    assert result.returncode == 0, result.stderr
    shown = yaml.safe_load(result.stdout)
    assert shown["ui"]["port"] == 9123
    assert shown["tracker"]["red_threshold"] == 50


def test_each_kind_of_bad_file_exits_2_with_one_line(tmp_path: Path) -> None:
    cases = {
        "unknown.yaml": ("screen:\n  depth_mm: 3\n", "screen.depth_mm: unknown key"),
        "type.yaml": ("tracker:\n  red_threshold: abc\n", "tracker.red_threshold: expected"),
        "range.yaml": ("ui:\n  port: 70000\n", "ui.port: expected an integer 0..65535"),
    }
    for name, (text, message) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        result = run("config", "check", str(path), home=tmp_path)
        assert result.returncode == 2, (name, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
        assert lines[0].startswith(f"{path}: {message}"), lines[0]


def test_verbose_adds_the_traceback(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("ui:\n  port: -1\n")
    result = run("--verbose", "config", "check", str(path), home=tmp_path)
    assert result.returncode == 2
    assert "Traceback" in result.stderr


def test_a_broken_user_file_stops_every_command(tmp_path: Path) -> None:
    (tmp_path / "hapticchat").mkdir()
    (tmp_path / "hapticchat" / "config.yaml").write_text("jacket:\n  baud: fast\n")
    result = run("config", "show", home=tmp_path)
    assert result.returncode == 2
    assert "config.yaml: jacket.baud: expected an integer" in result.stderr
