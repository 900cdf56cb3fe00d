"""`hapticchat demo` end to end through the CLI (short runs), and its tracked touch source."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from hapticchat.apps.media import demo_clip
from hapticchat.apps.touchsource import TrackedSensor
from hapticchat.paths import project_root
from hapticchat.settings import Config

KEYS = {"touches", "hits", "activations", "jacket_ack_ms", "video_fps", "dropped_messages",
        "errors", "touch_error_mm", "touch_source"}


def _demo(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "hapticchat", "demo", *args],
                          cwd=project_root(), capture_output=True, text=True, timeout=180)


def test_demo_truth_json_hits_every_scripted_box_and_moves_video_both_ways() -> None:
    result = _demo("--duration", "4", "--json", "--touch", "truth")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(summary) == KEYS
    assert summary["touch_source"] == "truth"
    assert {"00", "01", "05"} <= set(summary["hits"])
    assert summary["touches"] >= 3
    assert summary["activations"] >= 2
    assert 0 < summary["jacket_ack_ms"]["p50"] <= summary["jacket_ack_ms"]["p95"] < 200
    assert summary["video_fps"]["a_to_b"] >= 15 and summary["video_fps"]["b_to_a"] >= 15
    assert summary["dropped_messages"] == 0 and summary["errors"] == 0
    assert "renderer truth" in result.stderr and "Traceback" not in result.stderr


def test_tracked_sensor_locates_the_face_stroke_within_15_mm() -> None:
    """The real pipeline: render the finger over B's letterboxed frame, track it."""
    config = Config()
    sensor = TrackedSensor(config)
    frame = demo_clip().read()
    assert frame is not None
    errors = []
    for x_mm, y_mm in ((180.0, 70.0), (170.0, 80.0), (190.0, 85.0)):  # on the face
        sensed = sensor.sense("move", x_mm, y_mm, 0.0, frame.image)
        assert sensed is not None
        assert sensed.error_mm is not None
        errors.append(sensed.error_mm)
        assert np.hypot(sensed.x_mm - x_mm, sensed.y_mm - y_mm) == pytest.approx(sensed.error_mm)
    assert max(errors) < 15.0, errors


def test_demo_tracked_prints_error_per_stroke_and_hits_the_face() -> None:
    result = _demo("--duration", "4")
    assert "tracker (paper) on the rendered touch camera" in result.stderr, result.stderr
    lines = result.stdout.strip().splitlines()
    face = re.compile(r"touch \d+\.\d,\d+\.\d mm \((\d+\.\d) mm from true\) -> box 00 \(face\) "
                      r"-> no motor under that box in vest-10")
    matches = [m for line in lines if (m := face.fullmatch(line))]
    assert matches, result.stdout
    # The scripted face strokes (a shoulder stroke the tracker pulls onto the face is ~30 mm off).
    assert sum(float(m.group(1)) < 15.0 for m in matches) >= 1, result.stdout
    assert lines[-1].startswith("summary: ")


@pytest.mark.xfail(strict=True, reason="the paper tracker follows the finger into B's face "
                   "when it touches a shoulder (~30 mm off): shoulder boxes are missed")
def test_demo_tracked_json_hits_every_scripted_box() -> None:
    result = _demo("--duration", "6", "--json")
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert summary["touch_source"] == "tracker"
    assert {"00", "01", "05"} <= set(summary["hits"]), summary
    assert result.returncode == 0
