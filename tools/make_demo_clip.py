"""Regenerate `assets/demo/astronaut-sway/`, the demo's remote person (see assets/README.md).

The still `skimage.data.astronaut()` (Eileen Collins, NASA, public domain) is placed on a blurred
copy of itself at 640x480 and animated with a gentle sideways sway and a slow zoom, so face
tracking and the box layout have something to follow. The motion is periodic over the clip, so
the player can loop it without a jump. Written as numbered JPEG frames at a quality that keeps the
folder under ~2 MB (OpenCV's MJPEG writer ignores its quality setting and came out larger).

    python tools/make_demo_clip.py [--out assets/demo/astronaut-sway]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import cv2
import numpy as np
from skimage import data

WIDTH_PX, HEIGHT_PX = 640, 480
FPS = 30
SECONDS = 2.0
SWAY_PX = 14.0
ZOOM = 0.05
QUALITY = 65


def frames() -> list[np.ndarray]:
    person = cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR)
    backdrop = cv2.GaussianBlur(cv2.resize(person, (WIDTH_PX, HEIGHT_PX)), (0, 0), 25)
    count = round(FPS * SECONDS)
    out = []
    for i in range(count):
        phase = 2 * math.pi * i / count
        scale = (HEIGHT_PX / person.shape[0]) * (1.0 + ZOOM * (0.5 - 0.5 * math.cos(phase)))
        dx = SWAY_PX * math.sin(phase)
        # Scale about the person's top centre so the face stays in frame while zooming.
        matrix = np.array([[scale, 0.0, WIDTH_PX / 2 - scale * person.shape[1] / 2 + dx],
                           [0.0, scale, 0.0]])
        frame = cv2.warpAffine(person, matrix, (WIDTH_PX, HEIGHT_PX), flags=cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_TRANSPARENT, dst=backdrop.copy())
        out.append(frame)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent
                        / "assets" / "demo" / "astronaut-sway")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for old in args.out.glob("frame-*.jpg"):
        old.unlink()
    images = frames()
    total = 0
    for i, image in enumerate(images):
        path = args.out / f"frame-{i:03d}.jpg"
        if not cv2.imwrite(str(path), image, [cv2.IMWRITE_JPEG_QUALITY, QUALITY]):
            raise SystemExit(f"{path}: cannot write")
        total += path.stat().st_size
    print(f"{args.out}: {len(images)} frames at {FPS} fps, {total / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
