"""`hapticchat demo` end to end through the CLI (short run)."""

from __future__ import annotations

import json
import re
import subprocess
import sys

from hapticchat.paths import project_root


def test_demo_json_hits_every_scripted_box_and_moves_video_both_ways() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "hapticchat", "demo", "--duration", "4", "--json"],
        cwd=project_root(), capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(summary) == {"touches", "hits", "activations", "jacket_ack_ms", "video_fps",
                            "dropped_messages", "errors"}
    assert {"00", "01", "05"} <= set(summary["hits"])
    assert summary["touches"] >= 3
    assert summary["activations"] >= summary["touches"]
    assert 0 < summary["jacket_ack_ms"]["p50"] <= summary["jacket_ack_ms"]["p95"] < 200
    assert summary["video_fps"]["a_to_b"] >= 15 and summary["video_fps"]["b_to_a"] >= 15
    assert summary["dropped_messages"] == 0 and summary["errors"] == 0
    assert "Traceback" not in result.stderr


def test_demo_prints_one_line_per_stroke() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "hapticchat", "demo", "--duration", "2.5"],
        cwd=project_root(), capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.strip().splitlines()
    strokes = [line for line in lines if line.startswith("touch ")]
    assert strokes, result.stdout
    ran = re.compile(r"touch \d+\.\d,\d+\.\d mm -> box 0[15] \((left|right) shoulder\) -> "
                     r"motors \d+(,\d+)* on … off, \d+\.\d ms")
    face = re.compile(r"touch \d+\.\d,\d+\.\d mm -> box 00 \(face\) -> no motor under that "
                      r"box in vest-10")
    assert all(ran.fullmatch(line) or face.fullmatch(line) for line in strokes), strokes
    assert any(ran.fullmatch(line) for line in strokes)
    assert lines[-1].startswith("summary: ")
