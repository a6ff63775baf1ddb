// ndtloc's viewer: a foxglove.websocket.v1 client that decodes our CDR messages and draws them with
// WebGL. Written by hand (no framework, no build step): the page is these three files, served by
// the daemon or `ndtloc view` from its binary. Counters of what arrived are kept in window.ndtloc
// and in #counters (tests read them from the DOM).
"use strict";

const counters = { connected: 0, channels: 0, maps: 0, map_points: 0, scans: 0, scan_points: 0, poses: 0,
                   statuses: 0, references: 0, frames: 0, errors: 0, last_state: "", last_level: "" };
window.ndtloc = counters;

// ---- CDR (XCDR1, little or big endian, alignment from the end of the 4-byte encapsulation) ----
class Cdr {
  constructor(buffer, offset, length) {
    this.view = new DataView(buffer, offset, length);
    this.little = this.view.getUint8(1) === 1;
    this.pos = 4;
  }
  align(n) { const r = (this.pos - 4) % n; if (r) this.pos += n - r; }
  u8() { return this.view.getUint8(this.pos++); }
  u32() { this.align(4); const v = this.view.getUint32(this.pos, this.little); this.pos += 4; return v; }
  i32() { this.align(4); const v = this.view.getInt32(this.pos, this.little); this.pos += 4; return v; }
  f64() { this.align(8); const v = this.view.getFloat64(this.pos, this.little); this.pos += 8; return v; }
  string() {
    const n = this.u32();
    const bytes = new Uint8Array(this.view.buffer, this.view.byteOffset + this.pos, Math.max(0, n - 1));
    this.pos += n;
    return new TextDecoder().decode(bytes);
  }
  bytes() {
    const n = this.u32();
    const b = new Uint8Array(this.view.buffer, this.view.byteOffset + this.pos, n);
    this.pos += n;
    return b;
  }
  header() { return { sec: this.i32(), nanosec: this.u32(), frame_id: this.string() }; }
}

function decodePointCloud2(c) {
  const header = c.header();
  const height = c.u32(), width = c.u32();
  const fields = {};
  for (let i = 0, n = c.u32(); i < n; ++i) {
    const name = c.string(), offset = c.u32(), datatype = c.u8(), count = c.u32();
    fields[name] = { offset, datatype, count };
  }
  const bigEndian = c.u8() !== 0;
  const pointStep = c.u32(), rowStep = c.u32();
  const data = c.bytes();
  const count = width * height;
  const xyz = new Float32Array(count * 3);
  const value = new Float32Array(count);
  const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
  const fx = fields.x, fy = fields.y, fz = fields.z, fs = fields.score || fields.intensity;
  const read = (f, at) => f.datatype === 8 ? view.getFloat64(at + f.offset, !bigEndian) : view.getFloat32(at + f.offset, !bigEndian);
  let n = 0;
  if (fx && fy && fz && (fx.datatype === 7 || fx.datatype === 8)) {
    for (let row = 0; row < height; ++row)
      for (let col = 0; col < width; ++col) {
        const at = row * rowStep + col * pointStep;
        if (at + pointStep > data.byteLength) break;
        const x = read(fx, at), y = read(fy, at), z = read(fz, at);
        if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) continue;
        xyz[3 * n] = x, xyz[3 * n + 1] = y, xyz[3 * n + 2] = z;
        value[n] = fs && (fs.datatype === 7 || fs.datatype === 8) ? read(fs, at) : NaN;
        ++n;
      }
  }
  return { header, xyz: xyz.subarray(0, 3 * n), value: value.subarray(0, n), count: n, scored: !!fields.score };
}

function decodePose(c) {
  const header = c.header();
  const p = [c.f64(), c.f64(), c.f64()], q = [c.f64(), c.f64(), c.f64(), c.f64()];
  const cov = [];
  for (let i = 0; i < 36; ++i) cov.push(c.f64());
  return { header, p, q, cov, t: header.sec + header.nanosec * 1e-9 };
}

function decodeDiagnostics(c) {
  c.header();
  const out = [];
  for (let i = 0, n = c.u32(); i < n; ++i) {
    const level = c.u8(), name = c.string(), message = c.string(), hardware = c.string();
    const values = {};
    for (let k = 0, m = c.u32(); k < m; ++k) { const key = c.string(); values[key] = c.string(); }
    out.push({ level, name, message, hardware, values });
  }
  return out;
}

// ---- state ----
const state = {
  map: null, scan: null, pose: null, path: [], reference: [], status: {}, history: [],
  camera: "follow", orbit: { yaw: -Math.PI / 2, pitch: 0.9, distance: 60, target: [0, 0, 0] },
};
const MAX_PATH = 20000, HISTORY_S = 180;
const LEVELS = ["OK", "WARN", "ERROR", "STALE"];  // diagnostic_msgs/DiagnosticStatus's levels

function yawOf(q) { const [x, y, z, w] = q; return Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)); }

function onMessage(channel, buffer, offset, length) {
  changed();
  const c = new Cdr(buffer, offset, length);
  const type = channel.schemaName;
  if (type === "sensor_msgs/msg/PointCloud2") {
    const cloud = decodePointCloud2(c);
    if (channel.topic === "/map") {
      state.map = upload(cloud, "map"); counters.maps++; counters.map_points = cloud.count;
    } else {
      // The scored scan when the server sends one; the plain matched scan otherwise.
      const scored = channel.topic === "/ndtloc/scan_scores";
      const now = performance.now();
      if (scored) state.lastScored = now;
      else if (state.lastScored && now - state.lastScored < 1000) return;
      state.scan = upload(cloud, "scan"); counters.scans++; counters.scan_points = cloud.count;
      if (scored) counters.scored_scans = (counters.scored_scans || 0) + 1;
    }
  } else if (type === "geometry_msgs/msg/PoseWithCovarianceStamped") {
    const pose = decodePose(c);
    if (channel.topic === "/localized_pose") {
      state.pose = pose; counters.poses++;
      state.path.push(pose.p);
      if (state.path.length > MAX_PATH) state.path.splice(0, state.path.length - MAX_PATH);
    } else {
      state.reference.push(pose.p); counters.references++;
      if (state.reference.length > MAX_PATH) state.reference.splice(0, state.reference.length - MAX_PATH);
    }
  } else if (type === "diagnostic_msgs/msg/DiagnosticArray") {
    // The matcher says the same on /ndt_status and /diagnostics: taken once, from /diagnostics.
    if (channel.topic === "/ndt_status") return;
    for (const s of decodeDiagnostics(c)) {
      if (!("nvtl" in s.values)) continue;
      state.status = Object.assign({ level: s.level, message: s.message }, s.values);
      counters.statuses++; counters.last_state = s.values.state || "";
      counters.last_level = LEVELS[s.level] || String(s.level);
      const t = performance.now() / 1000;
      state.history.push({ t, latency: +s.values.latency_ms, nvtl: +s.values.nvtl });
      while (state.history.length && state.history[0].t < t - HISTORY_S) state.history.shift();
    }
    showStatus();
  }
}

// ---- connection ----
function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  const channels = new Map(), bySubscription = new Map();
  let nextSubscription = 1;
  ws.onopen = () => { counters.connected++; };
  ws.onmessage = (e) => {
    try {
      if (typeof e.data === "string") {
        const m = JSON.parse(e.data);
        if (m.op === "advertise") {
          const wanted = [];
          for (const ch of m.channels) {
            channels.set(ch.id, ch); counters.channels++;
            if (ch.encoding !== "cdr") continue;
            const id = nextSubscription++;
            bySubscription.set(id, ch);
            wanted.push({ id, channelId: ch.id });
          }
          if (wanted.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: wanted }));
        }
        return;
      }
      const view = new DataView(e.data);
      if (view.getUint8(0) !== 1) return;  // time frames: the panel shows the data's stamps instead
      const ch = bySubscription.get(view.getUint32(1, true));
      if (ch) onMessage(ch, e.data, 13, e.data.byteLength - 13);
    } catch (err) {
      counters.errors++;
      console.error(err);
    }
  };
  ws.onclose = () => setTimeout(connect, 1000);
}

// ---- WebGL ----
const canvas = document.getElementById("scene");
const gl = canvas.getContext("webgl", { antialias: true });
const vertexShader = `
attribute vec3 position; attribute vec3 color; uniform mat4 mvp; uniform float size; varying vec3 v;
void main() { gl_Position = mvp * vec4(position, 1.0); gl_PointSize = size; v = color; }`;
const fragmentShader = `precision mediump float; varying vec3 v; void main() { gl_FragColor = vec4(v, 1.0); }`;
function compile(type, text) {
  const s = gl.createShader(type); gl.shaderSource(s, text); gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
  return s;
}
const program = gl.createProgram();
gl.attachShader(program, compile(gl.VERTEX_SHADER, vertexShader));
gl.attachShader(program, compile(gl.FRAGMENT_SHADER, fragmentShader));
gl.linkProgram(program);
const loc = { position: gl.getAttribLocation(program, "position"), color: gl.getAttribLocation(program, "color"),
              mvp: gl.getUniformLocation(program, "mvp"), size: gl.getUniformLocation(program, "size") };

// Height colours for the map; NDT score (low red .. high green) or a flat colour for the scan.
function colours(cloud, kind) {
  const n = cloud.count, out = new Float32Array(3 * n);
  if (kind === "map") {
    let lo = Infinity, hi = -Infinity;
    for (let i = 0; i < n; ++i) { const z = cloud.xyz[3 * i + 2]; if (z < lo) lo = z; if (z > hi) hi = z; }
    const span = Math.max(1e-3, Math.min(hi - lo, 20));
    for (let i = 0; i < n; ++i) {
      const t = Math.min(1, Math.max(0, (cloud.xyz[3 * i + 2] - lo) / span));
      out[3 * i] = 0.25 + 0.35 * t, out[3 * i + 1] = 0.3 + 0.3 * t, out[3 * i + 2] = 0.45 + 0.25 * (1 - t);
    }
  } else {
    for (let i = 0; i < n; ++i) {
      const s = cloud.value[i];
      if (cloud.scored && Number.isFinite(s)) {
        const t = Math.min(1, Math.max(0, s));  // the best single-voxel score, 0 .. ~1
        out[3 * i] = 1 - t, out[3 * i + 1] = 0.3 + 0.7 * t, out[3 * i + 2] = 0.1;
      } else { out[3 * i] = 1, out[3 * i + 1] = 0.85, out[3 * i + 2] = 0.2; }
    }
  }
  return out;
}
function upload(cloud, kind) {
  const position = gl.createBuffer(), color = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, position); gl.bufferData(gl.ARRAY_BUFFER, cloud.xyz, gl.STATIC_DRAW);
  gl.bindBuffer(gl.ARRAY_BUFFER, color); gl.bufferData(gl.ARRAY_BUFFER, colours(cloud, kind), gl.STATIC_DRAW);
  const old = kind === "map" ? state.map : state.scan;
  if (old) { gl.deleteBuffer(old.position); gl.deleteBuffer(old.color); }
  return { position, color, count: cloud.count };
}
function drawArrays(mode, position, color, count, size, mvp) {
  gl.useProgram(program);
  gl.uniformMatrix4fv(loc.mvp, false, mvp); gl.uniform1f(loc.size, size);
  gl.bindBuffer(gl.ARRAY_BUFFER, position); gl.enableVertexAttribArray(loc.position);
  gl.vertexAttribPointer(loc.position, 3, gl.FLOAT, false, 0, 0);
  gl.bindBuffer(gl.ARRAY_BUFFER, color); gl.enableVertexAttribArray(loc.color);
  gl.vertexAttribPointer(loc.color, 3, gl.FLOAT, false, 0, 0);
  gl.drawArrays(mode, 0, count);
}
const scratch = { position: gl.createBuffer(), color: gl.createBuffer() };
function drawLine(points, rgb, mode, mvp) {
  if (points.length < 2) return;
  const p = new Float32Array(points.length * 3), c = new Float32Array(points.length * 3);
  points.forEach((q, i) => { p.set(q, 3 * i); c.set(rgb, 3 * i); });
  gl.bindBuffer(gl.ARRAY_BUFFER, scratch.position); gl.bufferData(gl.ARRAY_BUFFER, p, gl.DYNAMIC_DRAW);
  gl.bindBuffer(gl.ARRAY_BUFFER, scratch.color); gl.bufferData(gl.ARRAY_BUFFER, c, gl.DYNAMIC_DRAW);
  drawArrays(mode, scratch.position, scratch.color, points.length, 1, mvp);
}

// Column-major 4x4 matrices.
function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
  return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
}
function lookAt(eye, target, up) {
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const norm = (a) => { const l = Math.hypot(...a) || 1; return [a[0] / l, a[1] / l, a[2] / l]; };
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const z = norm(sub(eye, target)), x = norm(cross(up, z)), y = cross(z, x);
  return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1];
}
function multiply(a, b) {
  const o = new Float32Array(16);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) {
    let s = 0; for (let k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k]; o[c * 4 + r] = s;
  }
  return o;
}

function cameraMatrix() {
  const o = state.orbit, pose = state.pose;
  let target = o.target, yaw = o.yaw, pitch = o.pitch, distance = o.distance;
  if (pose && state.camera !== "free") target = pose.p;
  if (state.camera === "follow" && pose) yaw = yawOf(pose.q) + Math.PI, pitch = 0.45, distance = 45;
  if (state.camera === "top") pitch = 1.55, yaw = -Math.PI / 2, distance = Math.max(distance, 120);
  const eye = [target[0] + distance * Math.cos(pitch) * Math.cos(yaw), target[1] + distance * Math.cos(pitch) * Math.sin(yaw),
               target[2] + distance * Math.sin(pitch)];
  const aspect = canvas.width / Math.max(1, canvas.height);
  return multiply(perspective(0.9, aspect, 0.5, 5000), lookAt(eye, target, [0, 0, 1]));
}

// The pose as an arrow and its 1-sigma x/y ellipse.
function poseShapes(pose) {
  const yaw = yawOf(pose.q), [x, y, z] = pose.p, L = 3;
  const arrow = [[x, y, z], [x + L * Math.cos(yaw), y + L * Math.sin(yaw), z],
                 [x + 0.7 * L * Math.cos(yaw + 0.3), y + 0.7 * L * Math.sin(yaw + 0.3), z], [x + L * Math.cos(yaw), y + L * Math.sin(yaw), z],
                 [x + 0.7 * L * Math.cos(yaw - 0.3), y + 0.7 * L * Math.sin(yaw - 0.3), z]];
  const a = pose.cov[0], b = pose.cov[1], d = pose.cov[7];
  const tr = (a + d) / 2, det = a * d - b * b, disc = Math.sqrt(Math.max(0, tr * tr - det));
  const l1 = tr + disc, l2 = Math.max(0, tr - disc), angle = Math.atan2(l1 - a, b || 1e-12);
  // Drawn at least 0.3 m across, so a tight covariance still shows.
  const r1 = Math.max(0.3, Math.sqrt(l1)), r2 = Math.max(0.3, Math.sqrt(l2));
  const ellipse = [];
  for (let i = 0; i <= 48; ++i) {
    const t = (2 * Math.PI * i) / 48, u = r1 * Math.cos(t), v = r2 * Math.sin(t);
    ellipse.push([x + u * Math.cos(angle) - v * Math.sin(angle), y + u * Math.sin(angle) + v * Math.cos(angle), z]);
  }
  return { arrow, ellipse };
}

// Drawn when something changed (data, the camera, the window), not every frame: a software
// renderer or a laptop on battery is spared, and messages are taken in between.
let dirty = true;
function changed() { dirty = true; }
function draw() {
  requestAnimationFrame(draw);
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (!dirty && canvas.width === w && canvas.height === h) return;
  dirty = false;
  if (canvas.width !== w || canvas.height !== h) canvas.width = w, canvas.height = h;
  gl.viewport(0, 0, canvas.width, canvas.height);
  gl.clearColor(0.07, 0.08, 0.1, 1); gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
  gl.enable(gl.DEPTH_TEST);
  const mvp = cameraMatrix();
  if (state.map) drawArrays(gl.POINTS, state.map.position, state.map.color, state.map.count, 1.5, mvp);
  if (state.scan) drawArrays(gl.POINTS, state.scan.position, state.scan.color, state.scan.count, 2.5, mvp);
  drawLine(state.reference, [0.6, 0.6, 0.6], gl.LINE_STRIP, mvp);
  drawLine(state.path, [0.2, 0.8, 1.0], gl.LINE_STRIP, mvp);
  if (state.pose) {
    const s = poseShapes(state.pose);
    drawLine(s.arrow, [1, 0.3, 0.3], gl.LINE_STRIP, mvp);
    drawLine(s.ellipse, [1, 0.6, 0.1], gl.LINE_STRIP, mvp);
  }
  counters.frames++;
  drawPlot();
  document.getElementById("counters").textContent = JSON.stringify(counters);
}

// ---- panel ----
function showStatus() {
  const s = state.status, level = s.level === undefined ? undefined : LEVELS[s.level] || String(s.level);
  const rows = [["level", level], ["state", s.state], ["NVTL", s.nvtl], ["iterations", s.iterations],
    ["latency ms", s.latency_ms], ["match ms", s.execution_time_ms], ["points", s.points],
    ["error ellipse m", s.error_ellipse_long_m], ["instability", s.pose_instability], ["message", s.message]];
  const shown = (v) => (v === undefined ? "" : String(v).replace(/</g, "&lt;"));
  document.getElementById("status").innerHTML = rows.map(([k, v]) =>
    `<tr><th>${k}</th><td${k === "level" ? ` class="level-${shown(v)}"` : ""}>${shown(v)}</td></tr>`).join("");
}
function drawPlot() {
  const c = document.getElementById("plot"), g = c.getContext("2d");
  g.fillStyle = "#111"; g.fillRect(0, 0, c.width, c.height);
  const hist = state.history;
  if (hist.length < 2) return;
  const t1 = hist[hist.length - 1].t, t0 = t1 - HISTORY_S;
  const series = [["latency", "#4cf", Math.max(20, ...hist.map((e) => e.latency || 0))], ["nvtl", "#fc4", 3]];
  series.forEach(([key, colour, top], k) => {
    g.strokeStyle = colour; g.beginPath();
    hist.forEach((e, i) => {
      const x = ((e.t - t0) / HISTORY_S) * c.width, y = c.height - (Math.min(top, e[key] || 0) / top) * (c.height - 4) - 2;
      i ? g.lineTo(x, y) : g.moveTo(x, y);
    });
    g.stroke();
    g.fillStyle = colour; g.fillText(`${key} (max ${top.toFixed(key === "nvtl" ? 0 : 0)})`, 4, 12 + 12 * k);
  });
}

document.querySelectorAll("#cameras button").forEach((b) => b.addEventListener("click", () => {
  state.camera = b.dataset.camera;
  if (state.camera === "free" && state.pose) state.orbit.target = state.pose.p.slice();
  document.querySelectorAll("#cameras button").forEach((o) => o.classList.toggle("on", o === b));
  changed();
}));
let drag = null;
canvas.addEventListener("mousedown", (e) => { drag = { x: e.clientX, y: e.clientY, button: e.button }; });
window.addEventListener("mouseup", () => { drag = null; });
window.addEventListener("mousemove", (e) => {
  if (!drag || state.camera !== "free") return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y, o = state.orbit;
  if (drag.button === 0) o.yaw -= dx * 0.005, o.pitch = Math.min(1.55, Math.max(0.05, o.pitch + dy * 0.005));
  else { const s = o.distance * 0.002; o.target[0] -= s * (dx * Math.sin(o.yaw) + dy * Math.cos(o.yaw)); o.target[1] += s * (dx * Math.cos(o.yaw) - dy * Math.sin(o.yaw)); }
  drag.x = e.clientX, drag.y = e.clientY;
  changed();
});
canvas.addEventListener("contextmenu", (e) => e.preventDefault());
canvas.addEventListener("wheel", (e) => { changed(); state.orbit.distance = Math.min(3000, Math.max(2, state.orbit.distance * Math.exp(e.deltaY * 0.001))); e.preventDefault(); }, { passive: false });
document.getElementById("legend").innerHTML =
  '<span style="color:#3cf">estimate</span> <span style="color:#999">reference</span> <span style="color:#f84">pose, 1-sigma</span> <span style="color:#ee4">scan</span>';

// ?hold=MS: the page's load event waits MS ms (the server answers /hold late), so a headless
// browser's DOM dump or screenshot shows it after data came.
const hold = new URLSearchParams(location.search).get("hold");
if (hold) { const img = document.createElement("img"); img.hidden = true; img.src = `/hold?ms=${+hold}`; document.body.appendChild(img); }

connect();
requestAnimationFrame(draw);
