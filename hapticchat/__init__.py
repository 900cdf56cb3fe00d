"""hapticchat: a haptic video chat.

A webcam on top of an ordinary monitor turns it into a touch screen; a touch on the remote
person's face or shoulder travels over a WebRTC data channel and runs the vibration motors of the
haptic jacket they wear. See README.md for the user's guide and docs/ for the details.
"""

from hapticchat.errors import (
    BodyError,
    CalibrationError,
    CallError,
    CameraError,
    ConfigError,
    HapticChatError,
    JacketError,
    SignalingError,
    TouchsetError,
    UIError,
)

__version__ = "0.1.0"

__all__ = [
    "BodyError",
    "CalibrationError",
    "CallError",
    "CameraError",
    "ConfigError",
    "HapticChatError",
    "JacketError",
    "SignalingError",
    "TouchsetError",
    "UIError",
    "__version__",
]
