"""The local web UI: the call view, the calibration screens and the drawing app.

`UIServer` serves the pages in `static/` on loopback; apps hand it remote frames through a
`LatestFrame` and receive `ScreenTouch` events and `ControlEvent`s. See docs/ui.md.
"""

from hapticchat.ui.letterbox import FramePoint, Letterbox, fit
from hapticchat.ui.server import ControlEvent, UIServer
from hapticchat.ui.view import LatestFrame, ScreenTouch, Status, ViewFrame

__all__ = [
    "ControlEvent",
    "FramePoint",
    "LatestFrame",
    "Letterbox",
    "ScreenTouch",
    "Status",
    "UIServer",
    "ViewFrame",
    "fit",
]
