"""The touchset format (`touchset/1`): the only code that knows its JSON.

A touchset is a folder of touch-camera images with ground truth (see docs/evaluation.md and the
format page it cites). `read_touchset` validates everything before returning frozen dataclasses
and rejects anything else with a `TouchsetError` naming the file and the field;
`TouchsetWriter` writes images as they are produced and `touchset.json` on `close()`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from hapticchat.errors import TouchsetError
from hapticchat.settings import ScreenSettings

__all__ = [
    "FORMAT",
    "CameraSize",
    "FrameEntry",
    "Pattern",
    "Reference",
    "TouchPoint",
    "Touchset",
    "TouchsetWriter",
    "read_touchset",
]

FORMAT = "touchset/1"
MAX_REFERENCES = 9


@dataclass(frozen=True)
class CameraSize:
    width_px: int
    height_px: int


@dataclass(frozen=True)
class Pattern:
    """A calibration pattern: what the screen displayed and what the camera captured."""

    name: str
    displayed: str
    captured: str


@dataclass(frozen=True)
class Reference:
    """A reference touch at a known screen point (screen pixels)."""

    x_px: float
    y_px: float
    image: str
    displayed: str = "black"


@dataclass(frozen=True)
class TouchPoint:
    x_px: float
    y_px: float


@dataclass(frozen=True)
class FrameEntry:
    """One test frame: a true touch point, or `None` for an empty scene or a hover."""

    image: str
    touch: TouchPoint | None
    hover_mm: float | None = None
    group: Mapping[str, str] = field(default_factory=dict)

    @property
    def background(self) -> str:
        return self.group.get("background", "")

    @property
    def user(self) -> str:
        return self.group.get("user", "")


@dataclass(frozen=True)
class Touchset:
    root: Path
    screen: ScreenSettings
    camera: CameraSize
    patterns: tuple[Pattern, ...]
    references: tuple[Reference, ...]
    frames: tuple[FrameEntry, ...]
    source: Mapping[str, Any] = field(default_factory=dict)

    def pattern(self, name: str) -> Pattern:
        for pattern in self.patterns:
            if pattern.name == name:
                return pattern
        raise TouchsetError(f"{self.root / 'touchset.json'}: patterns: no pattern named {name!r}")

    def displayed_name(self, entry: FrameEntry) -> str | None:
        """The pattern showing what the screen displayed during `entry`: the one named like
        the frame's background group, if the touchset has it (our convention for touchset/1)."""
        name = entry.group.get("background")
        return name if name is not None and any(p.name == name for p in self.patterns) else None

    def load_image(self, relative: str) -> np.ndarray:
        """The BGR image at `relative` inside the touchset."""
        path = self.root / relative
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise TouchsetError(f"{path}: cannot be read as an image")
        return image


# --- reading -------------------------------------------------------------------------------------


class _Reader:
    def __init__(self, root: Path) -> None:
        self.root = root
        self.file = root / "touchset.json"

    def fail(self, where: str, what: str) -> TouchsetError:
        return TouchsetError(f"{self.file}: {where}: {what}")

    def mapping(self, value: Any, where: str, keys: set[str], optional: set[str]) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected an object, got {_show(value)}")
        for key in value:
            if key not in keys | optional:
                raise self.fail(f"{where}.{key}", "unknown field")
        for key in keys:
            if key not in value:
                raise self.fail(f"{where}.{key}", "missing")
        return value

    def number(self, value: Any, where: str, *, positive: bool = False) -> float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not ok or not math.isfinite(value) or (positive and value <= 0):
            kind = "a positive number" if positive else "a number"
            raise self.fail(where, f"expected {kind}, got {_show(value)}")
        return float(value)

    def integer(self, value: Any, where: str) -> int:
        if not isinstance(value, int) or isinstance(value, bool) or value <= 0:
            raise self.fail(where, f"expected a positive integer, got {_show(value)}")
        return value

    def text(self, value: Any, where: str) -> str:
        if not isinstance(value, str) or not value:
            raise self.fail(where, f"expected a non-empty string, got {_show(value)}")
        return value

    def image(self, value: Any, where: str) -> str:
        relative = self.text(value, where)
        path = (self.root / relative).resolve()
        if self.root.resolve() not in path.parents:
            raise self.fail(where, f"{relative!r} points outside the touchset")
        if not path.is_file():
            raise self.fail(where, f"image {relative!r} does not exist")
        return relative

    def list(self, value: Any, where: str) -> Sequence[Any]:
        if not isinstance(value, list):
            raise self.fail(where, f"expected a list, got {_show(value)}")
        return value


def read_touchset(directory: str | Path) -> Touchset:
    """Read and validate the touchset in `directory`."""
    root = Path(directory)
    r = _Reader(root)
    if not r.file.is_file():
        raise TouchsetError(f"{r.file}: no such file (is {root} a touchset folder?)")
    try:
        data = json.loads(r.file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise TouchsetError(f"{r.file}: cannot read ({exc})") from exc
    except json.JSONDecodeError as exc:
        raise TouchsetError(f"{r.file}: line {exc.lineno}: not valid JSON ({exc.msg})") from exc

    top = r.mapping(
        data, "(top level)", {"format", "screen", "camera", "patterns", "references", "frames"},
        {"source"},
    )
    if top["format"] != FORMAT:
        raise r.fail("format", f"expected {FORMAT!r}, got {_show(top['format'])}")

    screen_keys = {"width_mm", "height_mm", "width_px", "height_px"}
    s = r.mapping(top["screen"], "screen", screen_keys, set())
    screen = ScreenSettings(
        width_mm=r.number(s["width_mm"], "screen.width_mm", positive=True),
        height_mm=r.number(s["height_mm"], "screen.height_mm", positive=True),
        width_px=r.integer(s["width_px"], "screen.width_px"),
        height_px=r.integer(s["height_px"], "screen.height_px"),
    )
    c = r.mapping(top["camera"], "camera", {"width_px", "height_px"}, set())
    camera = CameraSize(r.integer(c["width_px"], "camera.width_px"),
                        r.integer(c["height_px"], "camera.height_px"))

    patterns = []
    for i, item in enumerate(r.list(top["patterns"], "patterns")):
        w = f"patterns[{i}]"
        p = r.mapping(item, w, {"name", "displayed", "captured"}, set())
        patterns.append(Pattern(r.text(p["name"], f"{w}.name"),
                                r.image(p["displayed"], f"{w}.displayed"),
                                r.image(p["captured"], f"{w}.captured")))
    if "triangle" not in {p.name for p in patterns}:
        raise r.fail("patterns", "the required 'triangle' pattern is missing")

    references = []
    items = r.list(top["references"], "references")
    if not 2 <= len(items) <= MAX_REFERENCES:
        expected = f"expected 2..{MAX_REFERENCES} reference touches"
        raise r.fail("references", f"{expected}, got {len(items)}")
    for i, item in enumerate(items):
        w = f"references[{i}]"
        ref = r.mapping(item, w, {"x_px", "y_px", "image"}, {"displayed"})
        references.append(Reference(
            r.number(ref["x_px"], f"{w}.x_px"), r.number(ref["y_px"], f"{w}.y_px"),
            r.image(ref["image"], f"{w}.image"),
            r.text(ref.get("displayed", "black"), f"{w}.displayed"),
        ))

    frames = []
    for i, item in enumerate(r.list(top["frames"], "frames")):
        w = f"frames[{i}]"
        f = r.mapping(item, w, {"image", "touch"}, {"hover_mm", "group"})
        touch = None
        if f["touch"] is not None:
            t = r.mapping(f["touch"], f"{w}.touch", {"x_px", "y_px"}, set())
            touch = TouchPoint(r.number(t["x_px"], f"{w}.touch.x_px"),
                               r.number(t["y_px"], f"{w}.touch.y_px"))
        hover = None
        if f.get("hover_mm") is not None:
            if touch is not None:
                raise r.fail(f"{w}.hover_mm", "only frames with touch null may hover")
            hover = r.number(f["hover_mm"], f"{w}.hover_mm", positive=True)
        group = f.get("group", {})
        if not isinstance(group, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in group.items()
        ):
            raise r.fail(f"{w}.group", f"expected an object of strings, got {_show(group)}")
        frames.append(FrameEntry(r.image(f["image"], f"{w}.image"), touch, hover, dict(group)))

    source = top.get("source", {})
    if not isinstance(source, dict):
        raise r.fail("source", f"expected an object, got {_show(source)}")
    return Touchset(root, screen, camera, tuple(patterns), tuple(references), tuple(frames),
                    source)


def _show(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


# --- writing -------------------------------------------------------------------------------------


class TouchsetWriter:
    """Writes a touchset image by image; `close()` writes `touchset.json` last.

    Writing the JSON last means an interrupted render never leaves a folder that reads as a
    complete touchset.
    """

    def __init__(self, directory: str | Path, *, screen: ScreenSettings, camera: CameraSize,
                 source: Mapping[str, Any] | None = None) -> None:
        self.root = Path(directory)
        self.screen = screen
        self.camera = camera
        self.source = dict(source or {})
        self._patterns: list[dict[str, Any]] = []
        self._references: list[dict[str, Any]] = []
        self._frames: list[dict[str, Any]] = []
        for sub in ("patterns", "calib", "frames"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)

    def _write(self, relative: str, image: np.ndarray) -> str:
        path = self.root / relative
        if not cv2.imwrite(str(path), image):
            raise TouchsetError(f"{path}: cannot write image")
        return relative

    def add_pattern(self, name: str, displayed: np.ndarray, captured: np.ndarray) -> None:
        self._patterns.append({
            "name": name,
            "displayed": self._write(f"patterns/{name}.png", displayed),
            "captured": self._write(f"calib/{name}.png", captured),
        })

    def add_reference(self, x_px: float, y_px: float, image: np.ndarray, *,
                      displayed: str = "black") -> None:
        k = len(self._references)
        self._references.append({
            "x_px": round(float(x_px), 3), "y_px": round(float(y_px), 3),
            "image": self._write(f"calib/ref_{k}.png", image), "displayed": displayed,
        })

    def add_shown_reference(self, x_px: float, y_px: float, image: np.ndarray,
                            shown: np.ndarray) -> str:
        """A reference touched while the screen showed `shown` (e.g. its dot); returns the name.

        The reference's `displayed` names a pattern `ref_<k>` whose displayed image is `shown`
        and whose capture is the reference's own image (one file for both: the camera saw
        exactly that while the screen showed it), so a reader knows what was on screen."""
        k = len(self._references)
        name = f"ref_{k}"
        self.add_reference(x_px, y_px, image, displayed=name)
        self._patterns.append({
            "name": name,
            "displayed": self._write(f"patterns/{name}.png", shown),
            "captured": self._references[-1]["image"],
        })
        return name

    def add_frame(self, image: np.ndarray, touch: TouchPoint | None, *,
                  hover_mm: float | None = None, group: Mapping[str, str] | None = None) -> None:
        entry: dict[str, Any] = {
            "image": self._write(f"frames/{len(self._frames):05d}.png", image),
            "touch": None if touch is None else {"x_px": round(touch.x_px, 3),
                                                 "y_px": round(touch.y_px, 3)},
        }
        if hover_mm is not None:
            entry["hover_mm"] = round(float(hover_mm), 3)
        entry["group"] = dict(group or {})
        self._frames.append(entry)

    def close(self) -> Path:
        data = {
            "format": FORMAT,
            "screen": {"width_mm": self.screen.width_mm, "height_mm": self.screen.height_mm,
                       "width_px": self.screen.width_px, "height_px": self.screen.height_px},
            "camera": {"width_px": self.camera.width_px, "height_px": self.camera.height_px},
            "patterns": self._patterns,
            "references": self._references,
            "frames": self._frames,
            "source": self.source,
        }
        path = self.root / "touchset.json"
        path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
        return path
