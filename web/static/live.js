// The live view: fused skeletons from /api/live/stream (server-sent events) drawn from above
// (x/z, the 6 x 6 m area around the world origin) and in a fixed oblique projection, with each
// person's live RULA and REBA (drawing: /static/skeleton.js); start/stop of a recording and
// task marks over /api/live/recording. The scores use the task data of the station chosen in
// #rec-station (the stream's ?station_id=; the recording's station while one runs), listed with
// their provenance in #live-inputs. Ours, no library.
"use strict";
(function () {
  const root = document.getElementById("live");
  const W = (() => { try { return JSON.parse(document.getElementById("ui-words").textContent); } catch (e) { return {}; } })();
  const say = (s, ...a) => (W[s] || s).replace(/\{(\d)\}/g, (m, i) => String(a[Number(i)]));
  if (!root) return;
  const $ = (id) => document.getElementById(id);
  const bones = JSON.parse(root.dataset.bones);
  const csrf = root.dataset.csrf;
  const S = window.ErgotrackSkeleton; // /static/skeleton.js
  const text = (tag, value) => { const e = document.createElement(tag); e.textContent = value; return e; };
  let count = 0;

  const top = $("top-view"), oblique = $("skeleton-view");
  const topView = S.topView(top, [0, 0], 3.0); // the 6 x 6 m area around the world origin
  const obliqueView = S.obliqueView(oblique, [0, 0], 3.0);
  const labelled = (persons) => persons.map((p) => ({ joints: p.joints,
    label: p.id.slice(-4) + "  RULA " + (p.rula.score ?? "–") + "  REBA " + (p.reba.score ?? "–") }));

  function scores(persons) {
    const table = $("live-scores");
    table.replaceChildren(table.rows[0]);
    for (const p of persons) {
      const tr = document.createElement("tr");
      tr.dataset.person = p.id;
      tr.append(text("td", p.id), text("td", p.rula.score ?? "–"), text("td", p.rula.level ?? "–"),
        text("td", p.reba.score ?? "–"), text("td", p.reba.level ?? "–"));
      table.append(tr);
    }
  }

  function showRecording(r) {
    const section = $("recorder");
    section.dataset.state = r.state;
    if (r.state !== "recording") { $("rec-state").textContent = say("Not recording."); return; }
    $("rec-state").textContent = say("Recording: {0} s, {1} frames ({2} with a person)",
      r.elapsed_s.toFixed(1), r.frames, r.frames_with_person) +
      (r.open_task ? say(", task open: {0}", r.open_task) : "") + (r.problem ? " — " + r.problem : "");
    $("rec-marks").replaceChildren(...r.marks.map((m) =>
      text("li", m.name + ": " + m.start_s.toFixed(1) + "–" + m.end_s.toFixed(1) + " s")));
  }

  // Which task data the scores use: the recording's station, else the one selected.
  function showInputs(inp) {
    const row = (what, v) => { const tr = document.createElement("tr");
      tr.dataset.provenance = v.provenance;
      tr.append(text("th", what), text("td", String(v.value)), text("td", say(v.provenance)), text("td", v.note));
      return tr; };
    const where = inp.station ? say(inp.source === "recording" ? "Station {0} (the recording's)" :
      "Station {0} (selected)", inp.station.name) + (inp.task ? say(", task {0}", inp.task) : "") : say("No station");
    $("live-inputs-station").textContent = where + ". " + say("Not in the station's data, so defaults: {0}.", inp.defaults);
    const table = $("live-inputs");
    table.replaceChildren(table.rows[0], row(say("Load scored (kg)"), inp.load_kg), row(say("Force (N)"), inp.force_n));
  }

  let source = null;
  function connect() {
    if (source) source.close();
    const station = $("rec-station").value;
    source = new EventSource("/api/live/stream" + (station ? "?station_id=" + encodeURIComponent(station) : ""));
    source.onmessage = onFrame;
    source.addEventListener("problem", onProblem);
    source.onerror = () => { $("live-status").textContent = say("Connection lost, retrying…"); };
  }
  $("rec-station").addEventListener("change", connect);

  function onFrame(e) {
    const data = JSON.parse(e.data);
    count += 1;
    $("live-count").textContent = String(count);
    $("live-persons").textContent = String(data.persons.length);
    $("live-status").textContent = say("Live, frame {0}.", data.frame);
    $("live-alert").hidden = true;
    const persons = labelled(data.persons);
    S.draw(top, topView, persons, bones, say("top view, 1 m grid"));
    S.draw(oblique, obliqueView, persons, bones, say("oblique view"));
    scores(data.persons);
    if (data.inputs) showInputs(data.inputs);
    showRecording(data.recording);
  }
  function onProblem(e) {
    const alert = $("live-alert");
    alert.textContent = JSON.parse(e.data).problem; alert.hidden = false;
    $("live-status").textContent = say("Fusion service not available.");
  }
  connect();

  async function call(path, body) {
    const r = await fetch(path, { method: "POST", headers: { "content-type": "application/json", "x-csrf-token": csrf },
      body: JSON.stringify(body || {}) });
    const data = await r.json();
    if (!r.ok) { $("rec-result").textContent = data.error || say("error {0}", r.status); return null; }
    $("rec-result").textContent = "";
    return data;
  }
  $("rec-start-button").addEventListener("click", async () => {
    const r = await call("/api/live/recording/start",
      { station_id: Number($("rec-station").value), worker_id: Number($("rec-worker").value) });
    if (r) showRecording(r);
  });
  $("mark-start").addEventListener("click", async () => {
    const r = await call("/api/live/recording/marks", { name: $("rec-task").value });
    if (r) showRecording(r);
  });
  $("mark-end").addEventListener("click", async () => {
    const r = await call("/api/live/recording/marks/end");
    if (r) showRecording(r);
  });
  $("rec-stop-button").addEventListener("click", async () => {
    $("rec-result").textContent = say("Storing and analysing…");
    const r = await call("/api/live/recording/stop");
    if (!r) return;
    showRecording({ state: "idle" });
    const a = text("a", say("Session {0}", r.id)); a.href = "/sessions/" + r.id;
    $("rec-result").replaceChildren(text("span", say("Stored as ")), a, text("span", "."));
  });
})();
