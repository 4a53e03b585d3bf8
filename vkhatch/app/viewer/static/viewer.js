// vkhatch view: the page. It holds the state (camera, light, style, quality, size), sends it
// over the socket whenever it changes (JPEG frames come back while dragging, a PNG when the
// view rests) and shows the frame, its time, what it re-ran and the plan (docs/viewer.md).
"use strict";

const $ = (id) => document.getElementById(id);
const token = document.body.dataset.token;
const view = {  // what the page holds; the browser tests read it (tests/test_viewer_browser.py)
  state: null, framed: null, touched: new Set(), frames: 0, requested: 0, last: null,
  errors: [], savedScene: null, savedPng: null, pictureBytes: null, hello: null, history: [],
};
window.vkhatchView = view;

const sub = (a, b) => a.map((v, i) => v - b[i]);
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, s) => a.map((v) => v * s);
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.hypot(a[0], a[1], a[2]);
const unit = (a) => scale(a, 1 / norm(a));
const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

// -- the socket ---------------------------------------------------------------------------
const ws = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws?token=${encodeURIComponent(token)}`);
ws.binaryType = "arraybuffer";
let expect = null;  // the JSON that the next binary message belongs to
let shown = null;   // the object URL of the picture shown

function send(message) {
  if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(message));
}

ws.onmessage = (event) => {
  if (typeof event.data !== "string") { binary(event.data); return; }
  const message = JSON.parse(event.data);
  if (message.type === "hello") hello(message);
  else if (message.type === "frame" || message.type === "png_file") expect = message;
  else if (message.type === "scene_file") { view.savedScene = message.text; download(new Blob([message.text], { type: "application/toml" }), message.name); }
  else if (message.type === "error") { view.errors.push(message.message); $("error").textContent = message.message; }
};
ws.onclose = () => { $("stats").textContent = "disconnected: reload the page (with its token) to reconnect"; };

function binary(data) {
  const meta = expect;
  expect = null;
  if (meta === null) return;
  if (meta.type === "png_file") {
    view.savedPng = data;
    download(new Blob([data], { type: "image/png" }), meta.name);
    return;
  }
  const blob = new Blob([data], { type: `image/${meta.format}` });
  const url = URL.createObjectURL(blob);
  const old = shown;
  shown = url;
  $("picture").onload = () => { if (old) URL.revokeObjectURL(old); };
  $("picture").src = url;
  view.frames += 1;
  view.last = meta;
  view.history.push(meta.reran);  // what each frame re-ran (the tests read it)
  if (view.history.length > 500) view.history.shift();
  view.pictureBytes = data;
  $("error").textContent = "";
  const [w, h] = meta.size;
  $("stats").textContent = `${meta.ms.toFixed(1)} ms (GPU ${meta.gpu_ms.toFixed(1)} ms), ${meta.reran}; ` +
    `${meta.format.toUpperCase()} ${w}x${h}; frame ${meta.id}` + (meta.coalesced ? `, ${meta.coalesced} requests coalesced` : "");
  $("plan").textContent = meta.plan.map((r) => `${r[0].padEnd(8)} ${String(r[1]).padEnd(18)} ${r[2] ? r[2].toLocaleString("en") : ""}  ${r[3]}`).join("\n");
  showStyle(meta.style_values);
}

function download(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// -- requests: at most one a display frame; the server renders the newest -----------------
let scheduled = false;
let scheduledMoving = true;
function request(moving) {
  scheduledMoving = scheduled ? scheduledMoving && moving : moving;  // one at rest in the batch: a PNG
  if (scheduled) return;
  scheduled = true;
  requestAnimationFrame(() => {
    scheduled = false;
    view.requested += 1;
    send({ type: "render", id: view.requested, moving: scheduledMoving, state: view.state });
  });
}

// -- set-up from the server's hello -------------------------------------------------------
function hello(message) {
  view.hello = message;
  view.state = message.state;
  view.framed = JSON.parse(JSON.stringify(message.state.camera));
  $("source").textContent = message.name;
  const base = $("base");
  base.add(new Option("each object's own", "own"));
  for (const name of message.presets) base.add(new Option(name, name));
  message.style_files.forEach((name, i) => base.add(new Option(`${name} (file)`, `file:${i}`)));
  base.value = message.state.style.base;
  const quality = $("quality");
  quality.add(new Option("the style's own", ""));
  for (const name of message.qualities) quality.add(new Option(name, name));
  const size = `${message.state.size[0]}x${message.state.size[1]}`;
  if (![...$("size").options].some((o) => o.value === size)) $("size").add(new Option(size));
  $("size").value = size;
  $("intensity").value = message.state.light.intensity;
  $("specular").value = 0;
  showValues();
  drawGizmo();
  request(false);
}

function showStyle(values) {
  for (const key of ["scale", "stroke_width", "outline_width", "ambient"]) {
    if (!view.touched.has(key)) $(key).value = values[key];
  }
  for (const key of ["outline", "light_strokes"]) {
    if (!view.touched.has(key)) $(key).checked = values[key];
  }
  if (!view.touched.has("ink")) $("ink").value = "#" + values.ink.map((v) => Math.round(v * 255).toString(16).padStart(2, "0")).join("");
  showValues();
}

function setKey(key, value, moving) {
  view.touched.add(key);
  view.state.style.keys[key] = value;
  request(moving);
}

// -- the controls -------------------------------------------------------------------------
const ranges = [...document.querySelectorAll("input[type=range]")];
for (const input of ranges) {  // each slider shows its value
  const out = document.createElement("output");
  out.id = `${input.id}_value`;
  input.before(out);
  input.addEventListener("input", () => { out.textContent = ` ${input.value}`; });
}
function showValues() {
  for (const input of ranges) $(`${input.id}_value`).textContent = ` ${input.value}`;
}
for (const key of ["scale", "stroke_width", "outline_width", "ambient"]) {
  $(key).addEventListener("input", () => setKey(key, Number($(key).value), true));
  $(key).addEventListener("change", () => request(false));
}
for (const key of ["outline", "light_strokes"]) $(key).addEventListener("change", () => setKey(key, $(key).checked, false));
$("ink").addEventListener("input", () => {
  const hex = $("ink").value;
  setKey("ink", [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16) / 255), true);
});
$("ink").addEventListener("change", () => request(false));
$("intensity").addEventListener("input", () => { view.state.light.intensity = Number($("intensity").value); request(true); });
$("intensity").addEventListener("change", () => request(false));
$("specular").addEventListener("input", () => { view.state.specular = Number($("specular").value); request(true); });
$("specular").addEventListener("change", () => request(false));
$("base").addEventListener("change", () => {
  const ambient = view.state.style.keys.ambient;  // the light's ambient stays; the style's keys are the new base's
  view.state.style = { base: $("base").value, keys: ambient === undefined ? {} : { ambient } };
  view.touched = new Set(ambient === undefined ? [] : ["ambient"]);
  request(false);
});
$("quality").addEventListener("change", () => { view.state.quality = $("quality").value || null; request(false); });
$("size").addEventListener("change", () => { view.state.size = $("size").value.split("x").map(Number); request(false); });
$("save_png").addEventListener("click", () => send({ type: "save_png", id: view.requested, state: view.state }));
$("save_scene").addEventListener("click", () => send({ type: "save_scene", id: view.requested, state: view.state }));

// -- the camera: orbit, pan, zoom ---------------------------------------------------------
function basis() {
  const cam = view.state.camera;
  const forward = unit(sub(cam.target, cam.eye));
  let right = cross(forward, [0, 1, 0]);
  right = norm(right) < 1e-6 ? [1, 0, 0] : unit(right);
  return { forward, right, up: cross(right, forward) };
}

function orbit(dx, dy) {
  const cam = view.state.camera;
  const offset = sub(cam.eye, cam.target);
  const r = norm(offset);
  const azimuth = Math.atan2(offset[0], offset[2]) - dx * 0.01;
  const elevation = clamp(Math.asin(clamp(offset[1] / r, -1, 1)) + dy * 0.01, -1.5, 1.5);
  cam.eye = add(cam.target, [Math.sin(azimuth) * Math.cos(elevation) * r, Math.sin(elevation) * r,
    Math.cos(azimuth) * Math.cos(elevation) * r]);
}

function pan(dx, dy) {
  const cam = view.state.camera;
  const { right, up } = basis();
  const r = norm(sub(cam.eye, cam.target));
  const perPixel = 2 * r * Math.tan((cam.fov * Math.PI) / 360) / $("picture").clientHeight;
  const move = add(scale(right, -dx * perPixel), scale(up, dy * perPixel));
  cam.eye = add(cam.eye, move);
  cam.target = add(cam.target, move);
}

function zoom(factor) {
  const cam = view.state.camera;
  const offset = sub(cam.eye, cam.target);
  const framed = norm(sub(view.framed.eye, view.framed.target));
  const r = clamp(norm(offset) * factor, framed * 0.05, framed * 20);
  cam.eye = add(cam.target, scale(unit(offset), r));
}

// -- the light: a direction on the gizmo's sphere (as seen from the camera) ---------------
function lightFromDisc(u, v) {
  const d = Math.hypot(u, v);
  if (d > 1) { u /= d; v /= d; }
  const w = Math.sqrt(Math.max(0, 1 - u * u - v * v));
  const { forward, right, up } = basis();
  const direction = add(add(scale(right, u), scale(up, v)), scale(forward, -w));
  view.state.light.direction = unit(direction);
  drawGizmo();
}

function drawGizmo() {
  const canvas = $("gizmo");
  const g = canvas.getContext("2d");
  const c = canvas.width / 2, radius = c - 6;
  g.clearRect(0, 0, canvas.width, canvas.height);
  g.fillStyle = "#fff"; g.strokeStyle = "#555";
  g.beginPath(); g.arc(c, c, radius, 0, 2 * Math.PI); g.fill(); g.stroke();
  if (!view.state) return;
  const { forward, right, up } = basis();
  const l = view.state.light.direction;
  const x = c + dot(l, right) * radius, y = c - dot(l, up) * radius;
  g.beginPath(); g.arc(x, y, 6, 0, 2 * Math.PI);
  if (dot(l, forward) <= 0) { g.fillStyle = "#e8b400"; g.fill(); } else { g.stroke(); }  // hollow: behind the object
}

function discPoint(event, element) {
  const box = element.getBoundingClientRect();
  return [((event.clientX - box.left) / box.width) * 2 - 1, 1 - ((event.clientY - box.top) / box.height) * 2];
}

const gizmo = $("gizmo");
gizmo.addEventListener("pointerdown", (event) => {
  gizmo.setPointerCapture(event.pointerId);
  lightFromDisc(...discPoint(event, gizmo));
  request(true);
});
gizmo.addEventListener("pointermove", (event) => {
  if (!gizmo.hasPointerCapture(event.pointerId)) return;
  lightFromDisc(...discPoint(event, gizmo));
  request(true);
});
gizmo.addEventListener("pointerup", () => request(false));

// -- pointers on the picture: orbit, pan (shift or right button), light (ctrl), pinch zoom --
const picture = $("picture");
const pointers = new Map();
let mode = null;
picture.addEventListener("contextmenu", (event) => event.preventDefault());
picture.addEventListener("pointerdown", (event) => {
  picture.setPointerCapture(event.pointerId);
  pointers.set(event.pointerId, [event.clientX, event.clientY]);
  mode = pointers.size > 1 ? "pinch" : event.ctrlKey ? "light" : event.shiftKey || event.button === 2 ? "pan" : "orbit";
  if (mode === "light") { lightFromDisc(...discPoint(event, picture)); request(true); }
});
picture.addEventListener("pointermove", (event) => {
  const before = pointers.get(event.pointerId);
  if (!before || !view.state) return;
  const now = [event.clientX, event.clientY];
  if (mode === "pinch" && pointers.size === 2) {
    const other = [...pointers].find(([id]) => id !== event.pointerId)[1];
    const was = Math.hypot(before[0] - other[0], before[1] - other[1]);
    const is = Math.hypot(now[0] - other[0], now[1] - other[1]);
    if (is > 0) zoom(was / is);
  } else if (mode === "light") lightFromDisc(...discPoint(event, picture));
  else if (mode === "pan") pan(now[0] - before[0], now[1] - before[1]);
  else if (mode === "orbit") orbit(now[0] - before[0], now[1] - before[1]);
  pointers.set(event.pointerId, now);
  drawGizmo();
  request(true);
});
function release(event) {
  if (!pointers.delete(event.pointerId)) return;
  if (pointers.size === 0) { mode = null; request(false); }
}
picture.addEventListener("pointerup", release);
picture.addEventListener("pointercancel", release);
picture.addEventListener("wheel", (event) => {
  event.preventDefault();
  if (!view.state) return;
  zoom(Math.exp(event.deltaY * 0.001));
  request(true);
  clearTimeout(view.wheelRest);
  view.wheelRest = setTimeout(() => request(false), 200);
}, { passive: false });

document.addEventListener("keydown", (event) => {
  if (!view.state || event.target.tagName === "INPUT" || event.target.tagName === "SELECT") return;
  if (event.key === "f" || event.key === "F" || event.key === "Home") {
    view.state.camera = JSON.parse(JSON.stringify(view.framed));
    drawGizmo();
    request(false);
  }
});
