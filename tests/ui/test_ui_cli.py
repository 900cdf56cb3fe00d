"""The UI commands' user errors: one line, no traceback, non-zero exit."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(*args: str, home: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "XDG_CONFIG_HOME": str(home)}
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], capture_output=True,
                          text=True, cwd=ROOT, env=env, timeout=60, check=False)


def one_line(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 1, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


def test_record_refuses_a_folder_that_holds_a_touchset(tmp_path: Path) -> None:
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "touchset.json").write_text("{}")
    line = one_line(run("record", "--out", str(tmp_path / "old"), home=tmp_path))
    assert line == f"{tmp_path / 'old'}: already holds a touchset; record into a new folder"


def test_record_names_a_missing_background(tmp_path: Path) -> None:
    line = one_line(run("record", "--out", str(tmp_path / "new"), "--background",
                        str(tmp_path / "nope.png"), home=tmp_path))
    assert line.startswith(f"{tmp_path / 'nope.png'}: cannot read the background image")


def test_draw_needs_calib_and_camera_together(tmp_path: Path) -> None:
    line = one_line(run("draw", "--camera", "0", home=tmp_path))
    assert line.startswith("draw: give both --calib DIR|FILE and --camera N")


def test_calibrate_live_with_a_missing_video_file(tmp_path: Path) -> None:
    for method, out in (("paper", "c.yaml"), ("best", "c")):
        line = one_line(run("calibrate", "--camera", str(tmp_path / "none.mp4"), "--out",
                            str(tmp_path / out), "--method", method, home=tmp_path))
        assert line.startswith(f"{tmp_path / 'none.mp4'}: cannot be opened")
    assert not (tmp_path / "c").exists()


def test_calibrate_best_refuses_a_yaml_file_before_it_starts(tmp_path: Path) -> None:
    # The default method is best: its calibration is a folder, so an old `--out calib.yaml`
    # is refused before the camera opens, naming both ways out.
    line = one_line(run("calibrate", "--camera", str(tmp_path / "none.mp4"), "--out",
                        str(tmp_path / "c.yaml"), home=tmp_path))
    assert line == (f"{tmp_path / 'c.yaml'}: a best calibration is a folder, not a file; give "
                    "--out a new folder (e.g. calib/), or --method paper for the paper's YAML "
                    "file")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("mine")
    line = one_line(run("calibrate", "--camera", "synthetic", "--out", str(tmp_path / "full"),
                        home=tmp_path))
    assert line.startswith(f"{tmp_path / 'full'}: folder is not empty and holds no calibration")
    assert (tmp_path / "full" / "notes.txt").read_text() == "mine"
