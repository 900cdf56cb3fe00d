"""`hapticchat demo` end to end through the CLI (short runs), and its tracked touch source."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys
import urllib.request
from pathlib import Path
from typing import Literal

import numpy as np
import pytest

from hapticchat.apps.callparts import frame_to_screen, screen_to_frame
from hapticchat.apps.demo import DEFAULT_BOXES, _stroke_points
from hapticchat.apps.media import demo_clip
from hapticchat.apps.touchsource import TrackedSensor
from hapticchat.body import BodyRegions
from hapticchat.paths import project_root
from hapticchat.settings import Config, TrackerSettings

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


@pytest.mark.parametrize("method", ["paper", "best"])
def test_tracked_sensor_hits_each_scripted_box_within_15_mm(
        method: Literal["paper", "best"]) -> None:
    """The real pipeline: render the finger over B's letterboxed frame and track it."""
    config = dataclasses.replace(Config(), tracker=TrackerSettings(method=method))
    sensor = TrackedSensor(config)
    frame = demo_clip().read()
    assert frame is not None
    layout = BodyRegions(config.body).process(frame.image, 0.0)
    assert layout is not None
    h_px, w_px = frame.image.shape[:2]
    for box_id in DEFAULT_BOXES:
        errors, hits = [], 0
        for progress in (0.0, 0.25, 0.5, 0.75):
            fx, fy = _stroke_points(layout, box_id, progress)
            x_mm, y_mm = frame_to_screen(fx, fy, config.screen, w_px, h_px)
            sensed = sensor.sense("move", x_mm, y_mm, 0.0, frame.image)
            assert sensed is not None and sensed.error_mm is not None
            assert np.hypot(sensed.x_mm - x_mm, sensed.y_mm - y_mm) == pytest.approx(
                sensed.error_mm)
            errors.append(sensed.error_mm)
            point = screen_to_frame(sensed.x_mm, sensed.y_mm, config.screen, w_px, h_px)
            hit = layout.hit(*point) if point is not None else None
            hits += hit is not None and hit.box_id == box_id
        assert float(np.median(errors)) < 15.0, (box_id, errors)
        assert hits >= 2, (box_id, errors)


def test_demo_tracked_prints_error_per_stroke() -> None:
    result = _demo("--duration", "3")
    # The default method: the best tracker, told what A's screen shows.
    assert "tracker (best) on the rendered touch camera" in result.stderr, result.stderr
    lines = result.stdout.strip().splitlines()
    stroke = re.compile(r"touch \d+\.\d,\d+\.\d mm \((\d+\.\d) mm from true\) -> box \d\d "
                        r"\([a-z ]+\) -> (motors \d+(,\d+)* on … off, \d+\.\d ms|no motor under "
                        r"that box in vest-10)")
    matches = [m for line in lines if (m := stroke.fullmatch(line))]
    assert len(matches) == len([line for line in lines if line.startswith("touch ")]) >= 2, \
        result.stdout
    # The face stroke comes first; the tracker puts it within a few millimetres.
    assert float(matches[0].group(1)) < 15.0, result.stdout
    assert lines[-1].startswith("summary: ")


def test_demo_tracked_json_hits_every_scripted_box() -> None:
    result = _demo("--duration", "6", "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(summary) == KEYS
    assert summary["touch_source"] == "tracker"
    assert {"00", "01", "05"} <= set(summary["hits"]), summary
    assert 0 < summary["touch_error_mm"]["p50"] < 15.0, summary
    assert summary["touch_error_mm"]["p50"] <= summary["touch_error_mm"]["p95"]
    assert summary["dropped_messages"] == 0 and summary["errors"] == 0


def test_demo_ui_serves_the_call_view_during_the_call(tmp_path: Path) -> None:
    config = tmp_path / "ui.yaml"
    config.write_text("ui:\n  port: 0\n  open_browser: false\n")
    process = subprocess.Popen(
        [sys.executable, "-m", "hapticchat", "--config", str(config), "demo", "--ui",
         "--duration", "4", "--touch", "truth"],
        cwd=project_root(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert process.stderr is not None
        url = None
        for line in process.stderr:
            found = re.search(r"call view at (http://127\.0\.0\.1:\d+/)", line)
            if found:
                url = found.group(1)
                break
        assert url is not None, "the demo never announced its call view"
        with urllib.request.urlopen(url, timeout=10) as response:
            page = response.read().decode("utf-8")
        assert response.status == 200 and "<html" in page.lower()
        _, rest = process.communicate(timeout=120)
        assert process.returncode == 0, rest
    finally:
        process.kill()
