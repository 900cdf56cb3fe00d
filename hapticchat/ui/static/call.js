// The call view: the remote frame letterboxed full-screen, its regions over it (face yellow,
// numbered boxes red, the touched box's number large as in the paper's Fig. 18), pointer input
// sent to the server as touches.
"use strict";

(function () {
  const canvas = document.getElementById("video");
  const state = { bitmap: null, header: null, touch: null, touchedAt: 0 };
  window.hcView = state;  // read by tests and by curious developers

  function pad(id) { return id < 10 ? "0" + id : String(id); }

  function draw() {
    const view = HC.fitCanvas(canvas);
    const ctx = view.ctx;
    ctx.fillStyle = "#000";
    ctx.fillRect(0, 0, view.w, view.h);
    if (!state.bitmap) return;
    const box = Letterbox.fit(view.w, view.h, state.header.width_px, state.header.height_px);
    state.letterbox = box;
    ctx.drawImage(state.bitmap, box.left, box.top, box.width, box.height);
    ctx.save();
    ctx.beginPath();
    ctx.rect(box.left, box.top, box.width, box.height);
    ctx.clip();  // a box reaching past the frame's edge must not paint the letterbox bars
    const boxes = state.header.boxes || [];
    const touched = state.touch && state.touch.phase !== "up" ? state.touch.box : null;
    const unit = Math.max(10, box.height / 40);
    for (const b of boxes) {
      const p = Letterbox.toView(box, b.x, b.y);
      const w = b.w * box.width, h = b.h * box.height;
      const face = b.id === 0;
      const colour = face ? "#ffd400" : "#ff2a2a";
      if (b.id === touched) {
        ctx.fillStyle = face ? "rgba(255,212,0,0.28)" : "rgba(255,42,42,0.32)";
        ctx.fillRect(p[0], p[1], w, h);
      }
      ctx.lineWidth = b.id === touched ? 4 : 2;
      ctx.strokeStyle = colour;
      // A held layout (face lost for a moment) is dashed: the boxes are from an earlier frame.
      ctx.setLineDash(state.header.held ? [8, 6] : []);
      ctx.strokeRect(p[0], p[1], w, h);
      ctx.setLineDash([]);
      if (!face && b.id !== touched) {
        ctx.fillStyle = colour;
        ctx.font = "600 " + Math.round(unit) + "px system-ui, sans-serif";
        ctx.textAlign = "left"; ctx.textBaseline = "top";
        ctx.fillText(pad(b.id), p[0] + 4, p[1] + 3);
      }
    }
    ctx.restore();
    if (touched !== null && touched !== undefined) {
      const b = boxes.find(function (x) { return x.id === touched; });
      if (b) {
        const c = Letterbox.toView(box, b.x + b.w / 2, b.y + b.h / 2);
        const size = Math.max(28, Math.min(b.w * box.width, b.h * box.height) * 0.7);
        ctx.font = "800 " + Math.round(size) + "px system-ui, sans-serif";
        ctx.textAlign = "center"; ctx.textBaseline = "middle";
        ctx.lineWidth = Math.max(3, size / 12);
        ctx.strokeStyle = "rgba(0,0,0,0.75)";
        const label = b.id === 0 ? "face" : pad(b.id);
        ctx.strokeText(label, c[0], c[1]);
        ctx.fillStyle = b.id === 0 ? "#ffd400" : "#ffffff";
        ctx.fillText(label, c[0], c[1]);
      }
    }
    if (state.touch && performance.now() - state.touchedAt < 1500) {
      const x = state.touch.x * view.w, y = state.touch.y * view.h;
      ctx.beginPath();
      ctx.arc(x, y, 14, 0, 2 * Math.PI);
      ctx.lineWidth = 3;
      ctx.strokeStyle = state.touch.phase === "up" ? "rgba(255,255,255,0.5)" : "#00e0ff";
      ctx.stroke();
      ctx.beginPath();
      ctx.arc(x, y, 3, 0, 2 * Math.PI);
      ctx.fillStyle = "#00e0ff";
      ctx.fill();
    }
  }

  HC.on("touch", function (t) {
    state.touch = t; state.touchedAt = performance.now();
    const el = document.getElementById("st-touch");
    el.textContent = t.phase === "up" ? "–" : (t.label || "outside the boxes");
    el.className = t.phase !== "up" && t.box !== null ? "ok" : "";
    draw();
  });
  HC.on("consent", function (m) {
    document.getElementById("consent-peer").textContent = m.peer || "Your peer";
    document.getElementById("consent").hidden = false;
  });
  HC.on("consent_done", function () { document.getElementById("consent").hidden = true; });

  document.getElementById("consent-yes").onclick = function () {
    HC.control("consent", true); document.getElementById("consent").hidden = true;
  };
  document.getElementById("consent-no").onclick = function () {
    HC.control("consent", false); document.getElementById("consent").hidden = true;
  };
  document.getElementById("mute").onclick = function () {
    HC.control("mute", !(window.hcStatus && window.hcStatus.muted));
  };
  document.getElementById("full").onclick = HC.fullscreen;
  document.getElementById("recalibrate").onclick = function () { HC.control("recalibrate", true); };
  window.addEventListener("resize", draw);

  HC.attachPointer(canvas, function () { return { seq: state.header ? state.header.seq : 0 }; });
  HC.connect(function (header, bitmap) {
    if (state.bitmap) state.bitmap.close();
    state.bitmap = bitmap;
    state.header = header;
    state.frames = (state.frames || 0) + 1;
    document.getElementById("waiting").hidden = true;
    draw();
  });
})();
