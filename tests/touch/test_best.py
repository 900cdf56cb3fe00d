"""`method: best` on rendered scenes with known truth (hapticchat.sim), numbers asserted.

Each scene is calibrated the way a touchset is: triangle, white and black captures and nine
reference touches (the touchset's layout), then touches are located and compared with the
renderer's truth. Cameras off the paper's assumption (roll 3°, pitch 5°), a hovering finger, two
fingers at once (two renders composited by the renderer's finger masks) and the state machine's
latency on the tracker's output are covered.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hapticchat.settings import ScreenSettings
from hapticchat.sim import CameraModel, Finger, Renderer, SceneSpec
from hapticchat.sim.backgrounds import load_background, triangle_pattern
from hapticchat.touch.best import BestTracker, calibrate_best
from hapticchat.touch.calibration import ReferenceCapture
from hapticchat.touch.events import TouchSample, TouchStateMachine

SCREEN = ScreenSettings()
MM_X, MM_Y = SCREEN.mm_per_px_x, SCREEN.mm_per_px_y
# The touchset's nine reference points (screen mm): the paper's two and seven more.
REFS_MM = [(190.0, 100.0), (220.0, 220.0), (143.4, 123.4), (236.6, 123.4), (121.0, 192.0),
           (259.0, 192.0), (98.9, 260.6), (190.0, 260.6), (281.1, 260.6)]
POINTS_MM = [(190.0, 150.0), (160.0, 230.0), (230.0, 200.0), (120.0, 270.0)]


def flat(bgr: tuple[int, int, int]) -> np.ndarray:
    image = np.empty((SCREEN.height_px, SCREEN.width_px, 3), np.uint8)
    image[:] = bgr
    return image


def build(camera: CameraModel) -> tuple[Renderer, BestTracker]:
    renderer = Renderer(SceneSpec.default_for(SCREEN, camera))
    rng = np.random.default_rng(3)
    black = flat((0, 0, 0))
    refs = [ReferenceCapture(renderer.render(black, Finger(x, y), rng).image,
                             x / MM_X, y / MM_Y) for x, y in REFS_MM]
    red, green, blue = (renderer.render(flat(c), None, rng).image
                        for c in ((0, 0, 255), (0, 255, 0), (255, 0, 0)))
    calibration = calibrate_best(renderer.render(triangle_pattern(SCREEN), None, rng).image,
                                 renderer.render(flat((255, 255, 255)), None, rng).image,
                                 renderer.render(black, None, rng).image, refs, SCREEN,
                                 colours=(red, green, blue))
    return renderer, BestTracker(calibration)


def default_camera() -> CameraModel:
    return CameraModel.default_for(SCREEN)


@pytest.fixture(scope="module")
def straight() -> tuple[Renderer, BestTracker]:
    return build(default_camera())


def errors_mm(renderer: Renderer, tracker: BestTracker, displayed: np.ndarray,
              finger: Finger, seed: int, *, known: bool = False) -> tuple[float, float]:
    """|error| across and down (mm); `known`: the tracker is told what the screen shows."""
    render = renderer.render(displayed, finger, np.random.default_rng(seed))
    touch = tracker.process(render.image, 0.0, displayed if known else None)
    assert touch is not None, f"no touch at {finger.x_mm, finger.y_mm}"
    return abs(touch.x_mm - finger.x_mm), abs(touch.y_mm - finger.y_mm)


def test_touches_on_black_within_1_5mm(straight: tuple[Renderer, BestTracker]) -> None:
    renderer, tracker = straight
    for i, (x, y) in enumerate(POINTS_MM):
        ex, ey = errors_mm(renderer, tracker, flat((0, 0, 0)), Finger(x, y, tilt_deg=-10 + 7 * i),
                           10 + i)
        assert ex <= 1.5 and ey <= 1.5, (x, y, ex, ey)


def test_the_calibration_fits_all_nine_references(straight: tuple[Renderer, BestTracker]) -> None:
    calibration = straight[1].calibration
    assert calibration.references_used == 9
    assert calibration.residual_mm <= 1.0
    assert abs(calibration.border_b) <= 0.005          # no roll: a horizontal border line
    silhouette = calibration.silhouette
    assert silhouette is not None                       # red, green and blue were captured
    assert silhouette.references_used == 9 and silhouette.residual_mm <= 1.0


def test_the_screen_model_predicts_the_empty_screen_of_a_photo(
        straight: tuple[Renderer, BestTracker]) -> None:
    renderer, tracker = straight
    model = tracker.calibration.silhouette.model  # type: ignore[union-attr]
    black = renderer.render(flat((0, 0, 0)), None, np.random.default_rng(69)).image
    for i, name in enumerate(("chat-1", "chat-3", "chat-4")):
        shown = load_background(name, SCREEN)
        image = renderer.render(shown, None, np.random.default_rng(70 + i)).image
        v0 = model.row0 + 4
        seen = image[v0:].astype(np.float32)
        error = np.abs(seen - model.expect(shown)(v0, image.shape[0], 0, image.shape[1]))
        unmodelled = np.abs(seen - black[v0:])      # what the black capture alone would miss
        assert float(np.median(error.mean(axis=2))) <= 4.0, name
        assert float(error.mean()) <= 0.2 * float(unmodelled.mean()), name


def test_the_black_light_is_the_prediction_of_a_black_screen(
        straight: tuple[Renderer, BestTracker]) -> None:
    # What every prediction adds to the content's own light: encoded, a black screen's view;
    # none above the rows the model covers.
    model = straight[1].calibration.silhouette.model  # type: ignore[union-attr]
    height, width = model.level.shape[0] + model.row0, model.level.shape[1]
    light = model.black_light(model.row0 - 5, height, 0, width)
    assert not light[:5].any()
    encoded = 255.0 * np.clip(light[5:], 1e-6, 1.0) ** (1.0 / 2.2)
    predicted = model.expect(flat((0, 0, 0)))(model.row0, height, 0, width)
    assert float(np.abs(encoded - predicted).max()) <= 0.01
    assert float(light[5:].max()) > 0.0


@pytest.mark.parametrize("name", ["chat-1", "chat-3", "chat-4"])
def test_touches_on_photos_within_3mm_when_the_screen_is_known(
        straight: tuple[Renderer, BestTracker], name: str) -> None:
    """The silhouette against the predicted empty screen: skin-coloured content (chat-3's
    cup, chat-4's fur) no longer continues the finger."""
    renderer, tracker = straight
    shown = load_background(name, SCREEN)
    for i, (x, y) in enumerate(POINTS_MM):
        ex, ey = errors_mm(renderer, tracker, shown, Finger(x, y, tilt_deg=-10 + 7 * i),
                           80 + i, known=True)
        assert ex <= 3.0 and ey <= 3.0, (name, x, y, ex, ey)


@pytest.mark.parametrize(("name", "hover_mm"), [("black", 10.0), ("black", 15.0),
                                                ("chat-2", 10.0), ("chat-5", 15.0)])
def test_a_hovering_finger_is_no_touch_when_the_screen_is_known(
        straight: tuple[Renderer, BestTracker], name: str, hover_mm: float) -> None:
    """No mirror image right under the tip: the unchanged screen shows through the gap."""
    renderer, tracker = straight
    shown = load_background(name, SCREEN)
    for i, (x, y) in enumerate(POINTS_MM[:3]):
        render = renderer.render(shown, Finger(x, y, hover_mm=hover_mm),
                                 np.random.default_rng(90 + i))
        assert tracker.process(render.image, 0.0, shown) is None, (name, hover_mm, x, y)


@pytest.mark.slow
@pytest.mark.parametrize(("roll_deg", "pitch_deg"), [(3.0, 0.0), (-3.0, 5.0), (0.0, -5.0)])
def test_a_rolled_or_pitched_camera_still_within_2mm(roll_deg: float, pitch_deg: float) -> None:
    camera = dataclasses.replace(default_camera(), roll_deg=roll_deg, pitch_deg=pitch_deg)
    renderer, tracker = build(camera)
    # The border line follows the roll (clockwise seen from behind: the line falls to the left).
    assert abs(np.degrees(np.arctan(tracker.calibration.border_b)) + roll_deg) <= 1.0
    for i, (x, y) in enumerate(POINTS_MM[:3]):
        ex, ey = errors_mm(renderer, tracker, flat((0, 0, 0)), Finger(x, y), 20 + i)
        assert ex <= 2.0 and ey <= 2.0, (roll_deg, pitch_deg, x, y, ex, ey)
        # The silhouette path: the screen model maps through the tilted camera's homography.
        ex, ey = errors_mm(renderer, tracker, flat((0, 0, 0)), Finger(x, y), 25 + i,
                           known=True)
        assert ex <= 2.0 and ey <= 2.0, ("silhouette", roll_deg, pitch_deg, x, y, ex, ey)


@pytest.mark.xfail(strict=True, reason="known weakness of the colour path (screen unknown): a "
                   "finger hovering 15 mm looks like a touch farther down; see evaluation.md")
def test_a_finger_hovering_15mm_over_black_is_not_a_touch_by_colour_alone(
        straight: tuple[Renderer, BestTracker]) -> None:
    renderer, tracker = straight
    for i, (x, y) in enumerate(POINTS_MM[:3]):
        render = renderer.render(flat((0, 0, 0)), Finger(x, y, hover_mm=15.0),
                                 np.random.default_rng(30 + i))
        assert tracker.process(render.image, 0.0) is None, (x, y)


def test_an_empty_scene_on_a_chat_background_is_no_touch(
        straight: tuple[Renderer, BestTracker]) -> None:
    renderer, tracker = straight
    for i, name in enumerate(("chat-1", "chat-4")):
        render = renderer.render(load_background(name, SCREEN), None, np.random.default_rng(i))
        assert tracker.process_all(render.image, 0.0) == []


def two_finger_image(renderer: Renderer, a: Finger, b: Finger, seed: int) -> np.ndarray:
    """Finger b pasted into the render of finger a by the renderer's mask of b (and its
    mirror: the pixels where b's render differs from an empty one below its tip)."""
    black = flat((0, 0, 0))
    first = renderer.render(black, a, np.random.default_rng(seed)).image
    second = renderer.render(black, b, np.random.default_rng(seed + 1))
    empty = renderer.render(black, None, np.random.default_rng(seed + 2)).image
    changed = np.abs(second.image.astype(np.int16) - empty).max(axis=2) > 12
    paste = second.truth.finger_mask | changed
    image = first.copy()
    image[paste] = second.image[paste]
    return image


def test_two_fingers_are_two_touches_with_stable_ids(
        straight: tuple[Renderer, BestTracker]) -> None:
    renderer, tracker = straight
    a, b = Finger(120.0, 230.0, tilt_deg=-10.0), Finger(260.0, 230.0, tilt_deg=10.0)
    machine = TouchStateMachine(down_frames=2, up_frames=3)
    ids: list[set[int]] = []
    for frame in range(3):
        image = two_finger_image(renderer, a, b, 40 + 3 * frame)
        # Both paths: by colour, and by silhouette with the (black) screen known.
        assert len(tracker.process_all(image, 0.0, flat((0, 0, 0)))) == 2
        touches = tracker.process_all(image, 0.0)
        assert len(touches) == 2
        found = sorted((t.x_mm, t.y_mm) for t in touches)
        for (x, y), finger in zip(found, (a, b), strict=True):
            assert abs(x - finger.x_mm) <= 2.0 and abs(y - finger.y_mm) <= 2.0
        machine.update([TouchSample(t.x_px, t.y_px) for t in touches], 33.0 * frame)
        ids.append(set(machine.active_ids))
    assert ids[0] == set()                     # down after 2 frames: one frame of latency
    assert len(ids[1]) == 2 and ids[1] == ids[2]


def test_state_machine_latency_on_rendered_taps(straight: tuple[Renderer, BestTracker]) -> None:
    """A tap rendered frame by frame: down on the 2nd touching frame, up on the 3rd frame
    without one, position within 1.5 mm (the tracker's output through the One-Euro filter)."""
    renderer, tracker = straight
    finger = Finger(200.0, 200.0)
    script = [None, finger, finger, finger, finger, None, None, None]
    machine = TouchStateMachine(down_frames=2, up_frames=3)
    phases: list[tuple[int, str, float, float]] = []
    for i, f in enumerate(script):
        image = renderer.render(flat((0, 0, 0)), f, np.random.default_rng(60 + i)).image
        samples = [TouchSample(t.x_px, t.y_px) for t in tracker.process_all(image, 0.0)]
        phases += [(i, e.phase, e.x_px * MM_X, e.y_px * MM_Y)
                   for e in machine.update(samples, 33.0 * i)]
    downs = [p for p in phases if p[1] == "down"]
    ups = [p for p in phases if p[1] == "up"]
    assert [p[0] for p in downs] == [2] and [p[0] for p in ups] == [7]
    for _, _, x, y in downs + ups:
        assert abs(x - finger.x_mm) <= 1.5 and abs(y - finger.y_mm) <= 1.5


def _column_region(colours: list[tuple[int, tuple[int, int, int]]], rows: int) -> np.ndarray:
    """A 40-px-wide region whose rows from each start row on have one BGR colour."""
    region = np.zeros((rows, 40, 3), np.float32)
    for start, bgr in colours:
        region[start:] = bgr
    return region


def test_a_soft_skin_to_mirror_step_near_the_predicted_row_is_the_tip() -> None:
    from hapticchat.touch.best.finger import FingerParams, _tip_by_step

    params = FingerParams()
    # A red nail-coloured band (a strong step into skin at row 10, 48 rows above the row 58 the
    # width predicts), then skin with a soft step (about 10) into the grey mirror at row 62.
    skin = _column_region([(0, (34, 25, 138)), (10, (36, 44, 60)), (62, (44, 46, 54))], 160)
    tip = _tip_by_step(skin, 0.0, 20.0, 8, 40, params, 58.0)
    assert tip is not None and abs(tip - 62.0) <= 1.0
    # The same soft step below grey (a finger that already ended) is not taken: the strong one is.
    grey = _column_region([(0, (34, 25, 138)), (10, (42, 44, 48)), (62, (47, 49, 53))], 160)
    tip = _tip_by_step(grey, 0.0, 20.0, 8, 40, params, 58.0)
    assert tip is not None and abs(tip - 10.0) <= 1.0
