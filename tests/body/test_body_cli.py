"""`hapticchat regions` and `hapticchat bench body` as a user runs them (real subprocesses)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from hapticchat.body.synthetic import Pose, moving_photo_clip

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str, home: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "XDG_CONFIG_HOME": str(home)}
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=120, check=False)


@pytest.fixture
def astronaut_png(tmp_path: Path, astronaut_bgr: np.ndarray) -> Path:
    path = tmp_path / "astronaut.png"
    cv2.imwrite(str(path), astronaut_bgr)
    return path


def test_image_json_touch_and_annotated_output(tmp_path: Path, astronaut_png: Path) -> None:
    out = tmp_path / "annotated.png"
    # First find box 8, then touch its centre.
    first = run("regions", str(astronaut_png), "--json", home=tmp_path)
    assert first.returncode == 0, first.stderr
    (line,) = first.stdout.splitlines()
    data = json.loads(line)
    assert data["frame"] == 0 and len(data["boxes"]) == 10
    box8 = data["boxes"][7]
    assert (box8["id"], box8["row"], box8["col"], box8["side"]) == (8, 1, 2, "centre")
    fx, fy = box8["x"] + 0.5 * box8["w"], box8["y"] + 0.25 * box8["h"]
    touched = run("regions", str(astronaut_png), "--json", "--touch", f"{fx},{fy}",
                  "--out", str(out), home=tmp_path)
    assert touched.returncode == 0, touched.stderr
    hit = json.loads(touched.stdout)["hit"]
    assert hit["id"] == 8 and hit["u"] == pytest.approx(0.5, abs=1e-3)
    assert hit["v"] == pytest.approx(0.25, abs=1e-3)
    image = cv2.imread(str(out))
    assert image.shape == (512, 512, 3)
    # The face box is drawn in yellow at its left edge.
    fx0 = round(data["face"][0] * 512)
    fy0, fy1 = round(data["face"][1] * 512), round((data["face"][1] + data["face"][3]) * 512)
    column = image[fy0 + 5:fy1 - 5, fx0].astype(int)
    assert np.mean(np.all(np.abs(column - [0, 255, 255]) < 40, axis=1)) > 0.9


def test_text_output_lists_the_labelled_boxes(tmp_path: Path, astronaut_png: Path) -> None:
    result = run("regions", str(astronaut_png), home=tmp_path)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert "10/10 boxes in the frame" in lines[0]
    assert lines[1].split()[:3] == ["01", "(right", "shoulder)"]
    assert lines[8].split()[:3] == ["08", "(centre", "chest)"]


def test_no_face_exits_1_with_one_line(tmp_path: Path, coffee_bgr: np.ndarray) -> None:
    path = tmp_path / "coffee.png"
    cv2.imwrite(str(path), coffee_bgr)
    result = run("regions", str(path), "--json", home=tmp_path)
    assert result.returncode == 1
    assert json.loads(result.stdout) == {"frame": 0, "t_ms": 0.0, "face": None, "boxes": []}
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"{path}: no face found")


def test_user_errors_are_one_line(tmp_path: Path, astronaut_png: Path) -> None:
    cases = [
        (("regions", str(tmp_path / "absent.png")), "absent.png: no such file"),
        (("regions", "--video", str(tmp_path / "absent.avi")), "absent.avi: no such file"),
        (("regions", str(astronaut_png), "--out", str(tmp_path / "a.gif")),
         "unknown kind of file"),
        (("regions", str(astronaut_png), "--out", str(tmp_path / "no" / "a.png")),
         "does not exist"),
    ]
    for args, message in cases:
        result = run(*args, home=tmp_path)
        assert result.returncode == 1, (args, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], result.stderr


def test_video_prints_every_frame_and_writes_an_annotated_video(
    tmp_path: Path, astronaut_bgr: np.ndarray
) -> None:
    clip = moving_photo_clip(astronaut_bgr, start=Pose(1.0, 300, 260),
                             end=Pose(1.05, 330, 260), frames=24, hidden=range(8, 24))
    video = tmp_path / "call.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter.fourcc(*"MJPG"), 30, (640, 480))
    for frame in clip:
        writer.write(frame.image)
    writer.release()
    out = tmp_path / "annotated.avi"
    settings = tmp_path / "hold.yaml"
    settings.write_text("body:\n  hold_ms: 490\n")
    result = run("regions", "--video", str(video), "--json", "--out", str(out),
                 "--config", str(settings), home=tmp_path)
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert [r["frame"] for r in rows] == list(range(24))
    assert [r["t_ms"] for r in rows[:3]] == pytest.approx([0.0, 33.333, 66.667])
    # Seen for 8 frames, held for 490 ms of video time (14 frames), then dropped.
    state = ["none" if r["face"] is None else "held" if r["held"] else "seen" for r in rows]
    assert state == ["seen"] * 8 + ["held"] * 14 + ["none"] * 2
    capture = cv2.VideoCapture(str(out))
    assert int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == 24
    capture.release()


def test_bench_body_reports_the_three_costs(tmp_path: Path) -> None:
    result = run("bench", "body", "--frames", "4", home=tmp_path)
    assert result.returncode == 0, result.stderr
    text = result.stdout
    assert "4 frames of 640x480, 1 OpenCV thread" in text
    for name in ("full-frame search + layout", "tracked frame (process)", "layout + hit test"):
        assert name in text
    assert "face tracked on 4/4 frames" in text
