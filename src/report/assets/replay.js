"use strict";
(function () {
  const D = JSON.parse(document.getElementById("replay-data").textContent);
  // A grid: intersections [row, col, x, y, geometry] and their geometries; one intersection:
  // the geometry at the origin.
  const network = Array.isArray(D.nodes);
  const nodes = network ? D.nodes : [[0, 0, 0, 0, 0]];
  const geometries = network ? D.geometries : [D.geometry];
  const G = D.geometry;
  const CM = 0.01, MRAD = 0.001, CS = 0.01;  // units of the embedded integers
  const FIELDS = 6;  // per vehicle in a frame: id, x, y, heading, acc, controlled
  const ACC_FULL_SCALE = 3;  // m/s^2: the colour scale saturates here
  const GREY = [185, 185, 185], RED = [200, 32, 32], GREEN = [32, 160, 64];
  const frames = D.frames;  // [t, awt, queued, crossed, collisions, vehicles]
  const times = frames.map(function (f) { return f[0] * CS; });
  const sizes = new Map();
  D.vehicles.forEach(function (v) { sizes.set(v[0], [v[2] * CM, v[3] * CM]); });
  const byId = [];  // per frame, lazily: vehicle id -> offset in its array
  function offsets(i) {
    if (!byId[i]) {
      const m = new Map(), a = frames[i][5];
      for (let k = 0; k < a.length; k += FIELDS) m.set(a[k], k);
      byId[i] = m;
    }
    return byId[i];
  }

  const canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider"), playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const zoomSelect = document.getElementById("zoom"), nodeSelect = document.getElementById("node");
  slider.max = String(frames.length - 1);
  let rows = 1, cols = 1;
  nodes.forEach(function (n) { rows = Math.max(rows, n[0] + 1); cols = Math.max(cols, n[1] + 1); });
  document.getElementById("info").textContent = "controller " + D.controller + ", demand " +
      D.demand + ", layout " + D.layout + (network ? ", " + rows + " x " + cols + " network" : "") +
      ", seed " + D.seed + ", " + frames.length + " decision steps; open with #t=SECONDS to " +
      "start paused at a time" + (network ? "; click an intersection to zoom to it" : "");
  if (network) {
    nodes.forEach(function (n, k) {
      const o = document.createElement("option");
      o.value = String(k);
      o.textContent = "intersection (" + n[0] + ", " + n[1] + ")";
      nodeSelect.appendChild(o);
    });
    nodeSelect.hidden = false;
    // Readable vehicles by default: 100 m around the intersection nearest the grid's centre.
    nodeSelect.value = String(Math.floor(rows / 2) * cols + Math.floor(cols / 2));
    zoomSelect.value = "100";
  }
  document.title = "sacrwb replay: " + D.controller + ", " + D.demand + ", seed " + D.seed;

  // The bounding box of every intersection's roads.
  let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity;
  nodes.forEach(function (n) {
    const g = geometries[n[4]];
    g.approach_lanes.concat(g.exit_lanes).forEach(function (s) {
      for (let k = 0; k < 4; k += 2) {
        minX = Math.min(minX, (n[2] + s[k]) * CM);
        maxX = Math.max(maxX, (n[2] + s[k]) * CM);
        minY = Math.min(minY, (n[3] + s[k + 1]) * CM);
        maxY = Math.max(maxY, (n[3] + s[k + 1]) * CM);
      }
    });
  });
  const margin = G.lane_width * CM;
  // Centre and half-width of the view, metres.
  function view() {
    const z = zoomSelect.value, n = nodes[Number(nodeSelect.value) || 0];
    if (z === "box") return [n[2] * CM, n[3] * CM, G.box_half * CM + G.control * CM + 10];
    if (z === "100") return [n[2] * CM, n[3] * CM, 100];
    return [(minX + maxX) / 2, (minY + maxY) / 2,
            Math.max(maxX - minX, maxY - minY) / 2 + margin];
  }

  let t = times[0], playing = false, lastTs = null;

  function frameAt(time) {  // last frame at or before time (the first one before it)
    let lo = 0, hi = frames.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= time + 1e-9) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function accColour(a) {
    const k = Math.max(-1, Math.min(1, a / ACC_FULL_SCALE));
    const end = k < 0 ? RED : GREEN, w = Math.abs(k);
    const c = GREY.map(function (g, n) { return Math.round(g + (end[n] - g) * w); });
    return "rgb(" + c[0] + "," + c[1] + "," + c[2] + ")";
  }
  function strip(s, width) {  // a segment drawn as a band of the given width, metres
    ctx.lineWidth = width;
    ctx.beginPath();
    ctx.moveTo(s[0] * CM, s[1] * CM);
    ctx.lineTo(s[2] * CM, s[3] * CM);
    ctx.stroke();
  }
  function counter(id, text) { document.getElementById(id).textContent = text; }

  // One intersection's roads, box, control zones, stop lines and paths, in its own frame.
  function drawGeometry(g, px) {
    const lane = g.lane_width * CM;
    ctx.lineCap = "butt";
    ctx.strokeStyle = "#4a4a4a";
    g.approach_lanes.concat(g.exit_lanes).forEach(function (s) { strip(s, lane); });
    ctx.fillStyle = "#4a4a4a";
    const b = g.box_half * CM;
    ctx.fillRect(-b, -b, 2 * b, 2 * b);
    ctx.strokeStyle = "rgba(255,190,0,0.45)";
    g.control_zones.forEach(function (s) { strip(s, lane); });
    ctx.strokeStyle = "rgba(255,255,255,0.35)";  // lane edges
    g.approach_lanes.concat(g.exit_lanes).forEach(function (s) {
      const dx = s[2] - s[0], dy = s[3] - s[1], n = Math.hypot(dx, dy) || 1;
      const ox = -dy / n * g.lane_width / 2, oy = dx / n * g.lane_width / 2;
      [1, -1].forEach(function (side) {
        strip([s[0] + side * ox, s[1] + side * oy, s[2] + side * ox, s[3] + side * oy], px);
      });
    });
    ctx.strokeStyle = "#ffffff";
    g.stop_lines.forEach(function (s) { strip(s, Math.max(0.4, 2 * px)); });
    ctx.strokeStyle = "rgba(255,255,255,0.3)";
    ctx.lineWidth = px;
    ctx.setLineDash([1, 1]);
    g.paths.forEach(function (p) {
      ctx.beginPath();
      for (let k = 0; k + 1 < p.length; k += 2) {
        if (k === 0) ctx.moveTo(p[0] * CM, p[1] * CM); else ctx.lineTo(p[k] * CM, p[k + 1] * CM);
      }
      ctx.stroke();
    });
    ctx.setLineDash([]);
  }

  function draw() {
    const i = frameAt(t), j = Math.min(i + 1, frames.length - 1);
    const alpha = j > i ? Math.max(0, Math.min(1, (t - times[i]) / (times[j] - times[i]))) : 0;
    const v = view(), cx = v[0], cy = v[1], half = v[2];
    const w = canvas.width, h = canvas.height, scale = w / (2 * half);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#dfe6d6";
    ctx.fillRect(0, 0, w, h);
    // World coordinates from here on: metres, y up, the view's centre in the middle.
    ctx.setTransform(scale, 0, 0, -scale, w / 2 - cx * scale, h / 2 + cy * scale);
    const px = 1 / scale;
    nodes.forEach(function (n) {
      const nx = n[2] * CM, ny = n[3] * CM, g = geometries[n[4]];
      if (Math.abs(nx - cx) > half + 400 || Math.abs(ny - cy) > half + 400) return;  // off view
      ctx.save();
      ctx.translate(nx, ny);
      drawGeometry(g, px);
      ctx.restore();
    });

    // Vehicles: interpolated towards the next frame while playing, exact on a frame.
    const a = frames[i][5], next = frames[j][5], nextAt = alpha > 0 ? offsets(j) : null;
    let drawn = 0;
    for (let k = 0; k < a.length; k += FIELDS) {
      const id = a[k], size = sizes.get(id) || [5, 2];
      let x = a[k + 1] * CM, y = a[k + 2] * CM, heading = a[k + 3] * MRAD;
      const o = nextAt ? nextAt.get(id) : undefined;
      if (o !== undefined) {
        x += (next[o + 1] * CM - x) * alpha;
        y += (next[o + 2] * CM - y) * alpha;
        let dh = next[o + 3] * MRAD - heading;
        dh = Math.atan2(Math.sin(dh), Math.cos(dh));
        heading += dh * alpha;
      }
      if (Math.abs(x - cx) > half + size[0] || Math.abs(y - cy) > half + size[0]) continue;
      ctx.save();
      ctx.translate(x, y);
      ctx.rotate(heading);
      ctx.fillStyle = accColour(a[k + 4] * CM);
      ctx.fillRect(-size[0] / 2, -size[1] / 2, size[0], size[1]);
      ctx.fillStyle = "rgba(0,0,0,0.45)";  // windscreen: shows the direction of travel
      ctx.fillRect(size[0] / 2 - 0.12 * size[0], -size[1] / 2, 0.12 * size[0], size[1]);
      if (a[k + 5]) {
        ctx.strokeStyle = "#000000";
        ctx.lineWidth = Math.max(0.25, 1.5 * px);
        ctx.strokeRect(-size[0] / 2, -size[1] / 2, size[0], size[1]);
      }
      ctx.restore();
      ++drawn;
    }

    const f = frames[i];
    counter("c-time", t.toFixed(1) + " s");
    counter("c-present", String(a.length / FIELDS));
    counter("c-crossed", String(f[3]));
    counter("c-awt", (f[1] * CS).toFixed(1) + " s");
    counter("c-queue", String(f[2]));
    counter("c-collisions", String(f[4]));
    slider.value = String(i);
    playButton.textContent = playing ? "Pause" : "Play";
    document.body.dataset.time = String(Math.round(t * 100) / 100);
    document.body.dataset.frame = String(i);
    document.body.dataset.drawn = String(drawn);
    document.body.dataset.zoom = zoomSelect.value;
    document.body.dataset.node = nodeSelect.value || "0";
  }

  function tick(ts) {
    if (!playing) return;
    if (lastTs !== null) t += (ts - lastTs) / 1000 * Number(speedSelect.value);
    lastTs = ts;
    if (t >= times[times.length - 1]) {
      t = times[times.length - 1];
      playing = false;
    }
    draw();
    if (playing) requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    if (t >= times[times.length - 1]) t = times[0];
    playing = true;
    lastTs = null;
    requestAnimationFrame(tick);
  }
  function pause() { playing = false; draw(); }
  function seek(time) {
    t = Math.max(times[0], Math.min(times[times.length - 1], time));
    draw();
  }
  // "#t=120": seek to 120 s and pause; "&zoom=box" or "&zoom=100"; "&node=K": intersection K
  function fromHash() {
    const z = /(?:^#|&)zoom=(all|100|box)(?:&|$)/.exec(location.hash);
    if (z) zoomSelect.value = z[1];
    const k = /(?:^#|&)node=([0-9]+)(?:&|$)/.exec(location.hash);
    if (k && Number(k[1]) < nodes.length) nodeSelect.value = k[1];
    if (k && !z) draw();
    const m = /(?:^#|&)t=([0-9]+(?:\.[0-9]*)?)/.exec(location.hash);
    if (!m) { if (z) draw(); return false; }
    playing = false;
    seek(Number(m[1]));
    return true;
  }
  function resize() {
    const top = canvas.getBoundingClientRect().top + window.scrollY;
    const css = Math.max(240, Math.min(window.innerWidth, window.innerHeight - top - 4));
    const dpr = window.devicePixelRatio || 1;
    canvas.style.width = canvas.style.height = css + "px";
    canvas.width = canvas.height = Math.round(css * dpr);
    draw();
  }

  playButton.addEventListener("click", function () { if (playing) pause(); else play(); });
  slider.addEventListener("input", function () { seek(times[Number(slider.value)]); });
  zoomSelect.addEventListener("change", draw);
  nodeSelect.addEventListener("change", function () {
    if (zoomSelect.value === "all") zoomSelect.value = "100";
    draw();
  });
  // A click on a grid zooms to the intersection nearest to it.
  canvas.addEventListener("click", function (e) {
    if (!network) return;
    const v = view(), r = canvas.getBoundingClientRect(), scale = r.width / (2 * v[2]);
    const x = v[0] + (e.clientX - r.left - r.width / 2) / scale;
    const y = v[1] - (e.clientY - r.top - r.height / 2) / scale;
    let best = 0, bestD = Infinity;
    nodes.forEach(function (n, k) {
      const d = Math.hypot(n[2] * CM - x, n[3] * CM - y);
      if (d < bestD) { bestD = d; best = k; }
    });
    nodeSelect.value = String(best);
    if (zoomSelect.value === "all") zoomSelect.value = "100";
    draw();
  });
  window.addEventListener("resize", resize);
  window.addEventListener("hashchange", fromHash);
  document.addEventListener("keydown", function (e) {
    if (e.target !== document.body) return;
    if (e.key === " ") { e.preventDefault(); if (playing) pause(); else play(); }
    const i = frameAt(t);
    if (e.key === "ArrowRight") { pause(); seek(times[Math.min(i + 1, frames.length - 1)]); }
    if (e.key === "ArrowLeft") { pause(); seek(times[Math.max(i - 1, 0)]); }
  });
  resize();
  if (!fromHash()) play();
})();
