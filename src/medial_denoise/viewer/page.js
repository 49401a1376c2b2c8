// medial-denoise viewer: fetches /api/result once in full per axis, then only the compact
// statuses on each change, and draws on a canvas. No dependencies, nothing from the internet.
"use strict";

const $ = (id) => document.getElementById(id);
const canvas = $("view");
const ctx = canvas.getContext("2d");
const STATUS = ["pruned", "kept", "restored"];
const MIN_LOG = -2, MAX_LOG = 1;  // slider: 10^-2 % .. 10^1 %
// The controls of a view's options; their initial values come from api/options (the
// library's defaults), never from this file.
const TEXTS = ["threshold", "tolerance", "min_gain", "max_slope", "ligature", "min_turn",
  "min_spread", "limb_length", "limb_ratio"];
const CHOICES = ["restoration", "chains", "follow", "spread_at"];
const LABELS = {
  ends: "end nodes", all: "every kept node", departure: "every kept node, departure test",
  smooth: "smoothest child", heavy: "heaviest child",
  links: "every link", head: "first link only",
};

const PINNED_TITLE = "pinned by the paper's rule";

const state = {
  inputs: [], input: 0, doc: null, axisId: null, status: null, geom: null,
  view: null, seq: 0, shown: 0, drag: null, pinned: {},
};

function sliderToPercent(v) { return Math.pow(10, MIN_LOG + (MAX_LOG - MIN_LOG) * v / 1000); }
function percentToSlider(p) {
  return Math.round(1000 * (Math.log10(p) - MIN_LOG) / (MAX_LOG - MIN_LOG));
}
function fmtPercent(p) { return `${Number(p.toPrecision(3))}%`; }

// The view's query: every control, but not those the chosen restoration rule pins (their
// greyed values change nothing), so the server's command line leaves them out too.
function query(compact) {
  const pinned = state.pinned[$("restoration").value] || [];
  const q = new URLSearchParams({ input: String(state.input) });
  for (const id of TEXTS) if (!pinned.includes(id)) q.set(id, $(id).value.trim());
  q.set("restore", $("restore").checked ? "1" : "0");
  for (const id of CHOICES) if (!pinned.includes(id)) q.set(id, $(id).value);
  if (compact) q.set("compact", "1");
  return q.toString();
}

function setControls(options) {
  for (const id of CHOICES) {
    const sel = $(id);
    for (const value of options.choices[id]) {
      const opt = document.createElement("option");
      opt.value = value; opt.textContent = LABELS[value] || value;
      sel.appendChild(opt);
    }
  }
  const d = options.defaults;
  for (const id of [...TEXTS, ...CHOICES]) $(id).value = d[id];
  $("restore").checked = d.restore;
  // Which options each restoration rule fixes: the server's list (the library's rule).
  state.pinned = options.pinned || {};
  for (const id of [...TEXTS, ...CHOICES]) $(id).dataset.title = $(id).title;
  syncSlider();
  syncPinned();
}

// Grey out the controls of the options the chosen restoration rule pins, and only those.
function syncPinned() {
  const pinned = state.pinned[$("restoration").value] || [];
  for (const id of [...TEXTS, ...CHOICES]) {
    const el = $(id), on = pinned.includes(id);
    el.disabled = on;
    el.title = on ? PINNED_TITLE : el.dataset.title;
    const label = document.querySelector(`label[for=${id}]`);
    if (label) { label.classList.toggle("pinned", on); label.title = on ? PINNED_TITLE : ""; }
  }
}

function syncSlider() {
  const t = $("threshold").value.trim();
  if (t.endsWith("%") && Number(t.slice(0, -1)) > 0) {
    $("slider").value = String(percentToSlider(Number(t.slice(0, -1))));
  }
}

async function getJSON(url) {
  const resp = await fetch(url);
  const body = await resp.json();
  if (!resp.ok) throw new Error(body.error || `HTTP ${resp.status}`);
  return body;
}

function decodeStatus(b64) {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function loadGeometry(doc) {
  const n = doc.nodes.length;
  const g = {
    n, x: new Float64Array(n), y: new Float64Array(n), r: new Float64Array(n),
    edges: new Int32Array(doc.edges.length * 2), loops: [],
    flip: doc.coordinates === "geometry" && !doc.y_down ? -1 : 1,
  };
  const status = new Uint8Array(n);
  doc.nodes.forEach((node, i) => {
    g.x[i] = node.x; g.y[i] = node.y; g.r[i] = node.radius;
    status[i] = STATUS.indexOf(node.status);
  });
  doc.edges.forEach((e, i) => { g.edges[2 * i] = e[0]; g.edges[2 * i + 1] = e[1]; });
  for (const obj of doc.boundary.loops) for (const loop of obj) g.loops.push(loop);
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (const loop of g.loops) for (const [x, y] of loop) {
    x0 = Math.min(x0, x); x1 = Math.max(x1, x);
    y0 = Math.min(y0, y * g.flip); y1 = Math.max(y1, y * g.flip);
  }
  g.bounds = isFinite(x0) ? [x0, y0, x1, y1] : [0, 0, 1, 1];
  return { g, status };
}

function fitView() {
  const [x0, y0, x1, y1] = state.geom.bounds;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const s = 0.92 * Math.min(w / Math.max(x1 - x0, 1e-9), h / Math.max(y1 - y0, 1e-9));
  state.view = { s, tx: w / 2 - s * (x0 + x1) / 2, ty: h / 2 - s * (y0 + y1) / 2 };
}

function showCounts(c) {
  for (const k of ["kept", "restored", "pruned", "specks", "holes"]) {
    $(`count-${k}`).textContent = String(c[k]);
  }
}

function draw() {
  const g = state.geom, st = state.status;
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr)) canvas.width = Math.round(w * dpr);
  if (canvas.height !== Math.round(h * dpr)) canvas.height = Math.round(h * dpr);
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  if (!g) return;
  const { s, tx, ty } = state.view, f = g.flip;
  const X = (i) => s * g.x[i] + tx, Y = (i) => s * f * g.y[i] + ty;
  // reconstruction: the union of the circles of the kept axis
  ctx.fillStyle = "#9fd39f";
  ctx.beginPath();
  for (let i = 0; i < g.n; i++) {
    if (st[i] === 0) continue;
    const r = s * g.r[i];
    ctx.moveTo(X(i) + r, Y(i));
    ctx.arc(X(i), Y(i), r, 0, 2 * Math.PI);
  }
  ctx.fill("nonzero");
  // input boundary
  ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
  ctx.beginPath();
  for (const loop of g.loops) {
    loop.forEach(([x, y], j) => {
      const px = s * x + tx, py = s * f * y + ty;
      if (j === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
    });
    ctx.closePath();
  }
  ctx.stroke();
  // axis: all edges faint, then kept (blue) and restored (red) ones
  const paths = [new Path2D(), new Path2D(), new Path2D()];
  const drawn = [0, 0, 0];
  for (let k = 0; k < g.edges.length; k += 2) {
    const a = g.edges[k], b = g.edges[k + 1];
    const cls = st[a] === 0 || st[b] === 0 ? 0 : (st[a] === 2 || st[b] === 2 ? 2 : 1);
    paths[cls].moveTo(X(a), Y(a)); paths[cls].lineTo(X(b), Y(b));
    drawn[cls]++;
  }
  const styles = [["#bbb", 0.8], ["#1f5fd0", 1.6], ["#e01010", 1.8]];
  styles.forEach(([color, width], cls) => {
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.stroke(paths[cls]);
  });
  canvas.dataset.keptEdges = String(drawn[1]);
  canvas.dataset.restoredEdges = String(drawn[2]);
  canvas.dataset.prunedEdges = String(drawn[0]);
  canvas.dataset.drawn = String(++state.shown);
}

function downloadLink() {
  // The same writers as the command line, on the server: api/download returns the file.
  const q = new URLSearchParams(query(false));
  q.set("format", $("format").value);
  $("download").href = `api/download?${q.toString()}`;
}

async function update() {
  const seq = ++state.seq;
  canvas.dataset.requested = String(seq);  // the latest request; dataset.answered: drawn
  downloadLink();
  const t0 = performance.now();
  try {
    let doc = await getJSON(`api/result?${query(true)}`);
    if (doc.axis_id !== state.axisId) {
      doc = await getJSON(`api/result?${query(false)}`);
      if (seq !== state.seq) return;
      const { g, status } = loadGeometry(doc);
      const first = !state.geom || state.doc?.source !== doc.source;
      state.geom = g; state.doc = doc; state.axisId = doc.axis_id; state.status = status;
      if (first || !state.view) fitView();
    } else {
      if (seq !== state.seq) return;
      state.status = decodeStatus(doc.status);
    }
    showCounts(doc.counts);
    // Made by the server from the checked options: only those that differ from the defaults.
    $("cli").value = doc.command;
    $("error").textContent = "";
    requestAnimationFrame(() => {
      draw();
      canvas.dataset.answered = String(seq);
      $("latency").textContent = `${Math.round(performance.now() - t0)} ms`;
      // The next frame starts once this one is painted: input event to painted frame.
      const since = state.inputAt;
      requestAnimationFrame(() => {
        if (since !== undefined) canvas.dataset.frameMs = (performance.now() - since).toFixed(1);
      });
    });
  } catch (err) {
    if (seq === state.seq) {
      $("error").textContent = String(err.message || err);
      $("cli").value = "";  // no command for a view that could not be computed,
      $("download").removeAttribute("href");  // nor a download (it would only fail)
      canvas.dataset.answered = String(seq);
    }
  }
}

function nearest(px, py) {
  const g = state.geom;
  if (!g) return -1;
  const { s, tx, ty } = state.view;
  const x = (px - tx) / s, y = (py - ty) / (s * g.flip);
  let best = -1, bestD = (8 / s) ** 2;
  for (let i = 0; i < g.n; i++) {
    const d = (g.x[i] - x) ** 2 + (g.y[i] - y) ** 2;
    if (d < bestD) { bestD = d; best = i; }
  }
  return best;
}

canvas.addEventListener("mousemove", (ev) => {
  const tip = $("tip");
  if (state.drag) {
    state.view.tx = state.drag.tx + ev.offsetX - state.drag.x;
    state.view.ty = state.drag.ty + ev.offsetY - state.drag.y;
    draw();
    return;
  }
  const i = nearest(ev.offsetX, ev.offsetY);
  if (i < 0) { tip.style.display = "none"; return; }
  const node = state.doc.nodes[i];
  const fmt = (v) => (v === null ? "-" : Number(v.toPrecision(4)));
  tip.textContent = `node ${i} (${STATUS[state.status[i]]})\nradius ${fmt(node.radius)}\n` +
    `subtree area ${fmt(node.subtree_area)}\ngradient ${fmt(node.gradient)}` +
    (node.protected ? "\nprotected (around a hole)" : "");
  tip.dataset.node = String(i);
  tip.style.left = `${ev.offsetX + 14}px`; tip.style.top = `${ev.offsetY + 14}px`;
  tip.style.display = "block";
});
canvas.addEventListener("mouseleave", () => { $("tip").style.display = "none"; state.drag = null; });
canvas.addEventListener("mousedown", (ev) => {
  if (state.view) state.drag = { x: ev.offsetX, y: ev.offsetY, tx: state.view.tx, ty: state.view.ty };
});
window.addEventListener("mouseup", () => { state.drag = null; });
canvas.addEventListener("wheel", (ev) => {
  if (!state.view) return;
  ev.preventDefault();
  const k = Math.exp(-ev.deltaY * 0.0015), v = state.view;
  v.tx = ev.offsetX - k * (ev.offsetX - v.tx); v.ty = ev.offsetY - k * (ev.offsetY - v.ty);
  v.s *= k;
  draw();
}, { passive: false });
window.addEventListener("resize", () => { if (state.geom) { fitView(); draw(); } });

$("slider").addEventListener("input", () => {
  state.inputAt = performance.now();
  $("threshold").value = fmtPercent(sliderToPercent(Number($("slider").value)));
  update();
});
$("threshold").addEventListener("change", () => { syncSlider(); update(); });
for (const id of ["restore", ...TEXTS.slice(1), ...CHOICES]) {
  $(id).addEventListener("change", update);
}
$("restoration").addEventListener("change", syncPinned);
$("input").addEventListener("change", () => {
  state.input = Number($("input").value); state.axisId = null; state.view = null;
  update();
});
$("format").addEventListener("change", () => {
  if ($("download").hasAttribute("href")) downloadLink();  // none while an error is shown
});
$("copy").addEventListener("click", () => {
  $("cli").select();
  if (navigator.clipboard) navigator.clipboard.writeText($("cli").value).catch(() => {});
});

(async function start() {
  let options;
  try {
    [state.inputs, options] = await Promise.all([getJSON("api/inputs"), getJSON("api/options")]);
  } catch (err) { $("error").textContent = String(err.message || err); return; }
  setControls(options);
  for (const opt of [...$("format").options]) {  // gpkg only with the geo extra
    if (!options.formats.includes(opt.value)) opt.remove();
  }
  for (const item of state.inputs) {
    const opt = document.createElement("option");
    opt.value = String(item.index); opt.textContent = item.name;
    $("input").appendChild(opt);
  }
  $("input").parentElement.querySelector("label[for=input]").hidden = state.inputs.length < 2;
  $("input").hidden = state.inputs.length < 2;
  update();
})();
