// Session playback: the analysed skeleton from /api/sessions/{id}/frames drawn from above and in
// the oblique view (/static/skeleton.js), with play/pause, speed and a scrubber, and a cursor on
// the timeline plots (SVG with data-time-axis, see web/plots.py line_chart). Clicking a plot or
// a critical posture (table.critical tr[data-t]) jumps there. A session longer than one request
// (data-max-frames) plays at its full rate from windows fetched around the cursor. Ours, no library.
"use strict";
(function () {
  const root = document.getElementById("playback");
  if (!root) return;
  const W = (() => { try { return JSON.parse(document.getElementById("ui-words").textContent); } catch (e) { return {}; } })();
  const say = (s, ...a) => (W[s] || s).replace(/\{(\d)\}/g, (m, i) => String(a[Number(i)]));
  const $ = (id) => document.getElementById(id);
  const S = window.ErgotrackSkeleton;
  const SVG = "http://www.w3.org/2000/svg";
  const MAX = 5000; // frames per request (the API's limit; the page says it in data-max-frames)
  const top = $("pb-top"), side = $("pb-side"), scrub = $("pb-scrub"), play = $("pb-play");
  let views = null, playing = false, clock = 0, last = null;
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

  // Frames come in two kinds of answer. The overview: the whole session, every step-th frame
  // (step = ceil(frames / MAX)), all frames when the session has at most MAX. For a longer
  // one, windows of windowS seconds at the recording's full rate around the cursor: the
  // window under the cursor and, while playing past its middle, the next one are fetched;
  // the overview fills in only until a window arrives (after a jump).
  let overview = null, windowS = Infinity, shownT = 0;
  const windows = new Map(); // window number -> answer, or null while it is being fetched

  // The last frame of answer d at or before t (seconds from the skeleton's first frame).
  function frameAt(d, t) {
    const ts = d.t_s;
    let lo = 0, hi = ts.length - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (ts[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }

  async function fetchFrames(query) {
    const r = await fetch(root.dataset.frames + "?" + query, { headers: { accept: "application/json" } });
    const body = await r.json();
    if (!r.ok) throw new Error(body.error || say("error {0}", r.status));
    return body;
  }

  // Fetch window k unless it is there, coming, or past the end; keep the three around the cursor.
  function want(k) {
    const start = k * windowS;
    if (windows.has(k) || start >= overview.duration_s) return;
    windows.set(k, null);
    const stop = Math.min((k + 1) * windowS, overview.duration_s);
    fetchFrames("start_s=" + start.toFixed(3) + "&stop_s=" + stop.toFixed(3))
      .then((d) => {
        windows.set(k, d);
        const now = Math.floor(shownT / windowS);
        for (const [j, w] of windows) if (w && Math.abs(j - now) > 1) windows.delete(j);
        if (k === now && !playing) show(shownT); // replace the overview's frame
      })
      .catch((err) => { windows.delete(k); $("pb-status").dataset.windowError = String(err); });
  }

  // The answer holding time t at the best rate there is now.
  function answerAt(t) {
    if (overview.step === 1) return overview;
    const k = Math.floor(t / windowS);
    want(k);
    if (playing && t - k * windowS > windowS / 2) want(k + 1); // prefetch while playing
    const w = windows.get(k);
    return w && w.t_s.length ? w : overview;
  }

  function show(t) {
    shownT = Math.max(0, Math.min(t, overview.duration_s));
    const d = answerAt(shownT), j = frameAt(d, shownT), ft = d.t_s[j];
    const person = [{ joints: d.joints[j], label: ft.toFixed(2) + " s" }];
    S.draw(top, views.top, person, d.bones, say("top view, 1 m grid"));
    S.draw(side, views.side, person, d.bones, say("oblique view"));
    scrub.value = String(shownT);
    $("pb-time").textContent = say("{0} s / {1} s, frame {2}", ft.toFixed(2), overview.duration_s.toFixed(2), d.index[j]);
    root.dataset.frame = String(d.index[j]);
    root.dataset.time = ft.toFixed(3);
    root.dataset.rate = d.step === 1 ? "full" : "overview";
    for (const p of plots) {
      const x = (p.recording ? ft + overview.recording_offset_s : ft);
      const px = p.left + ((x - p.x0) / (p.x1 - p.x0)) * p.width;
      p.line.setAttribute("x1", px.toFixed(1)); p.line.setAttribute("x2", px.toFixed(1));
      p.line.setAttribute("visibility", x >= p.x0 && x <= p.x1 ? "visible" : "hidden");
    }
  }

  function seek(t) { clock = t; show(t); }

  function tick(now) {
    if (!playing) return;
    if (last !== null) clock += ((now - last) / 1000) * Number($("pb-speed").value);
    last = now;
    if (clock >= overview.duration_s) { clock = overview.duration_s; setPlaying(false); }
    show(clock);
    if (playing) requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    playing = on; last = null;
    play.textContent = on ? (play.dataset.pause || "Pause") : (play.dataset.play || "Play");
    root.dataset.state = on ? "playing" : "paused";
    if (on) {
      if (clock >= overview.duration_s) clock = 0;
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
    const n = Number(root.dataset.nFrames) || 1, max = Number(root.dataset.maxFrames) || MAX;
    overview = await fetchFrames("step=" + Math.max(1, Math.ceil(n / max)));
    views = viewsFor(overview.joints);
    let how = say("{0} frames", overview.n_frames);
    if (overview.step > 1) {
      // Windows of at most 80 % of a request at the recording's mean rate (bursts stay below it).
      const rate = (overview.n_frames - 1) / Math.max(overview.duration_s, 1e-3);
      windowS = Math.max(1, Math.floor((0.8 * max) / rate));
      how += say(", played at their full rate in windows of {0} s", windowS);
    }
    scrub.max = String(overview.duration_s); scrub.disabled = false; play.disabled = false;
    $("pb-status").textContent = overview.skeleton + "; " + overview.frame + "; " + how + ".";
    root.dataset.state = "paused";
    show(0);
  }

  play.addEventListener("click", () => { if (overview) setPlaying(!playing); });
  scrub.addEventListener("input", () => { if (overview) seek(Number(scrub.value)); });
  for (const p of plots) {
    p.svg.addEventListener("click", (e) => {
      if (!overview) return;
      const box = p.svg.getBoundingClientRect();
      const px = (e.clientX - box.left) * (p.svg.viewBox.baseVal.width / box.width);
      const x = p.x0 + ((px - p.left) / p.width) * (p.x1 - p.x0);
      seek(Math.max(0, (p.recording ? x - overview.recording_offset_s : x)));
    });
  }
  for (const row of document.querySelectorAll("table.critical tr[data-t]")) {
    row.classList.add("seekable");
    row.title = say("play back from the key frame");
    row.addEventListener("click", () => {
      if (!overview) return;
      setPlaying(false); seek(Number(row.dataset.t));
      root.scrollIntoView({ block: "nearest" });
    });
  }
  // Task windows and lifts from the playback: "from/to playback" puts the cursor's time in
  // the row (a task's start or end, a lift's origin or destination).
  for (const button of document.querySelectorAll("button[data-mark-from]")) {
    button.addEventListener("click", () => {
      const row = button.closest("tr");
      const which = button.dataset.markFrom + "_s";
      const input = row.querySelector("input[name$='-" + which + "']");
      input.value = Number(root.dataset.time || 0).toFixed(2);
    });
  }
  load().catch((err) => { $("pb-status").textContent = say("Playback not available: {0}", err); });
})();
