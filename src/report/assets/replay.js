"use strict";
(function () {
  const D = JSON.parse(document.getElementById("replay-data").textContent);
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
  const zoomSelect = document.getElementById("zoom");
  slider.max = String(frames.length - 1);
  document.getElementById("info").textContent = "controller " + D.controller + ", demand " +
      D.demand + ", layout " + D.layout + ", seed " + D.seed + ", " + frames.length +
      " decision steps; open with #t=SECONDS to start paused at a time";
  document.title = "sacrwb replay: " + D.controller + ", " + D.demand + ", seed " + D.seed;

  let extentAll = 0;
  G.approach_lanes.concat(G.exit_lanes).forEach(function (s) {
    s.forEach(function (c) { extentAll = Math.max(extentAll, Math.abs(c * CM)); });
  });
  extentAll += G.lane_width * CM;
  function extent() {
    const z = zoomSelect.value;
    if (z === "box") return G.box_half * CM + G.control * CM + 10;
    if (z === "100") return 100;
    return extentAll;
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

  function draw() {
    const i = frameAt(t), j = Math.min(i + 1, frames.length - 1);
    const alpha = j > i ? Math.max(0, Math.min(1, (t - times[i]) / (times[j] - times[i]))) : 0;
    const w = canvas.width, h = canvas.height, half = extent(), scale = w / (2 * half);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#dfe6d6";
    ctx.fillRect(0, 0, w, h);
    // World coordinates from here on: metres, y up.
    ctx.setTransform(scale, 0, 0, -scale, w / 2, h / 2);
    const lane = G.lane_width * CM, px = 1 / scale;
    ctx.lineCap = "butt";
    ctx.strokeStyle = "#4a4a4a";
    G.approach_lanes.concat(G.exit_lanes).forEach(function (s) { strip(s, lane); });
    ctx.fillStyle = "#4a4a4a";
    const b = G.box_half * CM;
    ctx.fillRect(-b, -b, 2 * b, 2 * b);
    ctx.strokeStyle = "rgba(255,190,0,0.45)";
    G.control_zones.forEach(function (s) { strip(s, lane); });
    ctx.strokeStyle = "rgba(255,255,255,0.35)";  // lane edges
    G.approach_lanes.concat(G.exit_lanes).forEach(function (s) {
      const dx = s[2] - s[0], dy = s[3] - s[1], n = Math.hypot(dx, dy) || 1;
      const ox = -dy / n * G.lane_width / 2, oy = dx / n * G.lane_width / 2;
      [1, -1].forEach(function (side) {
        strip([s[0] + side * ox, s[1] + side * oy, s[2] + side * ox, s[3] + side * oy], px);
      });
    });
    ctx.strokeStyle = "#ffffff";
    G.stop_lines.forEach(function (s) { strip(s, Math.max(0.4, 2 * px)); });
    ctx.strokeStyle = "rgba(255,255,255,0.3)";
    ctx.lineWidth = px;
    ctx.setLineDash([1, 1]);
    G.paths.forEach(function (p) {
      ctx.beginPath();
      for (let k = 0; k + 1 < p.length; k += 2) {
        if (k === 0) ctx.moveTo(p[0] * CM, p[1] * CM); else ctx.lineTo(p[k] * CM, p[k + 1] * CM);
      }
      ctx.stroke();
    });
    ctx.setLineDash([]);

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
      if (Math.abs(x) > half + size[0] || Math.abs(y) > half + size[0]) continue;  // off view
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
  function fromHash() {  // "#t=120": seek to 120 s and pause; "&zoom=box" or "&zoom=100"
    const z = /(?:^#|&)zoom=(all|100|box)(?:&|$)/.exec(location.hash);
    if (z) zoomSelect.value = z[1];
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
