// Shared by every page: the WebSocket to the local server, frame packets, the status bar.
"use strict";

const HC = (function () {
  const handlers = {};
  let socket = null;
  let onFrame = null;
  let onOpen = null;

  function on(type, fn) { handlers[type] = fn; }

  function send(message) {
    if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
  }

  function viewSize() { return { vw: window.innerWidth, vh: window.innerHeight }; }

  // A frame packet: "HCF1", uint32 header length (big-endian), JSON header, JPEG bytes.
  function parseFrame(buffer) {
    const bytes = new Uint8Array(buffer);
    const magic = String.fromCharCode(bytes[0], bytes[1], bytes[2], bytes[3]);
    if (magic !== "HCF1") throw new Error("not a frame packet");
    const length = new DataView(buffer).getUint32(4, false);
    const header = JSON.parse(new TextDecoder().decode(bytes.subarray(8, 8 + length)));
    const jpeg = new Blob([bytes.subarray(8 + length)], { type: "image/jpeg" });
    return { header: header, jpeg: jpeg };
  }

  function connect(frameHandler, openHandler) {
    onFrame = frameHandler || null;
    onOpen = openHandler || null;
    socket = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
    socket.binaryType = "arraybuffer";
    socket.onopen = function () {
      send(Object.assign({ type: "hello" }, viewSize()));
      setConnection(true);
      if (onOpen) onOpen();
    };
    socket.onclose = function () {
      setConnection(false);
      setTimeout(function () { connect(onFrame, onOpen); }, 1000);
    };
    socket.onmessage = async function (event) {
      if (typeof event.data !== "string") {
        if (!onFrame) return;
        const frame = parseFrame(event.data);
        try {
          await onFrame(frame.header, await createImageBitmap(frame.jpeg));
        } finally {
          send({ type: "ack", seq: frame.header.seq });  // drawn: the server may send the next
        }
        return;
      }
      const message = JSON.parse(event.data);
      if (message.type === "status") renderStatus(message);
      const handler = handlers[message.type];
      if (handler) handler(message);
    };
  }

  window.addEventListener("resize", function () { send(Object.assign({ type: "hello" }, viewSize())); });

  function setConnection(up) {
    const el = document.getElementById("st-link");
    // A dot while linked (its tooltip says so); words only when something is wrong.
    if (el) {
      el.textContent = up ? "●" : "UI reconnecting…";
      el.title = up ? "linked to the hapticchat app" : "the app is not answering";
      el.className = up ? "ok" : "bad";
    }
  }

  function field(id, text, cls) {
    const el = document.getElementById(id);
    if (!el) return;
    el.textContent = text;
    if (cls !== undefined) el.className = cls;
  }

  function renderStatus(s) {
    const callClass = s.call === "connected" ? "ok" : (s.call === "failed" ? "bad" : "warn");
    field("st-call", s.call, callClass);
    field("st-peer", s.peer || "no peer");
    field("st-jacket", s.jacket || "no jacket", s.jacket && s.jacket.indexOf("ok") >= 0 ? "ok" : "");
    field("st-fps", s.fps.toFixed(1) + " fps");
    field("st-latency", s.latency_ms === null ? "– ms" : s.latency_ms.toFixed(0) + " ms");
    const mute = document.getElementById("mute");
    if (mute) { mute.classList.toggle("active", !!s.muted); mute.textContent = s.muted ? "Unmute haptics" : "Mute haptics"; }
    const warning = document.getElementById("warning");
    if (warning) {
      warning.hidden = !s.warning;
      field("warning-text", s.warning || "");
    }
    window.hcStatus = s;
  }

  // Pointer input -> touch messages; `target` gets pointer capture so a stroke may leave it.
  function attachPointer(target, extra) {
    let down = false;
    function message(phase, event) {
      const base = { type: "touch", phase: phase, x: event.clientX, y: event.clientY,
        source: event.pointerType === "touch" ? "touch" : "mouse" };
      return Object.assign(base, viewSize(), extra ? extra() : {});
    }
    target.addEventListener("pointerdown", function (e) {
      if (e.button !== 0) return;
      down = true;
      target.setPointerCapture(e.pointerId);
      send(message("down", e));
    });
    target.addEventListener("pointermove", function (e) { if (down) send(message("move", e)); });
    function up(e) { if (!down) return; down = false; send(message("up", e)); }
    target.addEventListener("pointerup", up);
    target.addEventListener("pointercancel", up);
  }

  function control(name, value) { send({ type: "control", name: name, value: value }); }

  function fullscreen() {
    if (!document.fullscreenElement && document.documentElement.requestFullscreen) {
      document.documentElement.requestFullscreen().catch(function () {});
    }
  }

  // A canvas filling the window at device resolution; drawing uses CSS pixels.
  function fitCanvas(canvas) {
    const ratio = window.devicePixelRatio || 1;
    const w = window.innerWidth, h = window.innerHeight;
    if (canvas.width !== Math.round(w * ratio) || canvas.height !== Math.round(h * ratio)) {
      canvas.width = Math.round(w * ratio);
      canvas.height = Math.round(h * ratio);
    }
    const ctx = canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    return { ctx: ctx, w: w, h: h };
  }

  return { on: on, send: send, connect: connect, control: control, attachPointer: attachPointer,
    fullscreen: fullscreen, fitCanvas: fitCanvas, viewSize: viewSize, parseFrame: parseFrame };
})();
window.HC = HC;
