"""The default method end to end on a rendered touchset: `calibrate --touchset` saves a best
calibration folder, `track --calib DIR` runs the best tracker, `--calib FILE` the paper's."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hapticchat.apps.calibration_store import BEST_PATTERNS
from hapticchat.sim.touchset import read_touchset

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.slow


def run(*args: str, home: Path) -> subprocess.CompletedProcess[str]:
    # XDG_CONFIG_HOME points at an empty folder: the defaults, whatever the user's file says.
    env = {**os.environ, "XDG_CONFIG_HOME": str(home)}
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], capture_output=True,
                          text=True, cwd=ROOT, timeout=300, check=False, env=env)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """paper-desktop's calibration captures and its first 8 frames (touches on black)."""
    out = tmp_path_factory.mktemp("rendered") / "ts"
    done = run("touchset", "render", "paper-desktop", "--out", str(out), "--limit", "8",
               home=out.parent)
    assert done.returncode == 0, done.stderr
    return out


def test_calibrate_saves_a_folder_and_track_runs_the_best_tracker_from_it(
        rendered: Path, tmp_path: Path) -> None:
    calib = tmp_path / "calib"
    done = run("calibrate", "--touchset", str(rendered), "--out", str(calib), home=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"{calib}: best calibration folder: border row ")
    assert "9 of 9 references" in done.stdout and "screen model yes" in done.stdout
    saved = read_touchset(calib)
    assert saved.frames == () and [p.name for p in saved.patterns] == list(BEST_PATTERNS)
    assert len(saved.references) == 9
    assert run("touchset", "check", str(calib), home=tmp_path).returncode == 0

    done = run("track", "--touchset", str(rendered), "--calib", str(calib), home=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # the calibration's method is the configured one
    lines = [json.loads(line) for line in done.stdout.splitlines()]
    truth = {f.image: f.touch for f in read_touchset(rendered).frames}
    assert [line["frame"] for line in lines] == list(truth)
    screen = saved.screen
    for line in lines:
        touch = truth[line["frame"]]
        assert touch is not None
        # The touchset names what its screen showed: the silhouette path, within 2 mm.
        assert abs(line["x_mm"] - touch.x_px * screen.mm_per_px_x) <= 2.0, line
        assert abs(line["y_mm"] - touch.y_px * screen.mm_per_px_y) <= 2.0, line

    # A still image of the screen is what the tracker is told instead.
    black = rendered / "patterns" / "black.png"
    same = run("track", "--touchset", str(rendered), "--calib", str(calib), "--displayed",
               str(black), home=tmp_path)
    assert same.returncode == 0 and same.stdout == done.stdout
    bad = run("track", "--touchset", str(rendered), "--calib", str(calib), "--displayed",
              str(tmp_path / "none.png"), home=tmp_path)
    assert bad.returncode == 1 and bad.stderr.strip().splitlines() == [
        f"{tmp_path / 'none.png'}: cannot read the displayed image (give a PNG or JPEG of what "
        "the screen shows)"]


def test_the_calibration_decides_the_method_and_says_so(rendered: Path, tmp_path: Path) -> None:
    calib, yaml_file = tmp_path / "calib", tmp_path / "calib.yaml"
    for args in (("--out", str(calib)), ("--out", str(yaml_file), "--method", "paper")):
        done = run("calibrate", "--touchset", str(rendered), *args, home=tmp_path)
        assert done.returncode == 0, done.stderr
    assert yaml.safe_load(yaml_file.read_text())["format"] == "hapticchat-calibration/1"
    paper_config = tmp_path / "paper.yaml"
    paper_config.write_text("tracker:\n  method: paper\n")
    done = run("track", "--touchset", str(rendered), "--calib", str(calib), "--config",
               str(paper_config), home=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == (f"{calib}: a calibration folder (method best): tracking "
                                   "with method best (tracker.method is paper)")
    assert len(done.stdout.splitlines()) == 8
    done = run("track", "--touchset", str(rendered), "--calib", str(yaml_file), home=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == (f"{yaml_file}: a calibration file (method paper): tracking "
                                   "with method paper (tracker.method is best)")
    assert json.loads(done.stdout.splitlines()[0])["frame"] == "frames/00000.png"


def test_a_touchset_without_the_best_captures_is_one_line_naming_the_fix(
        rendered: Path, tmp_path: Path) -> None:
    partial = tmp_path / "partial"
    shutil.copytree(rendered, partial)
    data = json.loads((partial / "touchset.json").read_text())
    data["patterns"] = [p for p in data["patterns"] if p["name"] != "white"]
    (partial / "touchset.json").write_text(json.dumps(data))
    for args in (("calibrate", "--touchset", str(partial), "--out", str(tmp_path / "c")),
                 ("bench", "accuracy", str(partial))):
        done = run(*args, home=tmp_path)
        assert done.returncode == 1, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "white" in lines[0] and "--method paper" in lines[0], lines
    assert not (tmp_path / "c").exists()
