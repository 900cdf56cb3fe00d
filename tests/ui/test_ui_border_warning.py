"""The call view's "camera moved" warning, driven by rendered touch-camera frames: a video call
on screen does not raise it; the camera tilting by 0.6° (the border rows move ~12 px) does."""

from __future__ import annotations

import asyncio
import dataclasses

import cv2
import numpy as np
import pytest
from skimage import data

from hapticchat.apps.camera_touch import MOVED_WARNING, border_warning
from hapticchat.settings import ScreenSettings, UISettings
from hapticchat.sim.renderer import Renderer
from hapticchat.sim.scene import SceneSpec
from hapticchat.sources import CapturedFrame
from hapticchat.ui.server import UIServer

SCREEN = ScreenSettings()


def call_screen(k: int) -> np.ndarray:
    """The remote person swaying on screen, as during a call."""
    photo = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)  # type: ignore[no-untyped-call]
    shifted = np.roll(photo, 6 * k, axis=1)
    return cv2.resize(shifted, (SCREEN.width_px, SCREEN.height_px))


@pytest.mark.slow
async def test_the_warning_appears_when_the_camera_tilts_not_during_a_call(
        ui_settings: UISettings) -> None:
    scene = SceneSpec.default_for(SCREEN)
    steady = Renderer(scene)
    bumped = Renderer(dataclasses.replace(
        scene, camera=dataclasses.replace(scene.camera, pitch_deg=0.6)))
    rng = np.random.default_rng(0)
    server = UIServer(ui_settings)
    await server.start()
    try:
        border_v = steady.render(call_screen(0), None, rng).truth.border_v
        hook = border_warning(server, border_v, every_n_frames=1)
        index = 0

        async def feed(renderer: Renderer, frames: int) -> None:
            nonlocal index
            for _ in range(frames):
                image = renderer.render(call_screen(index), None, rng).image
                hook(CapturedFrame(image, float(index), index))
                index += 1
                await asyncio.sleep(0)

        await feed(steady, 16)
        assert server.status.warning == ""
        await feed(bumped, 10)
        assert server.status.warning.startswith(MOVED_WARNING), server.status.warning
        shift_px = float(server.status.warning.rsplit("border ", 1)[1].split(" px")[0])
        assert 8.0 <= abs(shift_px) <= 16.0  # f·tan(0.6°) ≈ 11.6 px
    finally:
        await server.stop()
