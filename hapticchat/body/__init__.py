"""Body regions on the remote video: Haar face, Vitruvian shoulder/chest boxes, hit test, overlay.

The paper's §4.3.1 as a pure package (numpy and cv2 only; no I/O, no asyncio). The call and the UI
use four names:

- `BodyRegions(settings).process(image_bgr, t_ms) -> BodyLayout | None`: one object per remote
  video stream, run off the event loop in one worker thread at ≥ 10 Hz; it tracks the face
  (smoothing, hold, jump rejection) and hangs the box layout on it.
- `BodyLayout.hit(fx, fy) -> Hit | None`: frame coordinates (0..1 of the width and height) to
  `Hit(box_id, box, u_in_box, v_in_box)`; id 0 is the face, 1..rows*columns the torso boxes
  row-major from the top-left box as seen on screen; `u`, `v` (0..1) place the touch inside the
  box for smooth rendering on the jacket. `Box.label` prints "05 (left shoulder)";
  `Box.number` is the two-digit id the paper draws ("08"); `Box.side` is the remote person's side.
- `draw_overlay(image_bgr, layout, touched=box_id | None) -> image`: Figs. 17–18.
- `layout_to_dict` / `layout_to_json` / `layout_from_dict` (`hapticchat.body.jsonio`): the edge.
"""

from hapticchat.body.face import FaceCandidate, FaceDetector, default_cascade_path
from hapticchat.body.jsonio import layout_from_dict, layout_to_dict, layout_to_json
from hapticchat.body.layout import FACE_ID, BodyLayout, Box, Hit, Side, build_layout
from hapticchat.body.overlay import draw_overlay
from hapticchat.body.pipeline import BodyRegions
from hapticchat.body.tracking import FaceTracker, TrackedFace

__all__ = [
    "FACE_ID",
    "BodyLayout",
    "BodyRegions",
    "Box",
    "FaceCandidate",
    "FaceDetector",
    "FaceTracker",
    "Hit",
    "Side",
    "TrackedFace",
    "build_layout",
    "default_cascade_path",
    "draw_overlay",
    "layout_from_dict",
    "layout_to_dict",
    "layout_to_json",
]
