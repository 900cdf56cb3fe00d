"""The touchset reader/writer: round trip, and every malformed field named in the error."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hapticchat.errors import TouchsetError
from hapticchat.settings import ScreenSettings
from hapticchat.sim.touchset import CameraSize, TouchPoint, TouchsetWriter, read_touchset


def make(tmp_path: Path) -> Path:
    img = np.zeros((72, 128, 3), np.uint8)
    img[10:20, 30:40] = (10, 200, 30)
    w = TouchsetWriter(tmp_path / "ts", screen=ScreenSettings(), camera=CameraSize(128, 72),
                       source={"kind": "test", "seed": 1})
    w.add_pattern("triangle", np.full((64, 64, 3), 255, np.uint8), img)
    w.add_reference(640.0, 341.333, img)
    w.add_reference(741.0, 750.933, img, displayed="black")
    w.add_frame(img, TouchPoint(610.0, 802.0), group={"background": "black", "user": "0"})
    w.add_frame(img, None, hover_mm=12.0, group={"background": "chat-2", "user": "3"})
    w.add_frame(img, None)
    w.close()
    return tmp_path / "ts"


def test_round_trip(tmp_path: Path) -> None:
    ts = read_touchset(make(tmp_path))
    assert ts.screen == ScreenSettings()
    assert ts.camera == CameraSize(128, 72)
    assert ts.pattern("triangle").captured == "calib/triangle.png"
    assert [(r.x_px, r.y_px) for r in ts.references] == [(640.0, 341.333), (741.0, 750.933)]
    assert ts.frames[0].touch == TouchPoint(610.0, 802.0)
    assert (ts.frames[0].background, ts.frames[0].user) == ("black", "0")
    assert ts.frames[1].touch is None and ts.frames[1].hover_mm == 12.0
    assert ts.frames[2].hover_mm is None
    image = ts.load_image(ts.frames[0].image)
    assert image.shape == (72, 128, 3) and tuple(image[15, 35]) == (10, 200, 30)
    assert ts.source == {"kind": "test", "seed": 1}


def edit(root: Path, change: Any) -> None:
    path = root / "touchset.json"
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(format="touchset/2"), "format: expected 'touchset/1'"),
        (lambda d: d["screen"].update(width_mm="wide"), "screen.width_mm: expected a positive"),
        (lambda d: d["screen"].pop("height_px"), "screen.height_px: missing"),
        (lambda d: d["camera"].update(fps=30), "camera.fps: unknown field"),
        (lambda d: d.update(patterns=[]), "patterns: the required 'triangle' pattern is missing"),
        (lambda d: d["references"].pop(), "references: expected 2..9 reference touches, got 1"),
        (lambda d: d["references"][1].update(image="calib/nope.png"),
         "references[1].image: image 'calib/nope.png' does not exist"),
        (lambda d: d["frames"][0]["touch"].update(x_px=None), "frames[0].touch.x_px: expected a"),
        (lambda d: d["frames"][0].update(hover_mm=3.0), "frames[0].hover_mm: only frames with"),
        (lambda d: d["frames"][1].update(group={"user": 3}), "frames[1].group: expected an object"),
        (lambda d: d["frames"][2].update(image="../../etc/passwd"), "frames[2].image: '../../etc"),
    ],
)
def test_malformed_fields_are_named(tmp_path: Path, change: Any, message: str) -> None:
    root = make(tmp_path)
    edit(root, change)
    with pytest.raises(TouchsetError) as info:
        read_touchset(root)
    assert str(info.value).startswith(f"{root / 'touchset.json'}: {message}"), str(info.value)


def test_not_a_touchset(tmp_path: Path) -> None:
    with pytest.raises(TouchsetError, match="no such file"):
        read_touchset(tmp_path)
    (tmp_path / "touchset.json").write_text("{nope")
    with pytest.raises(TouchsetError, match="line 1: not valid JSON"):
        read_touchset(tmp_path)
