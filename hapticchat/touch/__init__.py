"""Touch tracking: border, finger segmentation, geometry, calibration, tracker, events."""
