"""The saved best calibration: a folder of captures (touchset/1, no frames) that refits on load.

Captures are rendered by `hapticchat.sim` as the live flow makes them (the plain screens, nine
references on black and two on their dot screens); the tracker from the loaded folder must
locate rendered touches exactly as the tracker calibrated from the captures in memory, and
within a few millimetres of the truth. Errors a user can cause are one-line `CalibrationError`s.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml

from hapticchat.apps.calibration_store import (
    BEST_PATTERNS,
    SUMMARY_NAME,
    BestCaptures,
    ReferenceTouch,
    ScreenCapture,
    StagedCalibration,
    check_best_out,
    load_best_calibration,
    load_tracker,
)
from hapticchat.errors import CalibrationError
from hapticchat.settings import ScreenSettings, TrackerSettings
from hapticchat.sim import Finger, Renderer, SceneSpec
from hapticchat.sim.backgrounds import load_background
from hapticchat.sim.touchset import read_touchset
from hapticchat.touch.best import BestTracker, calibrate_best
from hapticchat.touch.calibration import ReferenceCapture
from hapticchat.ui.screens import best_reference_points, dot_screen, triangle_pattern

SCREEN = ScreenSettings()
MM_X, MM_Y = SCREEN.mm_per_px_x, SCREEN.mm_per_px_y
TOUCHES_MM = [(190.0, 150.0), (150.0, 210.0), (240.0, 250.0)]


@pytest.fixture(scope="module")
def renderer() -> Renderer:
    return Renderer(SceneSpec.default_for(SCREEN))


@pytest.fixture(scope="module")
def captures(renderer: Renderer) -> BestCaptures:
    rng = np.random.default_rng(11)
    screens = [("triangle", triangle_pattern(SCREEN))] + [
        (name, load_background(name, SCREEN)) for name in BEST_PATTERNS[1:]]
    patterns = tuple(ScreenCapture(name, shown, renderer.render(shown, None, rng).image)
                     for name, shown in screens)
    black = load_background("black", SCREEN)
    refs = []
    for k, point in enumerate(best_reference_points(SCREEN)):
        # Two references keep their dot screen (the flow's fallback when the finger moved as
        # the dot went away): they are saved with a pattern of their own.
        shown = dot_screen(SCREEN, point) if k in (3, 6) else black
        finger = Finger(point.x_px * MM_X, point.y_px * MM_Y)
        refs.append(ReferenceTouch(point.x_px, point.y_px,
                                   renderer.render(shown, finger, rng).image, shown))
    return BestCaptures(SCREEN, patterns, tuple(refs))


def in_memory(captures: BestCaptures) -> BestTracker:
    """The tracker straight from the arrays, as `calibrate_best` takes them."""
    image = {p.name: p.captured for p in captures.patterns}
    refs = [ReferenceCapture(r.image, r.x_px, r.y_px) for r in captures.references]
    return BestTracker(calibrate_best(
        image["triangle"], image["white"], image["black"], refs, SCREEN,
        colours=(image["red"], image["green"], image["blue"]),
        reference_displayed=[r.displayed for r in captures.references]))


def test_a_saved_folder_refits_to_the_tracker_of_its_captures(
        captures: BestCaptures, renderer: Renderer, tmp_path: Path) -> None:
    out = tmp_path / "calib"
    StagedCalibration(out, captures).commit()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["calib"]  # no staging left
    touchset = read_touchset(out)  # a valid touchset/1 with zero frames
    assert touchset.frames == ()
    assert [p.name for p in touchset.patterns] == [*BEST_PATTERNS, "ref_3", "ref_6"]
    assert [r.displayed for r in touchset.references] == [
        "ref_3" if k == 3 else "ref_6" if k == 6 else "black" for k in range(9)]
    assert np.array_equal(touchset.load_image(touchset.pattern("ref_3").displayed),
                          captures.references[3].displayed)
    assert yaml.safe_load((out / SUMMARY_NAME).read_text())["references_used"] >= 8

    loaded = load_tracker(out, TrackerSettings())
    assert loaded.method == "best" and loaded.note("best") is None
    assert isinstance(loaded.tracker, BestTracker)
    direct = in_memory(captures)
    photo = load_background("chat-2", SCREEN)
    for k, (x_mm, y_mm) in enumerate(TOUCHES_MM):
        for shown in (load_background("black", SCREEN), photo):
            image = renderer.render(shown, Finger(x_mm, y_mm), np.random.default_rng(k)).image
            for displayed in (shown, None):  # the silhouette path and the colour path
                a = direct.process(image, 0.0, displayed)
                b = loaded.tracker.process(image, 0.0, displayed)
                assert a is not None and b is not None
                assert (b.x_mm, b.y_mm) == (a.x_mm, a.y_mm)
                if displayed is not None or shown is not photo:
                    # By colour a photo behind the finger can mislead; told what the screen
                    # shows, and on black either way, the tracker is within 2 mm.
                    assert abs(b.x_mm - x_mm) <= 2.0 and abs(b.y_mm - y_mm) <= 2.0, (
                        x_mm, y_mm, b.x_mm, b.y_mm)


def test_saving_again_replaces_a_calibration_but_never_other_folders(
        captures: BestCaptures, tmp_path: Path) -> None:
    out = tmp_path / "calib"
    StagedCalibration(out, captures).commit()
    first = (out / "touchset.json").stat().st_mtime_ns
    StagedCalibration(out, captures).commit()
    assert (out / "touchset.json").stat().st_mtime_ns >= first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["calib"]
    staged = StagedCalibration(out, captures)
    staged.discard()  # "Calibrate again": the old calibration stays, nothing is left beside it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["calib"]
    read_touchset(out)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("x")
    with pytest.raises(CalibrationError, match="folder is not empty and holds no calibration"):
        StagedCalibration(mine, captures)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]


def test_user_errors_are_one_line_calibration_errors(captures: BestCaptures,
                                                     tmp_path: Path) -> None:
    def message(call: Callable[[], object]) -> str:
        with pytest.raises(CalibrationError) as info:
            call()
        text = str(info.value)
        assert "\n" not in text
        return text

    missing = tmp_path / "nowhere"
    assert message(lambda: load_tracker(missing, TrackerSettings())) == (
        f"{missing}: no such calibration; make one with `hapticchat calibrate --camera 0 "
        f"--out {missing}`")
    assert message(lambda: load_best_calibration(missing)) == (
        f"{missing}: no such calibration folder; make a new one with `hapticchat calibrate "
        f"--camera 0 --out {missing}`")
    assert "--method paper --out" in message(
        lambda: load_tracker(tmp_path / "c.yaml", TrackerSettings()))
    empty = tmp_path / "empty"
    empty.mkdir()
    assert message(lambda: load_tracker(empty, TrackerSettings())).startswith(
        f"{empty}: not a calibration folder (no touchset.json); make a new one with")

    out = tmp_path / "calib"
    StagedCalibration(out, captures).commit()
    data = json.loads((out / "touchset.json").read_text())
    data["patterns"] = [p for p in data["patterns"] if p["name"] != "white"]
    (out / "touchset.json").write_text(json.dumps(data))
    assert message(lambda: load_best_calibration(out)) == (
        f"{out}: the white capture is missing; make a new one with `hapticchat calibrate "
        f"--camera 0 --out {out}`")

    few = BestCaptures(SCREEN, captures.patterns, captures.references[:3])
    assert message(lambda: StagedCalibration(tmp_path / "few", few)) == (
        "3 reference touches were captured, the best tracker needs at least 4: touch the dots "
        "the camera sees (or tilt it down a little) and calibrate again")
    data["references"] = data["references"][:3]
    data["patterns"] = [{"name": "white", "displayed": "patterns/white.png",
                         "captured": "calib/white.png"}, *data["patterns"]]
    (out / "touchset.json").write_text(json.dumps(data))
    assert message(lambda: load_best_calibration(out)) == (
        f"{out}: 3 reference touches, the best tracker needs at least 4; make a new one with "
        f"`hapticchat calibrate --camera 0 --out {out}`")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["calib", "empty"]


def test_the_output_is_checked_before_anything_is_captured(tmp_path: Path) -> None:
    (tmp_path / "old.yaml").write_text("x")
    for path in (tmp_path / "old.yaml", tmp_path / "new.yaml"):
        with pytest.raises(CalibrationError, match=r"a best calibration is a folder, not a "
                           r"file; give --out a new folder \(e.g. calib/\), or --method paper"):
            check_best_out(path)
    check_best_out(tmp_path / "new")
    (tmp_path / "blank").mkdir()
    check_best_out(tmp_path / "blank")
