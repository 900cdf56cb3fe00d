"""Fixtures for the call tests: ICE on 127.0.0.1 only, frame sources, a pair of peers."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import cv2
import numpy as np
import pytest

from hapticchat.call import restore_ice_addresses, restrict_ice_to_loopback
from hapticchat.settings import CallSettings
from hapticchat.sources import ImageClipSource


@pytest.fixture(autouse=True)
def loopback_ice() -> Iterator[None]:
    restrict_ice_to_loopback()
    yield
    restore_ice_addresses()


def moving_clip(seed: int, frames: int = 30) -> ImageClipSource:
    """A 640x480 clip with a moving bright square (cheap to encode, visibly changing)."""
    rng = np.random.default_rng(seed)
    base = rng.integers(0, 255, (60, 80, 3), dtype=np.uint8)
    base = cv2.resize(base, (640, 480), interpolation=cv2.INTER_LINEAR)
    images = []
    for i in range(frames):
        image = base.copy()
        x = 40 + 16 * i
        cv2.rectangle(image, (x, 200), (x + 60, 260), (255, 255, 255), -1)
        images.append(image)
    return ImageClipSource(images, loop=True)


@pytest.fixture
def clip() -> Callable[[int], ImageClipSource]:
    return moving_clip


@pytest.fixture
def call_settings() -> CallSettings:
    return CallSettings(haptics_accept="always", ice_servers=(), rejoin_delay_ms=50)
