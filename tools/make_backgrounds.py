"""Build the committed chat-like screen backgrounds from scikit-image's public-domain samples.

Each background is what a video chat shows full-screen: the remote person's picture (cropped to
the screen's aspect), a picture-in-picture self-view, a name label and a toolbar. Run from the
repository root: `python tools/make_backgrounds.py` (needs scikit-image, a test dependency).
The files land in assets/backgrounds/ as JPEGs kept under ~150 KB.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import skimage.data as samples

OUT = Path(__file__).resolve().parent.parent / "assets" / "backgrounds"
LIMIT_BYTES = 150_000

# name: (main picture, self-view picture, label, screen sizes)
PLAN = {
    "chat-1": ("astronaut", "chelsea", "Eileen", [(1280, 1024), (1600, 900)]),
    "chat-2": ("camera", "coffee", "Lav", [(1280, 1024)]),
    "chat-3": ("coffee", "astronaut", "Rachel", [(1280, 1024)]),
    "chat-4": ("chelsea", "camera", "Stefan", [(1280, 1024)]),
    "chat-5": ("rocket", "astronaut", "Launch team", [(1280, 1024)]),
}


def picture(name: str) -> np.ndarray:
    img = getattr(samples, name)()
    if img.ndim == 2:
        img = np.stack([img] * 3, axis=-1)
    return cv2.cvtColor(img[..., :3], cv2.COLOR_RGB2BGR)


def cover(img: np.ndarray, w: int, h: int) -> np.ndarray:
    """Scale to cover w×h and crop the centre (what a chat window does)."""
    s = max(w / img.shape[1], h / img.shape[0])
    big = cv2.resize(img, (round(img.shape[1] * s), round(img.shape[0] * s)),
                     interpolation=cv2.INTER_CUBIC)
    # Keep the upper part (faces) when cropping vertically.
    y0, x0 = (big.shape[0] - h) // 4, (big.shape[1] - w) // 2
    return big[y0:y0 + h, x0:x0 + w].copy()


def compose(main: str, selfie: str, label: str, w: int, h: int) -> np.ndarray:
    screen = cover(picture(main), w, h)
    pw, ph = w // 5, round(w / 5 * 3 / 4)
    x0, y0 = w - pw - w // 40, h - ph - h // 7
    screen[y0 - 3:y0 + ph + 3, x0 - 3:x0 + pw + 3] = 235
    screen[y0:y0 + ph, x0:x0 + pw] = cover(picture(selfie), pw, ph)
    bar = screen[h - h // 10:]
    bar[...] = (bar * 0.35).astype(np.uint8)
    cy = h - h // 20
    for k, colour in enumerate(((220, 220, 220), (220, 220, 220), (60, 60, 220))):
        cv2.circle(screen, (w // 2 + (k - 1) * h // 9, cy), h // 40, colour, -1, cv2.LINE_AA)
    cv2.putText(screen, label, (w // 40, h // 14), cv2.FONT_HERSHEY_SIMPLEX, h / 900,
                (255, 255, 255), 2, cv2.LINE_AA)
    cv2.putText(screen, "00:42", (w - w // 9, h // 14), cv2.FONT_HERSHEY_SIMPLEX, h / 1100,
                (230, 230, 230), 2, cv2.LINE_AA)
    return screen


def save(img: np.ndarray, path: Path) -> int:
    for quality in (82, 76, 70, 64, 58, 50):
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, quality])
        if ok and len(buf) <= LIMIT_BYTES:
            break
    path.write_bytes(buf.tobytes())
    return len(buf)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, (main_pic, selfie, label, sizes) in PLAN.items():
        for w, h in sizes:
            path = OUT / f"{name}-{w}x{h}.jpg"
            size = save(compose(main_pic, selfie, label, w, h), path)
            print(f"{path.name}: {size / 1000:.0f} KB")


if __name__ == "__main__":
    main()
