"""Two sessions side by side, from their stored analyses (no new analysis runs).

Per posture method the share of time at each action level (over the analysed task windows,
weighted by their length), the worst sustained posture (the sheet's value: the peak within the
worst level held long enough), EAWS points, the NIOSH lifting index and the reach checks; each
with ``b - a`` and whether that is better or worse (lower scores and points are better; more
targets reached and a smaller closest distance are better).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from html import escape
from typing import Any

from sqlmodel import Session

from web import crud
from web.analysis.service import get_analysis
from web.assessments.sheet import analysis_fields
from web.errors import Conflict, Invalid
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.notes import field_note
from web.i18n.numbers import written
from web.method_names import value_words
from web.plots import FONT
from web.sessions.models import RecordingSession
from web.stations.models import Station
from web.workers.models import Worker

#: Posture methods compared by their action-level shares: name and label.
METHODS: tuple[tuple[str, str], ...] = (
    ("rula", "RULA"),
    ("reba", "REBA"),
    ("owas", "OWAS"),
    ("iso11226", "ISO 11226"),
    ("en1005_4", "EN 1005-4"),
)
#: Single values compared: sheet field, label, whether a higher value is better.
VALUES: tuple[tuple[str, str, bool], ...] = (
    ("rula.score", N_("RULA worst sustained score"), False),
    ("reba.score", N_("REBA worst sustained score"), False),
    ("owas.class", N_("OWAS worst sustained category"), False),
    ("eaws.posture_points", N_("EAWS posture points"), False),
    ("eaws.force_points", N_("EAWS action force points"), False),
    ("eaws.load_points", N_("EAWS load handling points"), False),
    ("eaws.total_points", N_("EAWS total points"), False),
    ("niosh.lifting_index", N_("NIOSH lifting index"), False),
    ("niosh.rwl_kg", N_("NIOSH recommended weight limit (kg)"), True),
)
#: The scale each compared value's bars are drawn on: a method's own score range (RULA 1–7,
#: REBA 1–15, OWAS 1–4), one scale for all EAWS points (at least to the red zone at 50), the
#: lifting index at least to 3 (high risk), the RWL to the load constant 23 kg. Bars of one
#: scale compare across rows; none is stretched to its own row's larger value.
BAR_SCALES: dict[str, tuple[str, float]] = {
    "rula.score": ("rula", 7.0),
    "reba.score": ("reba", 15.0),
    "owas.class": ("owas", 4.0),
    "eaws.posture_points": ("eaws", 50.0),
    "eaws.force_points": ("eaws", 50.0),
    "eaws.load_points": ("eaws", 50.0),
    "eaws.total_points": ("eaws", 50.0),
    "niosh.lifting_index": ("li", 3.0),
    "niosh.rwl_kg": ("rwl", 23.0),
}
#: Colours of action levels from harmless to urgent.
LEVEL_COLOURS = ("#2b8a3e", "#94d82d", "#fab005", "#e8590c", "#c92a2a")
#: Each method's lowest and highest action level (for the colours).
LEVEL_RANGE = {
    "rula": (1, 4),
    "reba": (0, 4),
    "owas": (1, 4),
    "iso11226": (0, 2),
    "en1005_4": (0, 2),
}


@dataclass(frozen=True)
class Side:
    row: RecordingSession
    station: Station
    worker: Worker
    result: dict[str, Any]


def _side(session: Session, session_id: int, which: str) -> Side:
    row = crud.get_or_404(session, RecordingSession, session_id, "session")
    a = get_analysis(session, session_id)
    if a is None or a.status != "done":
        message = (
            _("session %(id)s (%(which)s) has no finished analysis: %(why)s; analyse it first")
            if a is not None and a.error
            else _("session %(id)s (%(which)s) has no finished analysis; analyse it first")
        ) % {"id": session_id, "which": which.upper(), "why": a.error if a is not None else ""}
        raise Conflict(message, errors=[{"loc": which, "msg": _("not analysed")}])
    station = crud.get_or_404(session, Station, row.station_id)
    worker = crud.get_or_404(session, Worker, row.worker_id)
    return Side(row, station, worker, a.result)


def shares(result: dict[str, Any], method: str) -> dict[str, float]:
    """``{level label: share}`` over every summarised task window, weighted by its length."""
    total: dict[str, float] = {}
    weight = 0.0
    for s in result.get("summaries", []):
        m = s["methods"].get(method)
        if not m:
            continue
        d = float(s.get("duration_s") or 0.0)
        weight += d
        for label, share in m["share_by_level"].items():
            total[label] = total.get(label, 0.0) + d * float(share)
    if weight <= 0:
        return {}
    ordered = sorted(total, key=lambda k: float(k.split(":")[0]))
    return {k: round(total[k] / weight, 4) for k in ordered}


def _judge(a: float | None, b: float | None, higher_better: bool) -> tuple[float | None, str]:
    if a is None or b is None:
        return None, ""
    diff = round(b - a, 3)
    if abs(diff) < 1e-9:
        return 0.0, "same"
    return diff, "better" if (diff > 0) == higher_better else "worse"


def _number(field: dict[str, Any]) -> float | None:
    v = field.get("value")
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def _level_rank(label: str) -> float:
    return float(label.split(":")[0])


def _at_or_worse(shares_: dict[str, float], level: str) -> float:
    """The share of time at ``level`` or a higher (worse) one."""
    rank = _level_rank(level)
    return round(sum(v for k, v in shares_.items() if _level_rank(k) >= rank), 4)


def warnings(a: Side, b: Side) -> list[str]:
    """What makes A and B no before/after pair: another station, other tasks."""
    out = []
    if a.row.station_id != b.row.station_id:
        out.append(
            _(
                "A and B are recordings of different stations (%(a)s and %(b)s): a "
                "before/after comparison needs the same station"
            )
            % {"a": a.station.name, "b": b.station.name}
        )
    ta = {t["name"] for t in a.result.get("tasks") or []}
    tb = {t["name"] for t in b.result.get("tasks") or []}
    if ta != tb:
        out.append(
            _("A and B cover different tasks (%(a)s and %(b)s): the shares are over different work")
            % {"a": ", ".join(sorted(ta)) or _("none"), "b": ", ".join(sorted(tb)) or _("none")}
        )
    return out


def _reach(result: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {str(r["target"]): r for r in result.get("reach") or []}


def compare(session: Session, a_id: int, b_id: int) -> dict[str, Any]:
    """Everything the comparison page, its PDF and the API show."""
    if a_id == b_id:
        raise Invalid(
            _("choose two different sessions"), errors=[{"loc": "b", "msg": _("same as A")}]
        )
    a, b = _side(session, a_id, "a"), _side(session, b_id, "b")
    fa, fb = analysis_fields(a.result), analysis_fields(b.result)
    methods: list[dict[str, Any]] = []
    for name, label in METHODS:
        sa, sb = shares(a.result, name), shares(b.result, name)
        if not sa and not sb:
            continue
        levels = sorted(set(sa) | set(sb), key=_level_rank)
        rows: list[dict[str, Any]] = []
        for level in levels:
            # Judged by the direction of change: the share of time at this level *or worse*.
            # Time that came down from level 4 to level 2 adds to level 2 but lowers the share
            # at 2 or worse not at all and at 3 or 4 or worse: better, never "worse at 2".
            at_a, at_b = _at_or_worse(sa, level), _at_or_worse(sb, level)
            diff, verdict = _judge(at_a, at_b, False)
            rows.append(
                {
                    "level": level,
                    "a": sa.get(level, 0.0),
                    "b": sb.get(level, 0.0),
                    "a_at_or_worse": at_a,
                    "b_at_or_worse": at_b,
                    "diff": diff,
                    "verdict": verdict if _level_rank(level) >= 2 or verdict == "same" else "",
                }
            )
        methods.append(
            {
                "method": name,
                "label": label,
                "levels": rows,
                "svg": share_bars(label, levels, sa, sb, LEVEL_RANGE[name]),
            }
        )
    values: list[dict[str, Any]] = []
    for key, label, higher_better in VALUES:
        va, vb = _number(fa.get(key, {})), _number(fb.get(key, {}))
        diff, verdict = _judge(va, vb, higher_better)
        values.append(
            {
                "key": key,
                "label": label,
                "a": fa.get(key, {}).get("value"),
                "b": fb.get(key, {}).get("value"),
                "a_note": field_note(fa.get(key, {})),
                "b_note": field_note(fb.get(key, {})),
                "diff": diff,
                "verdict": verdict,
            }
        )
    ra, rb = _reach(a.result), _reach(b.result)
    reach: list[dict[str, Any]] = []
    for target in sorted(set(ra) | set(rb)):
        x, y = ra.get(target), rb.get(target)
        ca = None if x is None else round(float(x["closest_m"]) * 1000)
        cb = None if y is None else round(float(y["closest_m"]) * 1000)
        diff, verdict = _judge(ca, cb, False)
        if x is not None and y is not None and x["reached"] != y["reached"]:
            verdict = "better" if y["reached"] else "worse"
        reach.append(
            {
                "target": target,
                "a_reached": None if x is None else bool(x["reached"]),
                "b_reached": None if y is None else bool(y["reached"]),
                "a_closest_mm": ca,
                "b_closest_mm": cb,
                "diff": diff,
                "verdict": verdict,
            }
        )
    counts = [v["verdict"] for v in values + reach] + [
        r["verdict"] for m in methods for r in m["levels"]
    ]
    return {
        "warnings": warnings(a, b),
        "a": _describe(a, fa),
        "b": _describe(b, fb),
        "methods": methods,
        "values": values,
        "reach": reach,
        "reach_result": {"a": fa["reach.result"]["value"], "b": fb["reach.result"]["value"]},
        "better": counts.count("better"),
        "worse": counts.count("worse"),
        "svg": value_bars([v for v in values if v["a"] is not None or v["b"] is not None]),
    }


def _describe(s: Side, fields: dict[str, dict[str, Any]]) -> dict[str, Any]:
    r = s.row
    return {
        "session_id": r.id,
        "station": f"{s.station.plant} / {s.station.line} / {s.station.name}",
        "station_id": r.station_id,
        "worker": s.worker.code,
        "worker_id": r.worker_id,
        "source": r.source,
        "file": r.original_filename,
        "duration_s": round(r.duration_s, 2),
        "created_at": r.created_at.isoformat(),
        "tasks": [t["name"] for t in s.result.get("tasks", [])],
        "eaws_colour": (s.result.get("eaws") or {}).get("colour"),
    }


def _colour(level: str, span: tuple[int, int]) -> str:
    lo, hi = span
    x = (_level_rank(level) - lo) / max(hi - lo, 1)
    return LEVEL_COLOURS[min(max(round(x * (len(LEVEL_COLOURS) - 1)), 0), len(LEVEL_COLOURS) - 1)]


def share_bars(
    title: str,
    levels: Sequence[str],
    a: dict[str, float],
    b: dict[str, float],
    level_range: tuple[int, int] = (0, 4),
) -> str:
    """SVG: the share of time per action level, session A above session B (stacked bars)."""
    width, left, bar, gap, top = 560, 40, 18, 6, 20
    legend = 16 * len(levels)
    what = _("share of time per action level")
    words = {level: value_words(level) for level in levels}
    height = top + 2 * (bar + gap) + 8 + legend
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="plot compare-bars" width="{width}" '
        f'height="{height}" viewBox="0 0 {width} {height}" role="img" {FONT} '
        f'aria-label="{escape(title)}: {escape(what)}, A, B">',
        f'<text x="0" y="13" class="plot-title" font-weight="bold">{escape(title)}: '
        f"{escape(what)}</text>",
    ]
    span = width - left - 10
    for i, (name, shares_) in enumerate((("A", a), ("B", b))):
        y = top + i * (bar + gap)
        parts.append(f'<text x="0" y="{y + 13}">{name}</text>')
        x = float(left)
        for level in levels:
            w = span * shares_.get(level, 0.0)
            if w > 0:
                parts.append(
                    f'<rect x="{x:.1f}" y="{y}" width="{w:.1f}" height="{bar}" '
                    f'fill="{_colour(level, level_range)}"><title>{name} {escape(words[level])}: '
                    f"{100 * shares_.get(level, 0.0):.0f} %</title></rect>"
                )
                if w > 28:
                    parts.append(
                        f'<text x="{x + 3:.1f}" y="{y + 13}" fill="#fff">'
                        f"{100 * shares_.get(level, 0.0):.0f}%</text>"
                    )
            x += w
    y = top + 2 * (bar + gap) + 4
    for rank, level in enumerate(levels):
        parts.append(
            f'<rect x="{left}" y="{y + 16 * rank}" width="10" height="10" '
            f'fill="{_colour(level, level_range)}"/>'
            f'<text x="{left + 14}" y="{y + 16 * rank + 9}">{escape(words[level][:80])}</text>'
        )
    parts.append("</svg>")
    return "".join(parts)


def bar_scales(values: Sequence[dict[str, Any]]) -> dict[str, float]:
    """Each value's scale end (:data:`BAR_SCALES`): the fixed end, or the largest value of its
    group where one goes beyond it (all EAWS points share one scale)."""
    top: dict[str, float] = {}
    for v in values:
        group, end = BAR_SCALES.get(v["key"], (v["key"], 0.0))
        for x in (v["a"], v["b"]):
            if isinstance(x, int | float) and not isinstance(x, bool):
                end = max(end, abs(float(x)))
        top[group] = max(top.get(group, 0.0), end)
    return {v["key"]: max(top[BAR_SCALES.get(v["key"], (v["key"], 0.0))[0]], 1e-9) for v in values}


def value_bars(values: Sequence[dict[str, Any]]) -> str:
    """SVG: each compared value as two bars (A grey, B coloured better/worse) on its method's
    own scale (:func:`bar_scales`), whose end is written at the right."""
    width, left, bar, row_h, top = 560, 230, 10, 30, 20
    height = top + row_h * len(values) + 6
    title = _("Scores and points (A grey, B: green better, red worse), each on its own scale")
    label = _("Scores and points, A and B")
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="plot compare-values" width="{width}" '
        f'height="{height}" viewBox="0 0 {width} {height}" role="img" {FONT} '
        f'aria-label="{escape(label)}">',
        f'<text x="0" y="13" font-weight="bold">{escape(title)}</text>',
    ]
    span = width - left - 60
    scales = bar_scales(values)
    for i, v in enumerate(values):
        y = top + i * row_h
        va = v["a"] if isinstance(v["a"], int | float) else 0.0
        vb = v["b"] if isinstance(v["b"], int | float) else 0.0
        scale = scales[v["key"]]
        colour = {"better": "#2b8a3e", "worse": "#c92a2a"}.get(v["verdict"], "#1d3557")
        parts.append(
            f'<text x="0" y="{y + 14}">{escape(_(v["label"]))}</text>'
            f'<line x1="{left + span}" y1="{y - 2}" x2="{left + span}" y2="{y + 2 * bar + 3}" '
            f'stroke="#999"/><text class="scale-end" x="{left + span + 3}" y="{y + 14}" '
            f'fill="#777" font-size="9">/ {written(f"{scale:g}")}</text>'
        )
        for j, (val, fill, shown) in enumerate(((va, "#adb5bd", v["a"]), (vb, colour, v["b"]))):
            w = span * min(abs(val) / scale, 1.0)
            yy = y + j * (bar + 1)
            parts.append(
                f'<rect x="{left}" y="{yy}" width="{w:.1f}" height="{bar}" fill="{fill}" '
                f'data-scale="{scale:g}"/>'
                f'<text x="{left + w + 4:.1f}" y="{yy + 9}">'
                f"{escape('–' if shown is None else written(str(shown)))}</text>"
            )
    parts.append("</svg>")
    return "".join(parts)
