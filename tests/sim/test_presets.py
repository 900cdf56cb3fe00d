"""Touchset presets, their plans and the `hapticchat touchset` commands end to end."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from hapticchat.errors import ConfigError
from hapticchat.paths import project_root
from hapticchat.sim.backgrounds import load_background, triangle_pattern
from hapticchat.sim.presets import load_preset, plan_touchset, reference_points_mm, visible
from hapticchat.sim.touchset import read_touchset


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "hapticchat", *args], cwd=project_root(),
                          capture_output=True, text=True, timeout=120)


def test_presets_mirror_the_papers_table_1() -> None:
    desktop, laptop = load_preset("paper-desktop"), load_preset("paper-laptop")
    plans = [plan_touchset(p, 0) for p in (desktop, laptop)]
    groups = [{(f.group["background"], f.group["user"]) for f in p.frames} for p in plans]
    assert len(groups[0]) == 6 and len(groups[1]) == 18  # the 24 rows
    total = sum(len(p.frames) for p in plans)
    assert 1600 <= total <= 1800
    for plan in plans:
        preset = plan.preset
        touches = [f for f in plan.frames if f.touching]
        assert all(visible(preset, f.finger.x_mm, f.finger.y_mm) for f in touches if f.finger)
        hovers = [f.finger.hover_mm for f in plan.frames if f.finger and not f.touching]
        assert hovers and all(5.0 <= h <= 20.0 for h in hovers)
        assert any(f.finger is None for f in plan.frames)
    skins = {u.skin for u in laptop.users}
    assert len(skins) == 9 and {"very-light", "very-dark"} <= skins
    assert {u.nail for u in laptop.users} == {"natural", "red"}
    assert len({u.radius_mm for u in laptop.users}) >= 5


def test_references_start_with_the_papers_two_and_stay_visible() -> None:
    preset = load_preset("paper-desktop")
    refs = reference_points_mm(preset)
    assert len(refs) == 9
    s = preset.scene.screen
    assert refs[0] == pytest.approx((190.0, 100.0))
    assert refs[1] == pytest.approx((190.0 + 101 * 380 / 1280, 220.0))
    assert all(visible(preset, x, y) for x, y in refs[2:])
    assert len({round(y) for _, y in refs[2:]}) == 3
    laptop = load_preset("paper-laptop")
    lr = reference_points_mm(laptop)
    ls = laptop.scene.screen
    assert lr[1][0] == pytest.approx(ls.width_mm / 2 + 101 * (1600 / 1280) * 345 / 1600)
    assert s.width_px == 1280


def test_plan_is_deterministic_per_seed() -> None:
    preset = load_preset("paper-laptop")
    a, b, c = plan_touchset(preset, 3), plan_touchset(preset, 3), plan_touchset(preset, 4)
    assert a.frames == b.frames
    assert a.frames != c.frames


def test_backgrounds_fit_the_screens_and_assets_stay_small() -> None:
    for name in ("paper-desktop", "paper-laptop"):
        screen = load_preset(name).scene.screen
        for bg in load_preset(name).backgrounds:
            img = load_background(bg, screen)
            assert img.shape == (screen.height_px, screen.width_px, 3)
    for path in (project_root() / "assets" / "backgrounds").glob("*.jpg"):
        assert path.stat().st_size <= 155_000, path.name
    tri = triangle_pattern(load_preset("paper-desktop").scene.screen)
    assert tri[5, 640].max() == 0 and tri[1000, 640].max() == 0  # inside, near the apex
    assert tri[1000, 100].min() == 255 and tri[1000, 1180].min() == 255


def test_bad_preset_is_one_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nscreen: {width_mm: 300}\nusers: []\nbackgrounds: [black]\n")
    with pytest.raises(ConfigError, match="users: expected a non-empty list"):
        load_preset(str(bad))
    result = run_cli("touchset", "render", "no-such-preset", "--out", str(tmp_path / "o"))
    assert result.returncode == 2
    assert "no such preset" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.slow
def test_render_check_sheet_round_trip(tmp_path: Path) -> None:
    out = tmp_path / "ts"
    result = run_cli("touchset", "render", "paper-laptop", "--out", str(out), "--seed", "5",
                     "--limit", "3")
    assert result.returncode == 0, result.stderr
    assert "render paper-laptop" in result.stderr  # progress
    ts = read_touchset(out)
    assert len(ts.frames) == 3 and len(ts.references) == 9
    # The calibration screens, then every background (what the screen showed for a frame).
    assert [p.name for p in ts.patterns] == ["triangle", "white", "black", "red", "green",
                                             "blue", "chat-1"]
    assert ts.displayed_name(ts.frames[0]) == "black"
    red = cv2.imread(str(out / ts.pattern("red").displayed))
    assert red is not None and tuple(red[0, 0]) == (0, 0, 255)
    assert ts.source["seed"] == 5 and ts.source["preset"] == "paper-laptop"
    first = ts.frames[0]
    assert first.touch is not None and first.group == {"background": "black", "user": "1"}
    check = run_cli("touchset", "check", str(out))
    assert check.returncode == 0 and "frames: 3 (3 touch, 0 hover, 0 empty)" in check.stdout
    sheet = tmp_path / "sheet.png"
    drawn = run_cli("touchset", "sheet", str(out), "--out", str(sheet))
    assert drawn.returncode == 0
    img = cv2.imread(str(sheet))
    assert img is not None and img.shape[1] == 4 * 324
    # Same seed, same images (frame noise comes from (seed, index)).
    again = tmp_path / "again"
    assert run_cli("touchset", "render", "paper-laptop", "--out", str(again), "--seed", "5",
                   "--limit", "1").returncode == 0
    a = cv2.imread(str(out / first.image))
    b = cv2.imread(str(again / read_touchset(again).frames[0].image))
    assert np.array_equal(a, b)
    refused = run_cli("touchset", "render", "paper-laptop", "--out", str(out), "--limit", "1")
    assert refused.returncode != 0 and "not empty" in refused.stderr
    broken = json.loads((out / "touchset.json").read_text())
    broken["frames"][0]["image"] = "frames/missing.png"
    (out / "touchset.json").write_text(json.dumps(broken))
    bad = run_cli("touchset", "check", str(out))
    assert bad.returncode != 0 and "does not exist" in bad.stderr
