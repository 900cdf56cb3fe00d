"""Where fingers cross the border (`border_segments`), on change profiles with known runs."""

from __future__ import annotations

import numpy as np

from hapticchat.touch.best.finger import FingerParams, border_segments


def profile(*pieces: tuple[int, float]) -> np.ndarray:
    """Columns of (count, change level) pieces, left to right."""
    return np.concatenate([np.full(count, level) for count, level in pieces])


def test_a_dark_finger_with_a_light_nail_is_one_crossing() -> None:
    # Dark sides (24), the nail's darker edges dipping under the level (14, 8 columns each),
    # the nail (34): one finger, columns 100..183.
    change = profile((100, 2.0), (20, 24.0), (8, 14.0), (28, 34.0), (8, 14.0), (20, 24.0),
                     (100, 2.0))
    assert border_segments(change, FingerParams()) == [(100, 183)]


def test_two_fingers_apart_are_two_crossings_widest_first() -> None:
    change = profile((100, 2.0), (40, 30.0), (60, 3.0), (50, 30.0), (100, 2.0))
    assert border_segments(change, FingerParams()) == [(200, 249), (100, 139)]


def test_a_faint_change_without_a_strong_column_is_no_finger() -> None:
    change = profile((100, 2.0), (40, 12.0), (100, 2.0))
    assert border_segments(change, FingerParams()) == []
