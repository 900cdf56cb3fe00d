"""The committed demo clip: size, loop, motion, and that the regenerating script matches it."""

from __future__ import annotations

import sys

import numpy as np

from hapticchat.apps.media import DEMO_CLIP, demo_clip, load_frames
from hapticchat.paths import project_root


def test_clip_is_a_small_640x480_loop_with_gentle_motion() -> None:
    frames = load_frames(DEMO_CLIP)
    assert len(frames) == 60
    assert all(f.shape == (480, 640, 3) for f in frames)
    assert sum(p.stat().st_size for p in DEMO_CLIP.iterdir()) < 2_100_000
    diffs = [float(np.mean(np.abs(a.astype(int) - b.astype(int))))
             for a, b in zip(frames, frames[1:] + frames[:1], strict=True)]
    # Every step moves a little (sway), none jumps (including the wrap-around of the loop).
    assert min(diffs) > 0.3
    assert max(diffs) < 8.0
    source = demo_clip()
    assert [source.read() is not None for _ in range(125)] == [True] * 125


def test_script_regenerates_the_committed_frames() -> None:
    sys.path.insert(0, str(project_root() / "tools"))
    try:
        import make_demo_clip
    finally:
        sys.path.pop(0)
    committed = load_frames(DEMO_CLIP)
    fresh = make_demo_clip.frames()
    for i in (0, 29, 59):
        # JPEG loses a little; the pictures are the same.
        assert float(np.mean(np.abs(committed[i].astype(int) - fresh[i].astype(int)))) < 3.0
