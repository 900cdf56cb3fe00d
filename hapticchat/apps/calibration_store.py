"""Saved touch calibrations of both methods: the paper's YAML file, the best tracker's folder.

The paper's calibration is a handful of numbers (eqs. 5, 7, 11-14) and is saved as YAML. The
best tracker's is saved as what it was fitted from: a *calibration directory* in the touchset
format (the patterns triangle, white, black, red, green and blue, displayed and captured, and
every reference touch with the image the screen showed during it; no test frames) plus
`calibration.yaml`, a summary for people that loading ignores. Loading refits from the captures
(`best_calibration_from_touchset`), so a better algorithm improves old calibrations.

`StagedCalibration` writes a directory beside the target and fits it; only `commit` moves it
into place, so a failed or abandoned calibration never replaces a good one, and what was
verified is exactly what a later load refits. `load_tracker` opens either kind by what the path
is: a folder is a best calibration, a file the paper's YAML.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml

from hapticchat.errors import CalibrationError, TouchsetError
from hapticchat.settings import ScreenSettings, TrackerSettings
from hapticchat.sim.touchset import CameraSize, Touchset, TouchsetWriter, read_touchset
from hapticchat.touch.best.calibration import BestCalibration
from hapticchat.touch.best.setup import AnyTracker, best_calibration_from_touchset
from hapticchat.touch.best.tracker import BestTracker
from hapticchat.touch.calibration import Calibration, calibration_from_dict, calibration_to_dict
from hapticchat.touch.tracker import TouchTracker

__all__ = ["BEST_PATTERNS", "SUMMARY_NAME", "BestCaptures", "LoadedCalibration",
           "ReferenceTouch", "ScreenCapture", "StagedCalibration", "captures_from_touchset",
           "check_best_out", "describe_best", "load_best_calibration", "load_calibration",
           "load_tracker", "save_calibration", "write_reference"]

BEST_PATTERNS = ("triangle", "white", "black", "red", "green", "blue")
REQUIRED_PATTERNS = ("triangle", "white", "black")   # red, green, blue add the screen model
MIN_REFERENCES = 4                                   # a homography has 8 unknowns
SUMMARY_NAME = "calibration.yaml"
SUMMARY_FORMAT = "hapticchat-best-calibration/1"


def _redo(path: Path) -> str:
    return f"make a new one with `hapticchat calibrate --camera 0 --out {path}`"


@dataclass(frozen=True, eq=False)
class ScreenCapture:
    """A calibration screen: what was displayed (screen pixels) and what the camera saw."""

    name: str
    displayed: np.ndarray
    captured: np.ndarray


@dataclass(frozen=True, eq=False)
class ReferenceTouch:
    """A finger resting on a known screen point, and what the screen showed meanwhile."""

    x_px: float
    y_px: float
    image: np.ndarray
    displayed: np.ndarray


@dataclass(frozen=True, eq=False)
class BestCaptures:
    """Everything the best tracker is calibrated from."""

    screen: ScreenSettings
    patterns: tuple[ScreenCapture, ...]
    references: tuple[ReferenceTouch, ...]


# --- the paper's YAML ----------------------------------------------------------------------------


def save_calibration(calibration: Calibration, path: Path) -> None:
    text = "# hapticchat touch calibration (`hapticchat calibrate`)\n" + yaml.safe_dump(
        calibration_to_dict(calibration), sort_keys=False)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise CalibrationError(f"{path}: cannot write ({exc.strerror})") from exc


def load_calibration(path: Path) -> Calibration:
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise CalibrationError(
            f"{path}: cannot read ({exc.strerror}); make one with `hapticchat calibrate`"
        ) from exc
    except yaml.YAMLError as exc:
        raise CalibrationError(f"{path}: not valid YAML; make a new one with "
                               "`hapticchat calibrate`") from exc
    return calibration_from_dict(data, source=str(path))


# --- the best tracker's directory ----------------------------------------------------------------


def _is_calibration_dir(path: Path) -> bool:
    """A folder holding a touchset without test frames (ours to replace, never a recording)."""
    try:
        data = json.loads((path / "touchset.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(data, dict) and data.get("frames") == []


def check_best_out(out: Path) -> None:
    """Fail now, not after the user touched every dot, if `out` cannot take a best calibration."""
    fix = "give --out a new folder (e.g. calib/), or --method paper for the paper's YAML file"
    if out.is_file() or (not out.exists() and out.suffix.lower() in (".yaml", ".yml")):
        raise CalibrationError(f"{out}: a best calibration is a folder, not a file; {fix}")
    if out.is_dir() and any(out.iterdir()) and not _is_calibration_dir(out):
        raise CalibrationError(f"{out}: folder is not empty and holds no calibration; {fix}")


def _write_captures(directory: Path, captures: BestCaptures) -> None:
    height_px, width_px = captures.patterns[0].captured.shape[:2]
    writer = TouchsetWriter(directory, screen=captures.screen,
                            camera=CameraSize(width_px, height_px),
                            source={"kind": "calibration", "method": "best",
                                    "generator": "hapticchat calibrate"})
    for pattern in captures.patterns:
        writer.add_pattern(pattern.name, pattern.displayed, pattern.captured)
    for ref in captures.references:
        write_reference(writer, ref, captures.patterns)
    writer.close()


def write_reference(writer: TouchsetWriter, ref: ReferenceTouch,
                    patterns: Sequence[ScreenCapture]) -> None:
    """Add `ref` naming what the screen showed: a pattern already written that shows the same
    image (the black screen), else its own pattern (`TouchsetWriter.add_shown_reference`)."""
    same = next((p.name for p in patterns if p.displayed.shape == ref.displayed.shape
                 and np.array_equal(p.displayed, ref.displayed)), None)
    if same is not None:
        writer.add_reference(ref.x_px, ref.y_px, ref.image, displayed=same)
    else:
        writer.add_shown_reference(ref.x_px, ref.y_px, ref.image, ref.displayed)


def load_best_calibration(directory: Path) -> BestCalibration:
    """Refit the best tracker's calibration from a calibration directory's captures."""
    if not directory.is_dir():
        raise CalibrationError(f"{directory}: no such calibration folder; {_redo(directory)}")
    if not (directory / "touchset.json").is_file():
        raise CalibrationError(f"{directory}: not a calibration folder (no touchset.json); "
                               f"{_redo(directory)}")
    try:
        touchset = read_touchset(directory)
    except TouchsetError as exc:
        raise CalibrationError(f"{exc}; {_redo(directory)}") from exc
    names = {p.name for p in touchset.patterns}
    missing = [name for name in REQUIRED_PATTERNS if name not in names]
    if missing:
        raise CalibrationError(f"{directory}: the {', '.join(missing)} capture is missing; "
                               f"{_redo(directory)}")
    if len(touchset.references) < MIN_REFERENCES:
        raise CalibrationError(
            f"{directory}: {len(touchset.references)} reference touches, the best tracker "
            f"needs at least {MIN_REFERENCES}; {_redo(directory)}")
    return best_calibration_from_touchset(touchset)


def captures_from_touchset(touchset: Touchset) -> BestCaptures:
    """The calibration captures of a rendered or recorded touchset (its frames left out)."""
    names = {p.name for p in touchset.patterns}
    missing = [name for name in REQUIRED_PATTERNS if name not in names]
    if missing:
        raise CalibrationError(
            f"{touchset.root}: no {', '.join(missing)} capture, which the best tracker needs; "
            "record the touchset with `hapticchat record`, or use --method paper")
    if len(touchset.references) < MIN_REFERENCES:
        raise CalibrationError(
            f"{touchset.root}: {len(touchset.references)} reference touches, the best tracker "
            f"needs at least {MIN_REFERENCES}; record the touchset with `hapticchat record`, "
            "or use --method paper")
    load = touchset.load_image
    patterns = tuple(ScreenCapture(name, load(touchset.pattern(name).displayed),
                                   load(touchset.pattern(name).captured))
                     for name in BEST_PATTERNS if name in names)
    black = np.zeros((touchset.screen.height_px, touchset.screen.width_px, 3), np.uint8)
    # A reference shows black unless it names a pattern (the touchset format's default).
    refs = tuple(ReferenceTouch(r.x_px, r.y_px, load(r.image),
                                load(touchset.pattern(r.displayed).displayed)
                                if r.displayed in names else black)
                 for r in touchset.references)
    return BestCaptures(touchset.screen, patterns, refs)


def summary(calibration: BestCalibration, *,
            verification: Sequence[Mapping[str, float | None]] | None = None) -> dict[str, Any]:
    """The human-readable `calibration.yaml` (loading refits from the captures instead)."""
    cal = calibration
    data: dict[str, Any] = {
        "format": SUMMARY_FORMAT, "method": "best",
        "screen": dataclasses.asdict(cal.screen),
        "camera": {"width_px": cal.camera_width_px, "height_px": cal.camera_height_px},
        "border": {"v_px_at_centre": round(cal.border_a_px + cal.border_b
                                           * (cal.camera_width_px - 1) / 2, 2),
                   "roll_deg": round(math.degrees(math.atan(cal.border_b)), 2)},
        "references_used": cal.references_used,
        "residual_mm": round(cal.residual_mm, 2),
        "touch_width_mm": round(cal.touch_width_mm, 2),
        "screen_model": cal.silhouette is not None,
    }
    if cal.silhouette is not None:
        data["silhouette"] = {"references_used": cal.silhouette.references_used,
                              "residual_mm": round(cal.silhouette.residual_mm, 2)}
    if verification is not None:
        errors = [e for v in verification if (e := v.get("error_mm")) is not None]
        data["verification"] = {
            "dots": len(verification), "found": len(errors),
            "median_error_mm": round(float(np.median(errors)), 2) if errors else None}
    return data


def describe_best(out: Path, calibration: BestCalibration, references: int) -> str:
    """The one-line summary `hapticchat calibrate` prints for a best calibration."""
    cal = calibration
    model = "yes" if cal.silhouette is not None else "no (no red/green/blue captures)"
    return (f"{out}: best calibration folder: border row "
            f"{cal.border_a_px + cal.border_b * (cal.camera_width_px - 1) / 2:.1f} px at the "
            f"centre, roll {math.degrees(math.atan(cal.border_b)):.1f}°, "
            f"{cal.references_used} of {references} references fit the map within "
            f"{cal.residual_mm:.2f} mm (median), touch width {cal.touch_width_mm:.1f} mm, "
            f"screen model {model}")


class StagedCalibration:
    """Captures written beside `out` and fitted; `commit` puts them at `out`, `discard` drops."""

    def __init__(self, out: Path, captures: BestCaptures) -> None:
        check_best_out(out)
        if len(captures.references) < MIN_REFERENCES:
            raise CalibrationError(
                f"{len(captures.references)} reference touches were captured, the best tracker "
                f"needs at least {MIN_REFERENCES}: touch the dots the camera sees (or tilt it "
                "down a little) and calibrate again")
        self.out = out
        self.committed = False
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            self.path = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".partial",
                                              dir=out.parent))
        except OSError as exc:
            raise CalibrationError(f"{out}: cannot write ({exc.strerror})") from exc
        try:
            _write_captures(self.path, captures)
            self.calibration = load_best_calibration(self.path)
        except BaseException:
            self.discard()
            raise

    def commit(self, verification: Sequence[Mapping[str, float | None]] | None = None) -> Path:
        text = ("# hapticchat best calibration: a summary for people; `--calib` refits from the "
                "captures in this folder\n" + yaml.safe_dump(
                    summary(self.calibration, verification=verification), sort_keys=False))
        (self.path / SUMMARY_NAME).write_text(text, encoding="utf-8")
        check_best_out(self.out)   # the folder may have changed while the user touched dots
        old = None
        if self.out.exists():
            old = self.out.with_name(f".{self.out.name}.old-{self.path.name}")
            self.out.rename(old)
        self.path.rename(self.out)
        self.committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.out

    def discard(self) -> None:
        with contextlib.suppress(OSError):
            shutil.rmtree(self.path)


# --- either kind -------------------------------------------------------------------------------


@dataclass(frozen=True)
class LoadedCalibration:
    """A saved calibration opened as a tracker of its own method."""

    path: Path
    method: Literal["paper", "best"]
    tracker: AnyTracker
    border_v_px: float   # the bottom border's row at the image's centre column

    def note(self, configured: str) -> str | None:
        """One line when the calibration's method is not the configured one (it wins)."""
        if self.method == configured:
            return None
        kind = "folder (method best)" if self.method == "best" else "file (method paper)"
        return (f"{self.path}: a calibration {kind}: tracking with method {self.method} "
                f"(tracker.method is {configured})")


def load_tracker(path: Path, settings: TrackerSettings) -> LoadedCalibration:
    """The tracker a saved calibration makes: a folder → best, a YAML file → paper."""
    if path.is_dir():
        best = load_best_calibration(path)
        centre_v = best.border_a_px + best.border_b * (best.camera_width_px - 1) / 2
        return LoadedCalibration(path, "best", BestTracker(best), centre_v)
    if not path.exists():
        flag = " --method paper" if path.suffix.lower() in (".yaml", ".yml") else ""
        raise CalibrationError(f"{path}: no such calibration; make one with "
                               f"`hapticchat calibrate --camera 0{flag} --out {path}`")
    calibration = load_calibration(path)
    paper = dataclasses.replace(settings, method="paper")
    return LoadedCalibration(path, "paper", TouchTracker(calibration, paper),
                             calibration.border_v_px)
