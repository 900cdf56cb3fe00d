// The letterbox, mirrored line for line from hapticchat/ui/letterbox.py (a browser test checks
// that both give the same numbers): the frame fitted into the view, centred, aspect kept.
"use strict";

function fit(viewW, viewH, frameW, frameH) {
  if (Math.min(viewW, viewH, frameW, frameH) <= 0) {
    throw new Error("letterbox: sizes must be positive");
  }
  const scale = Math.min(viewW / frameW, viewH / frameH);
  const width = frameW * scale;
  const height = frameH * scale;
  return {
    viewW: viewW, viewH: viewH,
    left: (viewW - width) / 2.0, top: (viewH - height) / 2.0,
    width: width, height: height,
  };
}

function toFrame(box, x, y) {
  const fx = (x - box.left) / box.width;
  const fy = (y - box.top) / box.height;
  return { fx: fx, fy: fy, inside: 0.0 <= fx && fx <= 1.0 && 0.0 <= fy && fy <= 1.0 };
}

function toView(box, fx, fy) {
  return [box.left + fx * box.width, box.top + fy * box.height];
}

window.Letterbox = { fit: fit, toFrame: toFrame, toView: toView };
