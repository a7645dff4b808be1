// Session playback: the analysed skeleton from /api/sessions/{id}/frames drawn from above and in
// the oblique view (/static/skeleton.js), with play/pause, speed and a scrubber, and a cursor on
// the timeline plots (SVG with data-time-axis, see web/plots.py line_chart). Clicking a plot or
// a critical posture (table.critical tr[data-t]) jumps there. Ours, no library.
"use strict";
(function () {
  const root = document.getElementById("playback");
  if (!root) return;
  const $ = (id) => document.getElementById(id);
  const S = window.ErgotrackSkeleton;
  const SVG = "http://www.w3.org/2000/svg";
  const MAX = 5000; // frames per request (the API's limit)
  const top = $("pb-top"), side = $("pb-side"), scrub = $("pb-scrub"), play = $("pb-play");
  let data = null, views = null, i = 0, playing = false, clock = 0, last = null;
  const plots = Array.from(document.querySelectorAll("svg[data-time-axis]")).map((svg) => {
    const line = document.createElementNS(SVG, "line");
    const y0 = Number(svg.dataset.top), y1 = y0 + Number(svg.dataset.height);
    line.setAttribute("class", "cursor"); line.setAttribute("stroke", "#000");
    line.setAttribute("stroke-width", "1.5"); line.setAttribute("y1", y0); line.setAttribute("y2", y1);
    svg.append(line);
    return { svg, line, x0: Number(svg.dataset.x0), x1: Number(svg.dataset.x1),
             left: Number(svg.dataset.left), width: Number(svg.dataset.width),
             recording: svg.dataset.timeAxis === "recording" };
  });

  // The last frame at or before t (seconds from the skeleton's first frame).
  function frameAt(t) {
    const ts = data.t_s;
    let lo = 0, hi = ts.length - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }

  function show(k) {
    i = Math.max(0, Math.min(k, data.t_s.length - 1));
    const t = data.t_s[i], person = [{ joints: data.joints[i], label: t.toFixed(2) + " s" }];
    S.draw(top, views.top, person, data.bones, "top view, 1 m grid");
    S.draw(side, views.side, person, data.bones, "oblique view");
    scrub.value = String(i);
    $("pb-time").textContent = t.toFixed(2) + " s / " + data.duration_s.toFixed(2) + " s, frame " + data.index[i];
    root.dataset.frame = String(data.index[i]);
    root.dataset.time = t.toFixed(3);
    for (const p of plots) {
      const x = (p.recording ? t + data.recording_offset_s : t);
      const px = p.left + ((x - p.x0) / (p.x1 - p.x0)) * p.width;
      p.line.setAttribute("x1", px.toFixed(1)); p.line.setAttribute("x2", px.toFixed(1));
      p.line.setAttribute("visibility", x >= p.x0 && x <= p.x1 ? "visible" : "hidden");
    }
  }

  function seek(t) { clock = t; show(frameAt(t)); }

  function tick(now) {
    if (!playing) return;
    if (last !== null) clock += ((now - last) / 1000) * Number($("pb-speed").value);
    last = now;
    if (clock >= data.duration_s) { clock = data.duration_s; setPlaying(false); }
    show(frameAt(clock));
    if (playing) requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    playing = on; last = null;
    play.textContent = on ? "Pause" : "Play";
    root.dataset.state = on ? "playing" : "paused";
    if (on) {
      if (clock >= data.duration_s) clock = 0;
      requestAnimationFrame(tick);
    }
  }

  // The floor square the person moves in, centred on whole metres.
  function viewsFor(joints) {
    let sx = 0, sz = 0, n = 0, far = 1.5;
    for (const f of joints) { const p = f[0]; if (p) { sx += p[0]; sz += p[2]; n += 1; } }
    const c = n ? [Math.round(sx / n), Math.round(sz / n)] : [0, 0];
    for (const f of joints) for (const p of f) if (p) far = Math.max(far, Math.abs(p[0] - c[0]), Math.abs(p[2] - c[1]));
    const half = Math.min(6, Math.ceil(far + 0.5));
    return { top: S.topView(top, c, half), side: S.obliqueView(side, c, half) };
  }

  async function load() {
    const n = Number(root.dataset.nFrames) || 1;
    const step = Math.max(1, Math.ceil(n / MAX));
    const r = await fetch(root.dataset.frames + "?step=" + step, { headers: { accept: "application/json" } });
    const body = await r.json();
    if (!r.ok) { $("pb-status").textContent = body.error || ("error " + r.status); return; }
    data = body; views = viewsFor(data.joints);
    scrub.max = String(data.t_s.length - 1); scrub.disabled = false; play.disabled = false;
    $("pb-status").textContent = data.skeleton + "; " + data.frame + "; " + data.t_s.length +
      " frames" + (data.step > 1 ? " (one in " + data.step + ")" : "") + ".";
    root.dataset.state = "paused";
    show(0);
  }

  play.addEventListener("click", () => { if (data) setPlaying(!playing); });
  scrub.addEventListener("input", () => { if (data) { show(Number(scrub.value)); clock = data.t_s[i]; } });
  for (const p of plots) {
    p.svg.addEventListener("click", (e) => {
      if (!data) return;
      const box = p.svg.getBoundingClientRect();
      const px = (e.clientX - box.left) * (p.svg.viewBox.baseVal.width / box.width);
      const x = p.x0 + ((px - p.left) / p.width) * (p.x1 - p.x0);
      seek(Math.max(0, (p.recording ? x - data.recording_offset_s : x)));
    });
  }
  for (const row of document.querySelectorAll("table.critical tr[data-t]")) {
    row.classList.add("seekable");
    row.title = "play back from the key frame";
    row.addEventListener("click", () => {
      if (!data) return;
      setPlaying(false); seek(Number(row.dataset.t));
      root.scrollIntoView({ block: "nearest" });
    });
  }
  load().catch((err) => { $("pb-status").textContent = "Playback not available: " + err; });
})();
