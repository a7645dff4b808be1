// The registration wizard's live progress: polls /api/rig/registration and /api/rig/status.
// Ours, no library; the page works without it (reload shows the same state).
"use strict";
(function () {
  const PAIR_SAMPLES_NEEDED = 90; // tracking.services.fusion_service.PAIR_SAMPLES_NEEDED
  const wizard = document.getElementById("wizard");
  const W = (() => { try { return JSON.parse(document.getElementById("ui-words").textContent); } catch (e) { return {}; } })();
  const say = (s, ...a) => (W[s] || s).replace(/\{(\d)\}/g, (m, i) => String(a[Number(i)]));
  if (!wizard) return;
  const $ = (id) => document.getElementById(id);
  const text = (tag, value) => { const e = document.createElement(tag); e.textContent = value; return e; };

  function row(label, samples, share) {
    const tr = document.createElement("tr");
    tr.append(text("td", label), text("td", String(samples)));
    const td = document.createElement("td");
    const bar = document.createElement("progress");
    bar.max = 1; bar.value = Math.min(1, share);
    td.append(bar, text("span", " " + Math.round(100 * Math.min(1, share)) + " %"));
    tr.append(td);
    return tr;
  }

  function show(reg) {
    wizard.dataset.state = reg.state;
    $("wizard-state").replaceChildren(text("span", say("State:") + " "), text("strong", reg.state_text || say(reg.state)),
      text("span", reg.failure ? ": " + (reg.failure_text || reg.failure) : ""));
    const p = reg.progress;
    if (p) {
      $("wizard-progress").value = p.seconds ? p.elapsed_s / p.seconds : 0;
      const table = $("coverage");
      table.replaceChildren(table.rows[0]);
      for (const [sid, n] of Object.entries(p.samples)) table.append(row(sid, n, n / PAIR_SAMPLES_NEEDED));
      for (const pair of p.pairs) {
        table.append(row(pair.sensors.join(" – "), pair.samples, pair.samples / PAIR_SAMPLES_NEEDED));
      }
      $("hints").replaceChildren(...(p.hint_texts || p.hints).map((h) => text("li", h)));
    }
    const done = reg.state === "done" && reg.result;
    $("result").hidden = !done;
    if (done && !$("result-view").getAttribute("src")) {
      $("result-view").src = "/api/rig/registration/top-view.svg?t=" + Date.now();
    }
    return reg.state === "capturing" || reg.state === "registering";
  }

  async function poll() {
    let again = true;
    try {
      const r = await fetch("/api/rig/registration", { headers: { accept: "application/json" } });
      if (r.ok) again = show(await r.json()) || wizard.dataset.state === "idle";
    } catch (e) { /* the service may be restarting: try again */ }
    setTimeout(poll, again ? 1000 : 5000);
  }
  poll();
})();
