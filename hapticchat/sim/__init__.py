"""Synthetic touch camera: the scene renderer, its frame source, and the touchset reader/writer.

The public names are re-exported here; see docs/renderer.md for the model. Import cost is
numpy/cv2 only.
"""

from hapticchat.sim.camera import CameraModel
from hapticchat.sim.renderer import ImagePoint, Render, Renderer, RenderTruth, ScreenPointMm
from hapticchat.sim.scene import SKIN_PALETTE, Finger, LcdSpec, SceneSpec, SensorSpec, Stylus
from hapticchat.sim.source import SyntheticTouchCamera, stroke_script, tap_script

__all__ = [
    "SKIN_PALETTE",
    "CameraModel",
    "Finger",
    "ImagePoint",
    "LcdSpec",
    "Render",
    "RenderTruth",
    "Renderer",
    "SceneSpec",
    "ScreenPointMm",
    "SensorSpec",
    "Stylus",
    "SyntheticTouchCamera",
    "stroke_script",
    "tap_script",
]
