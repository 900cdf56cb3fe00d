// The drawing page: every pointer event goes to the server as a touch (the buttons too, so a
// webcam touch and a mouse click press them the same way); the server sends back smoothed ink.
"use strict";

(function () {
  const canvas = document.getElementById("ink");
  const state = { strokes: [], buttons: [], drawing: false };
  window.hcDraw = state;
  const BOARD = "#101317", INK = "#8fd8ff";  // the same colours as Drawing.render in Python

  function redraw() {
    const view = HC.fitCanvas(canvas);
    const ctx = view.ctx;
    ctx.fillStyle = BOARD;
    ctx.fillRect(0, 0, view.w, view.h);
    ctx.strokeStyle = INK;
    ctx.fillStyle = INK;
    ctx.lineWidth = 4;
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
    for (const stroke of state.strokes) {
      if (stroke.length === 1) {
        ctx.beginPath();
        ctx.arc(stroke[0][0] * view.w, stroke[0][1] * view.h, 2, 0, 2 * Math.PI);
        ctx.fill();
        continue;
      }
      ctx.beginPath();
      ctx.moveTo(stroke[0][0] * view.w, stroke[0][1] * view.h);
      for (let i = 1; i < stroke.length; i++) ctx.lineTo(stroke[i][0] * view.w, stroke[i][1] * view.h);
      ctx.stroke();
    }
  }

  function renderButtons() {
    const holder = document.getElementById("buttons");
    holder.innerHTML = "";
    for (const b of state.buttons) {
      const el = document.createElement("div");
      el.className = "padbtn " + b.name;
      if ((b.name === "start" && state.drawing) || (b.name === "stop" && !state.drawing)) el.classList.add("on");
      el.style.left = (b.x * 100) + "vw";
      el.style.top = (b.y * 100) + "vh";
      el.style.width = (b.w * 100) + "vw";
      el.style.height = (b.h * 100) + "vh";
      el.textContent = b.label;
      el.dataset.name = b.name;
      holder.appendChild(el);
    }
    document.getElementById("st-pen").textContent = state.drawing ? "drawing" : "stopped";
    document.getElementById("st-pen").className = state.drawing ? "ok" : "";
    document.getElementById("st-strokes").textContent = String(state.strokes.length);
    document.getElementById("hint").hidden = state.drawing || state.strokes.length > 0;
  }

  HC.on("drawing", function (m) {
    state.strokes = m.strokes; state.buttons = m.buttons; state.drawing = m.drawing;
    renderButtons(); redraw();
  });
  HC.on("ink", function (m) {
    if (m.op === "start") state.strokes[m.stroke] = [[m.x, m.y]];
    else if (state.strokes[m.stroke]) state.strokes[m.stroke].push([m.x, m.y]);
    document.getElementById("st-strokes").textContent = String(state.strokes.length);
    document.getElementById("hint").hidden = true;
    redraw();
  });
  HC.on("saved", function (m) {
    const toast = document.getElementById("toast");
    toast.textContent = "Saved " + m.path + " (" + m.strokes + " strokes)";
    toast.hidden = false;
    clearTimeout(toast.timer);
    toast.timer = setTimeout(function () { toast.hidden = true; }, 2500);
    state.saved = (state.saved || 0) + 1;
  });
  document.getElementById("full").onclick = HC.fullscreen;
  window.addEventListener("resize", redraw);
  HC.attachPointer(canvas);
  HC.connect(null, function () { HC.control("sync", true); });
})();
