// Skeleton drawing shared by the live view (/static/live.js) and session playback
// (/static/playback.js): bones on a canvas from above (x/z) and in a fixed oblique projection,
// over a 1 m floor grid. Positions are metres with y up (world frame). Ours, no library.
"use strict";
window.ErgotrackSkeleton = (function () {
  const COLORS = ["#1d3557", "#e63946", "#2a9d8f", "#f4a261", "#6a4c93", "#8d6e63"];

  // A view: a projection (toXY: [x, y, z] metres -> [px, py]) of the square of
  // 2 * half metres around centre = [x, z] on the floor.
  function topView(canvas, centre, half) {
    const [cx, cz] = centre;
    const sx = canvas.width / 2 - 10, sy = canvas.height / 2 - 10;
    return { centre, half, toXY: (j) => [canvas.width / 2 + ((j[0] - cx) / half) * sx,
                                          canvas.height / 2 + ((j[2] - cz) / half) * sy] };
  }

  function obliqueView(canvas, centre, half) {
    const [cx, cz] = centre;
    const K = canvas.width / 9; // pixels per metre
    return { centre, half, toXY: (j) => [canvas.width / 2 + K * ((j[0] - cx) - 0.45 * (j[2] - cz)),
                                          canvas.height * 0.8 - K * (j[1] - 0.3 * (j[2] - cz))] };
  }

  function grid(ctx, view) {
    const [cx, cz] = view.centre, half = view.half, toXY = view.toXY;
    ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1;
    for (let v = -half; v <= half + 1e-9; v += 1) {
      let a = toXY([cx + v, 0, cz - half]), b = toXY([cx + v, 0, cz + half]);
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      a = toXY([cx - half, 0, cz + v]); b = toXY([cx + half, 0, cz + v]);
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
    }
  }

  // persons: [{joints: 25 x ([x, y, z] | null), label}]; bones: [[parent, child], ...].
  function draw(canvas, view, persons, bones, caption) {
    const ctx = canvas.getContext("2d");
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    grid(ctx, view);
    ctx.fillStyle = "#666"; ctx.font = "11px sans-serif"; ctx.fillText(caption, 6, 14);
    persons.forEach((p, i) => {
      const color = COLORS[i % COLORS.length];
      ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = 2;
      for (const [a, b] of bones) {
        const pa = p.joints[a], pb = p.joints[b];
        if (!pa || !pb) continue;
        const u = view.toXY(pa), v = view.toXY(pb);
        ctx.beginPath(); ctx.moveTo(u[0], u[1]); ctx.lineTo(v[0], v[1]); ctx.stroke();
      }
      const head = p.joints[3] || p.joints[0];
      if (head && p.label) {
        const q = view.toXY(head);
        ctx.fillText(p.label, q[0] + 6, q[1] - 6);
      }
    });
  }

  return { COLORS, topView, obliqueView, grid, draw };
})();
