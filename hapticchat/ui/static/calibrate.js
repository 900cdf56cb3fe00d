// The calibration flow's page: the server decides every step; the page shows the screen image
// it is sent (stretched to the full-screen view, so screen pixel = view pixel), the step's
// panel, the touch camera's preview with the detected border, and the verification errors.
"use strict";

(function () {
  const canvas = document.getElementById("screen");
  const state = { bitmap: null, header: null, step: null, frames: 0 };
  window.hcCalib = state;

  function draw() {
    const view = HC.fitCanvas(canvas);
    view.ctx.fillStyle = "#000";
    view.ctx.fillRect(0, 0, view.w, view.h);
    if (state.bitmap) view.ctx.drawImage(state.bitmap, 0, 0, view.w, view.h);
  }

  function renderStep(m) {
    state.step = m;
    const panel = document.getElementById("panel");
    panel.hidden = !m.panel;
    panel.classList.toggle("error", !!m.error);
    // The first and the last step are read, not touched: a centred card; the others keep to
    // the top-left corner, clear of the dots and of the camera's view of the screen.
    panel.classList.toggle("centre", m.step === "start" || !!m.results);
    document.getElementById("title").textContent = m.title;
    document.getElementById("text").textContent = m.text;
    const steps = document.getElementById("steps");
    steps.innerHTML = "";
    for (let i = 0; i < m.count; i++) {
      const dot = document.createElement("span");
      dot.className = i < m.index ? "done" : (i === m.index ? "now" : "");
      steps.appendChild(dot);
    }
    const label = document.createElement("em");
    label.textContent = "step " + (m.index + 1) + " of " + m.count;
    steps.appendChild(label);
    // Steps without the panel (a dot to touch) keep their buttons in the corner.
    const inPanel = document.getElementById("buttons");
    const floating = document.getElementById("float-buttons");
    inPanel.innerHTML = "";
    floating.innerHTML = "";
    const holder = m.panel ? inPanel : floating;
    floating.hidden = m.panel || m.buttons.length === 0;
    for (const b of m.buttons) {
      const el = document.createElement("button");
      el.className = "btn" + (b.primary ? " primary" : "");
      el.id = "btn-" + b.name;
      el.textContent = b.label;
      el.onclick = function () {
        if (b.name === "start") HC.fullscreen();
        HC.control(b.name, true);
      };
      holder.appendChild(el);
    }
    const table = document.getElementById("results");
    table.hidden = !m.results;
    if (m.results) {
      const body = table.querySelector("tbody");
      body.innerHTML = "";
      m.results.forEach(function (r, i) {
        const row = document.createElement("tr");
        const found = r.found_x_mm === null ? "not found" :
          r.found_x_mm.toFixed(1) + ", " + r.found_y_mm.toFixed(1);
        const err = r.error_mm === null ? "–" : r.error_mm.toFixed(1) + " mm";
        [String(i + 1), r.x_mm.toFixed(1) + ", " + r.y_mm.toFixed(1), found, err].forEach(function (t) {
          const cell = document.createElement("td"); cell.textContent = t; row.appendChild(cell);
        });
        body.appendChild(row);
      });
    }
    document.getElementById("preview").hidden = !m.show_preview;
    const countdown = document.getElementById("countdown");
    countdown.hidden = !m.hint;
    countdown.textContent = m.hint || "";
  }

  HC.on("calib", renderStep);
  HC.on("preview", function (m) {
    document.getElementById("preview-img").src = "data:image/jpeg;base64," + m.jpeg;
    document.getElementById("preview-caption").textContent = m.caption || "touch camera";
    state.previews = (state.previews || 0) + 1;
  });
  window.addEventListener("resize", draw);
  HC.connect(function (header, bitmap) {
    if (state.bitmap) state.bitmap.close();
    state.bitmap = bitmap; state.header = header; state.frames += 1;
    draw();
  }, function () { HC.control("sync", true); });
})();
