"""The tracker end to end on a numpy-drawn touchset: calibrate, track, bench accuracy."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hapticchat.apps.tracking import load_calibration
from hapticchat.bench.accuracy import calibrate_from_touchset, make_tracker
from hapticchat.settings import TrackerSettings
from hapticchat.sim.touchset import read_touchset
from touch.scene import Pinhole, write_touchset

ROOT = Path(__file__).resolve().parents[2]
CAM = Pinhole()
PAPER = TrackerSettings(method="paper")  # this numpy scene is the paper's: no white/black captures
TOUCHES = [(640.0, 600.0), (400.0, 800.0), (900.0, 700.0), (560.0, 900.0), (700.0, 450.0)]


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=120, check=False)


@pytest.fixture(scope="module")
def touchset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    directory = tmp_path_factory.mktemp("touchset")
    write_touchset(directory, CAM, TOUCHES)
    return directory


def test_calibration_recovers_the_pinhole_camera(touchset: Path) -> None:
    calibration = calibrate_from_touchset(read_touchset(touchset), PAPER)
    assert abs(calibration.border_v_px - CAM.border_v) <= 1.0
    assert calibration.d_mm == pytest.approx(CAM.e_mm, abs=3.0)
    assert calibration.k_px_mm == pytest.approx(CAM.f_px * CAM.zc_mm, rel=0.05)
    assert calibration.midline_u_px == pytest.approx(CAM.cx_px, abs=2.0)


def test_tracker_locates_clean_touches_within_2mm(touchset: Path) -> None:
    ts = read_touchset(touchset)
    tracker = make_tracker(calibrate_from_touchset(ts, PAPER), PAPER)
    for entry in ts.frames:
        touch = tracker.process(ts.load_image(entry.image), 0.0)
        if entry.touch is None:
            assert touch is None
            continue
        assert touch is not None
        assert abs(touch.y_mm - entry.touch.y_px * ts.screen.mm_per_px_y) <= 2.0
        assert abs(touch.x_mm - entry.touch.x_px * ts.screen.mm_per_px_x) <= 2.0


def test_calibrate_then_track_print_one_json_line_per_touch(touchset: Path,
                                                            tmp_path: Path) -> None:
    calib = tmp_path / "calib.yaml"
    result = run("calibrate", "--touchset", str(touchset), "--out", str(calib), "--method",
                 "paper")
    assert result.returncode == 0, result.stderr
    assert "border row" in result.stdout
    assert yaml.safe_load(calib.read_text())["format"] == "hapticchat-calibration/1"
    assert load_calibration(calib).screen.width_mm == CAM.width_mm
    result = run("track", "--touchset", str(touchset), "--calib", str(calib))
    assert result.returncode == 0, result.stderr
    # The calibration decides the method; the default is best, so that is said on stderr.
    assert result.stderr.strip() == (f"{calib}: a calibration file (method paper): tracking "
                                     "with method paper (tracker.method is best)")
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert len(lines) == len(TOUCHES)
    for line, (x_px, y_px) in zip(lines, TOUCHES, strict=True):
        assert abs(line["x_px"] - x_px) <= 2.0 / (380 / 1280)
        assert abs(line["y_px"] - y_px) <= 2.0 / (300 / 1024)


def test_bench_accuracy_prints_table_1_and_writes_the_json(touchset: Path,
                                                           tmp_path: Path) -> None:
    out = tmp_path / "report.json"
    result = run("bench", "accuracy", str(touchset), "--method", "paper", "--json", str(out),
                 "--plot", str(tmp_path / "box.png"))
    assert result.returncode == 0, result.stderr
    assert "Table 1" in result.stdout and "false-touch ratio: empty 0.00%" in result.stdout
    report = json.loads(out.read_text())
    assert set(report) == {"touchset", "method", "options", "references_used", "groups",
                           "total", "false_touch_ratio", "ms_per_frame"}
    assert report["total"]["n"] == len(TOUCHES) and report["total"]["failures"] == 0
    assert report["total"]["vertical"]["worst"] <= 2.0
    assert report["false_touch_ratio"] == {"empty": 0.0, "hover": None}
    assert (tmp_path / "box.png").stat().st_size > 1000


def test_user_errors_are_one_line(touchset: Path, tmp_path: Path) -> None:
    result = run("track", "--touchset", str(touchset), "--calib", str(tmp_path / "none.yaml"))
    assert result.returncode == 1
    assert result.stderr.strip().count("\n") == 0 and "hapticchat calibrate" in result.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: hapticchat-calibration/1\nd_mm: 3\n")
    result = run("track", "--touchset", str(touchset), "--calib", str(bad))
    assert result.returncode == 1 and "missing" in result.stderr
    result = run("calibrate", "--touchset", str(tmp_path), "--out", str(tmp_path / "c.yaml"))
    assert result.returncode == 1 and "touchset.json" in result.stderr


def test_track_reads_a_video_file(touchset: Path, tmp_path: Path) -> None:
    import cv2

    ts = read_touchset(touchset)
    video = tmp_path / "touches.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (1280, 720))
    assert writer.isOpened()
    for entry in ts.frames:
        writer.write(ts.load_image(entry.image))
    writer.release()
    calib = tmp_path / "calib.yaml"
    assert run("calibrate", "--touchset", str(touchset), "--out", str(calib), "--method",
               "paper").returncode == 0
    result = run("track", "--video", str(video), "--calib", str(calib))
    assert result.returncode == 0, result.stderr
    lines = [json.loads(line) for line in result.stdout.splitlines()]
    assert [line["frame"] for line in lines] == list(range(len(TOUCHES)))
    for line, (x_px, y_px) in zip(lines, TOUCHES, strict=True):
        assert abs(line["x_px"] - x_px) <= 3.0 / (380 / 1280)
        assert abs(line["y_px"] - y_px) <= 3.0 / (300 / 1024)
    missing = run("track", "--video", str(tmp_path / "no.avi"), "--calib", str(calib))
    assert missing.returncode == 1 and "no such video file" in missing.stderr


def test_bench_speed_reports_touch_and_empty_frames(touchset: Path) -> None:
    result = run("bench", "speed", str(touchset), "--method", "paper", "--repeat", "1")
    assert result.returncode == 0, result.stderr
    lines = {line.split(" median")[0].strip(): line for line in result.stdout.splitlines()[1:]}
    assert set(lines) == {"all frames", "touch frames", "empty frames"}
    assert f"(n={len(TOUCHES)})" in lines["touch frames"] and "(n=2)" in lines["empty frames"]


def test_calibration_yaml_round_trips(touchset: Path, tmp_path: Path) -> None:
    from hapticchat.apps.tracking import save_calibration

    calibration = calibrate_from_touchset(read_touchset(touchset), PAPER)
    path = tmp_path / "calib.yaml"
    save_calibration(calibration, path)
    assert load_calibration(path) == calibration


def test_a_reference_outside_the_view_is_a_calibration_error(touchset: Path) -> None:
    from hapticchat.errors import CalibrationError
    from hapticchat.touch.calibration import ReferenceCapture, calibrate
    from touch.scene import finger_image, triangle_capture

    empty = finger_image(CAM, 640.0, 0.0, 0.0)
    seen = read_touchset(touchset)
    ref1 = ReferenceCapture(seen.load_image(seen.references[0].image), 640.0, 341.33)
    with pytest.raises(CalibrationError, match=r"reference 2 .*outside the camera's view"):
        calibrate(triangle_capture(CAM), [ref1, ReferenceCapture(empty, 741.0, 750.9)],
                  seen.screen, PAPER)
