// hapticchat browser peer: joins a signaling room as one of its two peers, sends the camera,
// shows the remote person full-window, and turns the mouse or a touch screen into haptics/1
// touch messages on the boxes the remote (Python) wearer shares in `layout` messages.
// Query parameters: room, token, autojoin (join at once), loopback (send only 127.0.0.1 ICE
// candidates: tests on one machine). State for tests and debugging is in window.hapticchat.
"use strict";

const SCHEMA = "haptics/1";
const RENEW_MS = 100;
const LEASE_MS = 300;
const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);

const state = {
  status: "idle", error: "", role: null, channelOpen: false, hello: null, layout: null,
  touchesSent: 0, stats: { inFps: 0, framesDecoded: 0, framesSent: 0 }, touched: null,
};
window.hapticchat = state;

let ws = null;
let pc = null;
let channel = null;
let localStream = null;
let seq = 0;
let held = null;
let renewTimer = null;
let pingTimer = null;
let statsTimer = null;
let queue = Promise.resolve();
let refused = false;

function setStatus(text) {
  state.status = text;
  $("status").textContent = text;
}

function send(message) {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(message));
}

function loopbackOnly(sdp) {
  if (!params.has("loopback")) return sdp;
  return sdp.split("\r\n")
    .filter((line) => !line.startsWith("a=candidate:") || line.includes(" 127.0.0.1 "))
    .join("\r\n");
}

function iceComplete(conn) {
  // aiortc does not trickle ICE: send the SDP once every candidate is in it.
  if (conn.iceGatheringState === "complete") return Promise.resolve();
  return new Promise((resolve) => {
    const check = () => {
      if (conn.iceGatheringState === "complete") {
        conn.removeEventListener("icegatheringstatechange", check);
        resolve();
      }
    };
    conn.addEventListener("icegatheringstatechange", check);
  });
}

async function join(room, token) {
  refused = false;
  if (!localStream) {
    localStream = await navigator.mediaDevices.getUserMedia(
      { video: { width: 640, height: 480 }, audio: false });
    $("local").srcObject = localStream;
  }
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  ws = new WebSocket(`${proto}//${location.host}/ws`);
  ws.onopen = () => send({ type: "join", room, token });
  ws.onmessage = (event) => {
    // One message at a time: SDP steps must not interleave.
    queue = queue.then(() => onSignal(JSON.parse(event.data), room, token))
      .catch((err) => { state.error = String(err); setStatus(`error: ${err}`); });
  };
  ws.onclose = () => {
    clearInterval(pingTimer);
    endCall();
    if (!refused) setTimeout(() => join(room, token), 300);
  };
}

async function onSignal(msg, room, token) {
  if (msg.type === "joined") {
    setStatus(msg.waiting ? `waiting in room ${room}` : `joined room ${room}`);
    if (msg.idle_timeout_s > 0) {
      pingTimer = setInterval(() => send({ type: "ping" }), msg.idle_timeout_s * 1000 / 3);
    }
  } else if (msg.type === "start") {
    state.role = msg.role;
    newCall();
    if (msg.role === "offer") {
      await pc.setLocalDescription(await pc.createOffer());
      await iceComplete(pc);
      send({ type: "offer", sdp: loopbackOnly(pc.localDescription.sdp) });
    }
  } else if (msg.type === "offer" && pc) {
    await pc.setRemoteDescription({ type: "offer", sdp: msg.sdp });
    await pc.setLocalDescription(await pc.createAnswer());
    await iceComplete(pc);
    send({ type: "answer", sdp: loopbackOnly(pc.localDescription.sdp) });
  } else if (msg.type === "answer" && pc) {
    await pc.setRemoteDescription({ type: "answer", sdp: msg.sdp });
  } else if (msg.type === "bye" || msg.type === "peer-left") {
    ws.close(); // back to the room: onclose joins again
  } else if (msg.type === "refused") {
    refused = true;
    state.error = msg.reason;
    setStatus(`refused: ${msg.reason}`);
  }
}

function newCall() {
  pc = new RTCPeerConnection({ iceServers: [] });
  for (const track of localStream.getTracks()) pc.addTrack(track, localStream);
  channel = pc.createDataChannel("haptics", { negotiated: true, id: 0, ordered: true });
  channel.onopen = () => {
    state.channelOpen = true;
    // A browser peer touches; it has no jacket, so it accepts nothing.
    channel.send(JSON.stringify({ schema: SCHEMA, type: "hello", jacket: false, layout: "",
      boxes: [], max_intensity: 0, max_lease_ms: 0, consent: "denied" }));
  };
  channel.onclose = () => { state.channelOpen = false; };
  channel.onmessage = (event) => {
    let msg;
    try { msg = JSON.parse(event.data); } catch { return; }
    if (msg.schema !== SCHEMA) return;
    if (msg.type === "hello") state.hello = msg;
    if (msg.type === "layout" && Array.isArray(msg.boxes)) { state.layout = msg; draw(); }
  };
  pc.ontrack = (event) => {
    $("remote").srcObject = event.streams[0] || new MediaStream([event.track]);
  };
  pc.onconnectionstatechange = () => {
    if (pc.connectionState === "connected") setStatus("in a call");
    if (pc.connectionState === "failed") ws.close();
  };
  statsTimer = setInterval(collectStats, 500);
}

function endCall() {
  release();
  clearInterval(statsTimer);
  if (pc) pc.close();
  pc = null;
  channel = null;
  state.channelOpen = false;
  state.layout = null;
  draw();
}

async function collectStats() {
  if (!pc) return;
  const report = await pc.getStats();
  report.forEach((s) => {
    if (s.type === "inbound-rtp" && s.kind === "video") {
      state.stats.inFps = s.framesPerSecond || 0;
      state.stats.framesDecoded = s.framesDecoded || 0;
    }
    if (s.type === "outbound-rtp" && s.kind === "video") state.stats.framesSent = s.framesSent || 0;
  });
}

// --- where the video is on the page (object-fit: contain) ----------------------------------

function viewport() {
  const video = $("remote");
  const rect = video.getBoundingClientRect();
  const vw = video.videoWidth || 640;
  const vh = video.videoHeight || 480;
  const scale = Math.min(rect.width / vw, rect.height / vh);
  const w = vw * scale;
  const h = vh * scale;
  return { left: rect.left + (rect.width - w) / 2, top: rect.top + (rect.height - h) / 2, w, h };
}

function clientToFrame(x, y) {
  const v = viewport();
  const fx = (x - v.left) / v.w;
  const fy = (y - v.top) / v.h;
  return fx >= 0 && fx < 1 && fy >= 0 && fy < 1 ? { fx, fy } : null;
}

state.frameToClient = (fx, fy) => {
  const v = viewport();
  return { x: v.left + fx * v.w, y: v.top + fy * v.h };
};

function hit(point) {
  if (!point || !state.layout) return null;
  for (const [id, x, y, w, h] of state.layout.boxes) {
    if (point.fx >= x && point.fx < x + w && point.fy >= y && point.fy < y + h) {
      return { id, bx: (point.fx - x) / w, by: (point.fy - y) / h };
    }
  }
  return null;
}

// --- touches -------------------------------------------------------------------------------

function sendTouch(phase, point, target) {
  if (!channel || channel.readyState !== "open") return;
  seq += 1;
  channel.send(JSON.stringify({
    schema: SCHEMA, type: "touch", seq, phase, box: phase === "up" || !target ? null : target.id,
    fx: point ? point.fx : 0, fy: point ? point.fy : 0,
    bx: target ? target.bx : 0.5, by: target ? target.by : 0.5,
    intensity: 255, lease_ms: LEASE_MS, t_ms: performance.now(),
  }));
  state.touchesSent += 1;
}

function press(event, phase) {
  const point = clientToFrame(event.clientX, event.clientY);
  const target = hit(point);
  held = phase === "up" ? null : { point, target };
  state.touched = target ? target.id : null;
  sendTouch(phase, point, target);
  draw();
}

function release() {
  clearInterval(renewTimer);
  renewTimer = null;
  if (held) sendTouch("up", held.point, held.target);
  held = null;
  state.touched = null;
}

const overlay = $("overlay");
overlay.addEventListener("pointerdown", (event) => {
  overlay.setPointerCapture(event.pointerId);
  press(event, "down");
  clearInterval(renewTimer);
  // A held touch is sent again to renew its lease; the wearer stops it when renewals stop.
  renewTimer = setInterval(() => { if (held) sendTouch("move", held.point, held.target); },
    RENEW_MS);
});
overlay.addEventListener("pointermove", (event) => { if (held) press(event, "move"); });
overlay.addEventListener("pointerup", (event) => { press(event, "up"); release(); });
overlay.addEventListener("pointercancel", () => release());

function draw() {
  const rect = overlay.getBoundingClientRect();
  overlay.width = rect.width;
  overlay.height = rect.height;
  const ctx = overlay.getContext("2d");
  ctx.clearRect(0, 0, overlay.width, overlay.height);
  if (!state.layout) return;
  const v = viewport();
  ctx.font = "14px sans-serif";
  for (const [id, x, y, w, h] of state.layout.boxes) {
    ctx.strokeStyle = id === state.touched ? "#ff4040" : "#40ff80";
    ctx.lineWidth = id === state.touched ? 3 : 1.5;
    ctx.strokeRect(v.left - rect.left + x * v.w, v.top - rect.top + y * v.h, w * v.w, h * v.h);
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillText(String(id).padStart(2, "0"), v.left - rect.left + x * v.w + 3,
      v.top - rect.top + y * v.h + 15);
  }
}
window.addEventListener("resize", draw);

$("room").value = params.get("room") || "demo";
$("token").value = params.get("token") || "";
$("join").addEventListener("submit", (event) => {
  event.preventDefault();
  $("join").hidden = true;
  join($("room").value, $("token").value);
});
if (params.has("autojoin")) {
  $("join").hidden = true;
  join($("room").value, $("token").value);
}
