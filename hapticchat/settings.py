"""The settings schema: one frozen dataclass per section of `configs/default.yaml`.

Each field's type and `setting(...)` bounds are the whole validation rule; `hapticchat.config`
walks these classes generically, so adding a setting means adding a field here and its commented
line in `configs/default.yaml` (a test keeps the two identical). Defaults are the paper's values
where the paper gives one. Lengths carry their unit in the name (`_mm`, `_px`, `_ms`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

__all__ = [
    "BodySettings",
    "CallSettings",
    "Config",
    "JacketSettings",
    "ScreenSettings",
    "TouchCameraSettings",
    "TrackerSettings",
    "UISettings",
    "setting",
]


def setting(default: Any, *, lo: float | None = None, hi: float | None = None) -> Any:
    """A dataclass field with an inclusive numeric range checked by the config loader."""
    return field(default=default, metadata={"lo": lo, "hi": hi})


@dataclass(frozen=True)
class ScreenSettings:
    """The toucher's monitor: the displayed area in millimetres and pixels."""

    width_mm: float = setting(380.0, lo=50.0, hi=5000.0)
    height_mm: float = setting(300.0, lo=50.0, hi=5000.0)
    width_px: int = setting(1280, lo=64, hi=16384)
    height_px: int = setting(1024, lo=64, hi=16384)

    @property
    def mm_per_px_x(self) -> float:
        return self.width_mm / self.width_px

    @property
    def mm_per_px_y(self) -> float:
        return self.height_mm / self.height_px


@dataclass(frozen=True)
class TouchCameraSettings:
    """The webcam on top of the monitor and the controls the paper fixed (None = leave as is)."""

    device: int | str = 0
    width_px: int = setting(1280, lo=160, hi=7680)
    height_px: int = setting(720, lo=120, hi=4320)
    fps: int = setting(30, lo=1, hi=240)
    auto_focus: bool = False
    focus: float | None = setting(0.0, lo=0.0, hi=1023.0)
    brightness: float | None = setting(None, lo=-1000.0, hi=1000.0)
    contrast: float | None = setting(None, lo=-1000.0, hi=1000.0)
    saturation: float | None = setting(None, lo=-1000.0, hi=1000.0)
    auto_exposure: bool = False
    exposure: float | None = setting(None, lo=-1000.0, hi=100000.0)
    auto_white_balance: bool = False
    white_balance_k: int | None = setting(4600, lo=1000, hi=12000)


@dataclass(frozen=True)
class TrackerSettings:
    """Finger segmentation and touch location (the paper's §3.3 thresholds as defaults).

    `method` defaults to the improved tracker (`best`); `paper` is the paper's method exactly,
    kept for comparison. The thresholds below are the paper method's."""

    method: Literal["paper", "best"] = "best"
    red_threshold: int = setting(50, lo=0, hi=255)
    green_threshold: int = setting(70, lo=0, hi=255)
    blue_threshold: int = setting(70, lo=0, hi=255)
    hue_threshold: int = setting(25, lo=0, hi=90)
    coarse_group_px: int = setting(10, lo=2, hi=100)
    fine_group_px: int = setting(3, lo=1, hi=50)
    refine_window_px: int = setting(30, lo=4, hi=200)
    min_finger_width_px: int = setting(8, lo=1, hi=500)
    max_finger_width_px: int = setting(240, lo=2, hi=8000)
    min_edge_step: int = setting(6, lo=0, hi=255)
    min_finger_rows: int = setting(4, lo=1, hi=100)
    continuity_filter: bool = True
    continuity_ratio: float = setting(2.0 / 3.0, lo=0.0, hi=1.0)
    colour_only_rows: int = setting(3, lo=0, hi=50)
    shape_filter: bool = True
    shape_max_growth: float = setting(1.5, lo=1.0, hi=10.0)


@dataclass(frozen=True)
class BodySettings:
    """Face detection on the remote video and the Vitruvian box layout (the paper's §4.3.1)."""

    detect_width_px: int = setting(320, lo=80, hi=1920)
    scale_factor: float = setting(1.2, lo=1.01, hi=2.0)
    min_neighbors: int = setting(5, lo=0, hi=50)
    min_face_px: int = setting(36, lo=24, hi=1000)
    min_support: float = setting(0.5, lo=0.0, hi=1.0)
    roi_search: bool = True
    roi_margin_faces: float = setting(0.6, lo=0.1, hi=5.0)
    roi_face_px: int = setting(48, lo=24, hi=400)
    roi_scale_factor: float = setting(1.08, lo=1.01, hi=2.0)
    face_length_boxes: float = setting(1.0, lo=0.5, hi=2.0)
    shoulder_width_faces: float = setting(2.5, lo=0.5, hi=10.0)
    columns: int = setting(5, lo=1, hi=20)
    rows: int = setting(2, lo=1, hi=20)
    neck_gap_faces: float = setting(0.25, lo=0.0, hi=3.0)
    mirrored: bool = False
    smoothing: float = setting(0.5, lo=0.0, hi=0.95)
    hold_ms: int = setting(500, lo=0, hi=60000)
    max_jump_faces: float = setting(1.0, lo=0.05, hi=100.0)
    max_scale_change: float = setting(1.5, lo=1.0, hi=10.0)


@dataclass(frozen=True)
class JacketSettings:
    """The wearer's jacket: where it is, and the wearer's caps applied before anything is sent."""

    port: str = "emulator"
    baud: int = setting(115200, lo=1200, hi=4000000)
    layout: str = "configs/jackets/vest-10.yaml"
    max_intensity: float = setting(1.0, lo=0.0, hi=1.0)
    max_lease_ms: int = setting(1000, lo=10, hi=10000)
    max_motors: int = setting(4, lo=1, hi=12)
    link_watchdog_ms: int = setting(500, lo=50, hi=10000)
    hello_timeout_ms: int = setting(3000, lo=100, hi=60000)
    ack_timeout_ms: int = setting(20, lo=1, hi=5000)
    retries: int = setting(3, lo=1, hi=20)
    smooth_rendering: bool = True


@dataclass(frozen=True)
class CallSettings:
    """Signaling, WebRTC media and the wearer's consent policy."""

    signal_url: str = "ws://127.0.0.1:8765/ws"
    room: str = "demo"
    token: str = ""
    ice_servers: tuple[str, ...] = ()
    video_width_px: int = setting(640, lo=160, hi=3840)
    video_height_px: int = setting(480, lo=120, hi=2160)
    video_fps: int = setting(30, lo=1, hi=60)
    haptics_accept: Literal["ask", "always", "never"] = "ask"
    haptics_max_rate_hz: float = setting(60.0, lo=1.0, hi=1000.0)
    haptics_burst: int = setting(20, lo=1, hi=1000)
    touch_lease_ms: int = setting(300, lo=10, hi=10000)
    touch_renew_ms: int = setting(100, lo=10, hi=5000)
    touch_watchdog_ms: int = setting(300, lo=20, hi=10000)
    rejoin_delay_ms: int = setting(200, lo=0, hi=60000)
    signal_secret_file: str = "~/.config/hapticchat/signal-secret"
    token_ttl_s: int = setting(86400, lo=10, hi=31536000)
    signal_heartbeat_s: float = setting(10.0, lo=0.5, hi=600.0)
    signal_idle_timeout_s: float = setting(60.0, lo=1.0, hi=3600.0)


@dataclass(frozen=True)
class UISettings:
    """The local web page the app serves on loopback."""

    host: str = "127.0.0.1"
    port: int = setting(8080, lo=0, hi=65535)
    open_browser: bool = True


@dataclass(frozen=True)
class Config:
    """The whole configuration, one section per part of the system."""

    screen: ScreenSettings = field(default_factory=ScreenSettings)
    touch_camera: TouchCameraSettings = field(default_factory=TouchCameraSettings)
    tracker: TrackerSettings = field(default_factory=TrackerSettings)
    body: BodySettings = field(default_factory=BodySettings)
    jacket: JacketSettings = field(default_factory=JacketSettings)
    call: CallSettings = field(default_factory=CallSettings)
    ui: UISettings = field(default_factory=UISettings)
