"""The exception hierarchy: one root, one subclass per layer.

Every error a user can cause (a bad config value, a missing port, a touchset that does not
follow the format) is raised as a subclass of `HapticChatError` with a message that fits on one
line and says what to do. The CLI prints that line and exits non-zero; anything else escaping is
a bug and keeps its traceback. Library errors from below (OSError, serial, aiortc) are translated
at the boundary with `raise X from exc`, so `--verbose` still shows the cause.
"""

from __future__ import annotations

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
]


class HapticChatError(Exception):
    """Root of every error hapticchat raises on purpose."""

    #: Process exit code the CLI uses for this error.
    exit_code: int = 1


class ConfigError(HapticChatError):
    """A configuration file or value is invalid (`FILE: key: what is wrong`)."""

    exit_code = 2


class CalibrationError(HapticChatError):
    """The touch calibration cannot be computed or loaded."""


class TouchsetError(HapticChatError):
    """A touchset folder does not follow the touchset/1 format."""


class CameraError(HapticChatError):
    """A camera, video file or other frame source cannot be opened or read."""


class BodyError(HapticChatError):
    """Face detection or body-region layout failed (e.g. the cascade file is missing)."""


class JacketError(HapticChatError):
    """The haptic jacket link failed: port, handshake, acknowledgement."""


class SignalingError(HapticChatError):
    """The signaling server refused or lost the connection."""


class CallError(HapticChatError):
    """The WebRTC call could not be set up or was lost."""


class UIError(HapticChatError):
    """The local web UI could not start (e.g. its port is taken)."""
