"""The assessment sheet's structure (one section per method) and how its fields are first filled.

Each field's value is stored as ``{"value", "provenance", "note"}``, the vocabulary of
``ergonomics.provenance`` (``measured``: read from the skeleton; ``derived``: computed by a
rule; ``entered``: given by a person, with ``by`` and ``at``), plus ``default``: a value no one
entered that the method's default stands in for (never called entered), and ``missing``: no
value yet, for an expert to enter. Facts of the station, worker and session are copied when
the sheet is made, so a final sheet keeps them even when the station is edited later.

The analysis sections (posture methods, loads, reach) are filled from the session's stored
analysis (``web.analysis``), each value with the provenance the engine gave it and a note saying
how it was obtained; without an analysis they start empty and an expert enters them. An expert
may overwrite any of them: the value is then ``entered`` (``by``, ``at``, and ``was``: the
value and provenance it replaced); fields the expert did not change keep theirs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from ergonomics.anthropometry import DIMENSIONS, POPULATIONS
from ergonomics.inputs import FROM_FORCE
from web.assessments import worksheets as ws
from web.assessments.values import Accepts
from web.i18n.catalog import N_
from web.i18n.notes import Note, engine, english, join, msg, word
from web.sessions.models import RecordingSession
from web.stations.models import Station
from web.stations.task_words import tasks_line
from web.workers.anthropometry import body_of, describe
from web.workers.models import Worker

Provenance = Literal["measured", "derived", "entered", "default", "missing"]
PROVENANCES: tuple[Provenance, ...] = ("measured", "derived", "entered", "default", "missing")

TEXT = Accepts()


@dataclass(frozen=True)
class SheetField:
    key: str
    label: str
    unit: str = ""
    #: Whether an expert may type a value (facts copied from records are not edited here).
    editable: bool = True
    #: What a typed value must be (the method's own type and range).
    accepts: Accepts = TEXT


@dataclass(frozen=True)
class Section:
    title: str
    fields: tuple[SheetField, ...]


def _items(items: tuple[ws.Item, ...]) -> tuple[SheetField, ...]:
    """Worksheet lines filled from the analysis (not typed: the expert overrides the score)."""
    return tuple(SheetField(i.key, i.label, editable=False) for i in items)


RULA = N_("RULA (Rapid Upper Limb Assessment, McAtamney & Corlett 1993)")
REBA = N_("REBA (Rapid Entire Body Assessment, Hignett & McAtamney 2000)")
OWAS = N_("OWAS (Ovako Working Posture Analysis System, Karhu et al. 1977)")
NIOSH = N_("NIOSH lifting equation (revised, Waters et al. 1993)")
EAWS = N_("EAWS (Ergonomic Assessment Worksheet, Schaub et al. 2013)")
POINTS = Accepts("float", 0.0, 1000.0)

SECTIONS: tuple[Section, ...] = (
    Section(
        N_("Workplace"),
        (
            SheetField("station.plant", N_("Plant"), editable=False),
            SheetField("station.line", N_("Line"), editable=False),
            SheetField("station.name", N_("Station"), editable=False),
            SheetField("station.cycle_time_s", N_("Cycle time"), "s", editable=False),
            SheetField("station.tasks", N_("Tasks (load, force, frequency)"), editable=False),
        ),
    ),
    Section(
        N_("Worker"),
        (
            SheetField("worker.code", N_("Worker code"), editable=False),
            SheetField("worker.stature_mm", N_("Stature"), "mm", editable=False),
            SheetField("worker.mass_kg", N_("Body mass"), "kg", editable=False),
            SheetField("worker.sex", N_("Sex"), editable=False),
            SheetField("worker.anthropometry", N_("Anthropometry"), editable=False),
        ),
    ),
    Section(
        N_("Session"),
        (
            SheetField("session.file", N_("Recording"), editable=False),
            SheetField("session.duration_s", N_("Duration"), "s", editable=False),
            SheetField("session.sensors", N_("Sensors"), editable=False),
            SheetField("session.frames", N_("Frames"), editable=False),
        ),
    ),
    Section(
        RULA,
        (
            *_items(ws.RULA_ITEMS[:-1]),
            SheetField("rula.score", N_("RULA grand score (1–7)"), accepts=Accepts("int", 1, 7)),
            *_items(ws.RULA_ITEMS[-1:]),
        ),
    ),
    Section(
        REBA,
        (
            *_items(ws.REBA_ITEMS[:-1]),
            SheetField("reba.score", N_("REBA score (1–15)"), accepts=Accepts("int", 1, 15)),
            *_items(ws.REBA_ITEMS[-1:]),
        ),
    ),
    Section(
        OWAS,
        (
            *_items(ws.OWAS_ITEMS[:-1]),
            SheetField(
                "owas.class", N_("OWAS action category (1–4)"), accepts=Accepts("int", 1, 4)
            ),
            *_items(ws.OWAS_ITEMS[-1:]),
        ),
    ),
    Section(
        NIOSH,
        (
            *_items(ws.NIOSH_ITEMS[:-1]),
            SheetField(
                "niosh.rwl_kg",
                N_("NIOSH recommended weight limit (RWL)"),
                "kg",
                accepts=Accepts("float", 0.0, 23.0),
            ),
            SheetField(
                "niosh.lifting_index",
                N_("NIOSH lifting index (LI)"),
                accepts=Accepts("float", 0.0, 100.0),
            ),
            *_items(ws.NIOSH_ITEMS[-1:]),
        ),
    ),
    Section(
        EAWS,
        (
            *_items(ws.EAWS_ITEMS[:1]),
            SheetField(
                "eaws.posture_points", N_("EAWS section 1: postures (points)"), accepts=POINTS
            ),
            SheetField(
                "eaws.force_points", N_("EAWS section 2: action forces (points)"), accepts=POINTS
            ),
            SheetField(
                "eaws.load_points",
                N_("EAWS section 3: manual materials handling (points)"),
                accepts=POINTS,
            ),
            *_items(ws.EAWS_ITEMS[1:3]),
            SheetField("eaws.total_points", N_("EAWS total points"), accepts=POINTS),
            *_items(ws.EAWS_ITEMS[3:]),
        ),
    ),
    Section(
        N_("Where the methods agree or disagree"),
        (SheetField("methods.agreement", N_("Verdicts compared"), editable=False),),
    ),
    Section(
        N_("Reach"),
        (SheetField("reach.result", N_("Target points reached"), accepts=Accepts("of")),),
    ),
    Section(
        N_("Expert assessment"),
        (
            SheetField(
                "expert.rating",
                N_("Rating"),
                accepts=Accepts("choice", choices=("green", "yellow", "red")),
            ),
            SheetField(
                "expert.measures", N_("Measures proposed"), accepts=Accepts(max_length=5000)
            ),
        ),
    ),
)

FIELDS: dict[str, SheetField] = {f.key: f for s in SECTIONS for f in s.fields}
EDITABLE: frozenset[str] = frozenset(k for k, f in FIELDS.items() if f.editable)


def sourced(value: Any, provenance: Provenance, note: Note = "") -> dict[str, Any]:
    """A field: its value, provenance and note (a structured note is kept beside its English
    text, ``web.i18n.notes``, so each reader gets it in their language)."""
    if isinstance(note, dict):
        return {"value": value, "provenance": provenance, "note": english(note), "note_msg": note}
    return {"value": value, "provenance": provenance, "note": note}


def initial_fields(
    station: Station,
    worker: Worker,
    row: RecordingSession,
    analysis: dict[str, Any] | None = None,
) -> dict[str, dict[str, Any]]:
    """The sheet's fields as first filled from the records and the session's analysis result
    (``SessionAnalysis.result``; ``None``: not analysed)."""
    fields = {key: sourced(None, "missing", N_("not analysed yet")) for key in EDITABLE}
    if analysis is not None:
        fields |= analysis_fields(analysis)
    station_note, worker_note = N_("station record"), N_("worker record")
    fields |= {
        "station.plant": sourced(station.plant, "entered", station_note),
        "station.line": sourced(station.line, "entered", station_note),
        "station.name": sourced(station.name, "entered", station_note),
        "station.cycle_time_s": sourced(station.cycle_time_s, "entered", station_note),
        "station.tasks": sourced(tasks_line(station.tasks) or "none", "entered", station_note),
        "worker.code": sourced(worker.code, "entered", worker_note),
        "worker.stature_mm": sourced(worker.stature_mm, "entered", worker_note),
        "worker.mass_kg": sourced(worker.mass_kg, "entered", worker_note),
        "worker.sex": sourced(worker.sex, "entered", worker_note),
        "worker.anthropometry": _anthropometry(worker),
        "session.file": sourced(
            row.original_filename, "measured", msg("sha256 %(hash)s", hash=row.file_sha256[:12])
        ),
        "session.duration_s": sourced(round(row.duration_s, 2), "measured"),
        "session.sensors": sourced(row.n_sensors, "measured"),
        "session.frames": sourced(row.n_frames, "measured"),
    }
    return with_verdicts(fields)


def _anthropometry(worker: Worker) -> dict[str, Any]:
    """The worker's body as the reach check uses it, with its population and source."""
    body = body_of(worker)
    if body is None:
        return sourced(
            "not entered", "default", N_("worker record: the reach check uses the population only")
        )
    dims = ", ".join(
        f"{name} {round(getattr(body, d) * 1000)}"
        for d, name in zip(
            DIMENSIONS,
            ("stature", "shoulder height", "forward grip reach", "vertical grip reach"),
            strict=True,
        )
    )
    pop = POPULATIONS[(worker.anthropometry or {})["population"]]
    return sourced(
        f"{describe(worker)}: {dims} mm",
        "entered",
        msg(N_("worker record; %(source)s"), source=pop.source),
    )


def with_verdicts(fields: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """``fields`` with the action levels, traffic light and the methods' agreement derived
    from their scores as they stand (after every save, so an entered score gets its level)."""
    out = fields | ws.level_items(fields)
    return out | {"methods.agreement": ws.agreement(out)}


# --- from the analysis result (``Analysis.to_dict(include_frames=False)``) ----------------------


#: The methods' items in words (the engine's part names are code).
PART_WORDS = {
    "upper_arm": N_("upper arm"),
    "lower_arm": N_("lower arm"),
    "wrist_twist": N_("wrist twist"),
    "muscle_use": N_("muscle use"),
    "force_load": N_("force/load"),
    "wrist": N_("wrist"),
    "neck": N_("neck"),
    "trunk": N_("trunk"),
    "legs": N_("legs"),
    "load": N_("load"),
    "coupling": N_("coupling"),
    "activity": N_("activity"),
}


def _entered_parts(result: dict[str, Any], method: str) -> Note:
    """Which items are not read from the skeleton (entered at the station or assumed), in
    words; each item's line above says which."""
    parts = result.get("provenance", {}).get(method, {})
    names: list[Note] = [
        msg(N_("%(part)s (%(why)s)"), part=word(PART_WORDS.get(k, k)), why=word(FROM_FORCE))
        if FROM_FORCE in str(v)
        else PART_WORDS.get(k, k)
        for k, v in parts.items()
        if str(v).startswith("entered")
    ]
    if not names:
        return ""
    return msg(N_("; entered or assumed: %(parts)s"), parts=join(*names, sep=", "))


def _rated(result: dict[str, Any], method: str) -> tuple[float, dict[str, Any], str] | None:
    """The highest score within the worst level held ≥ 4 s, over all task windows."""
    best: tuple[float, dict[str, Any], str] | None = None
    for summary in result.get("summaries", []):
        m = summary["methods"].get(method)
        w = m and m.get("worst_sustained")
        if w and w.get("score") is not None and (best is None or w["score"] > best[0]):
            best = (w["score"], w, summary["task"]["name"])
    return best


def _posture_score(result: dict[str, Any], method: str) -> dict[str, Any]:
    """The highest score within the worst level held ≥ 4 s, over all task windows."""
    best = _rated(result, method)
    if best is None:
        return sourced(
            None,
            "missing",
            msg(N_("%(method)s: no level held long enough to rate"), method=method.upper()),
        )
    score, w, task = best
    value: Any = int(score) if float(score).is_integer() else round(score, 1)
    note = msg(
        N_(
            "peak at %(t)s s within action level ≥ %(level)s held %(start)s–%(end)s s "
            "(%(task)s)%(entered)s"
        ),
        t=f"{w['key_time_s']:.1f}",
        level=f"{w['level']:g}",
        start=f"{w['start_s']:.1f}",
        end=f"{w['end_s']:.1f}",
        task=task_words(task),
        entered=_entered_parts(result, method),
    )
    return sourced(value, "derived", note)


def task_words(name: str) -> Note:
    """A task's name; the engine's own name for an unmarked recording in words."""
    return word(N_("whole recording")) if name == "whole recording" else name


def _from_engine(item: dict[str, Any] | None, what: str) -> dict[str, Any]:
    """An engine ``Sourced`` value as a sheet field; an entered default says so."""
    if not item:
        return sourced(None, "missing", msg(N_("%(what)s: not computed"), what=word(what)))
    note, provenance = item.get("note", ""), item["provenance"]
    if is_default(item):
        provenance = "default"
        note = N_("not entered at the station: the method's default, to check")
    value = item.get("value")
    return sourced(round(value, 1) if isinstance(value, float) else value, provenance, note)


def is_default(item: dict[str, Any]) -> bool:
    """An engine value that stands for an input nobody gave (``entered`` + note ``default``)."""
    return item.get("provenance") == "entered" and item.get("note", "") == "default"


def _worst_lift(result: dict[str, Any]) -> dict[str, Any] | None:
    rated = [x for x in result.get("lifts") or [] if x.get("rnle") is not None]
    return max(rated, key=lambda x: x["rnle"].get("li") or float("inf")) if rated else None


def _niosh(result: dict[str, Any]) -> dict[str, dict[str, Any]]:
    lifts = result.get("lifts") or []
    rated = [x for x in lifts if x.get("rnle") is not None]
    if not rated:
        why = join(
            *(
                msg(
                    N_("%(task)s: %(why)s"),
                    task=x["name"],
                    why=engine(x.get("note") or "not rated"),
                )
                for x in lifts
            ),
            N_("or mark the lift's origin and destination on the session's playback timeline")
            if any(not x.get("events") for x in lifts)
            else "",
        )
        note: Note = why if lifts else N_("no task heavier than 3 kg at the station")
        return {k: sourced(None, "missing", note) for k in ("niosh.rwl_kg", "niosh.lifting_index")}
    worst = max(rated, key=lambda x: x["rnle"].get("li") or float("inf"))
    rnle, freq = worst["rnle"], worst["frequency_per_min"]
    note = msg(
        N_("%(task)s: %(n)s lift(s) found, %(freq)s/min (%(provenance)s)"),
        task=worst["name"],
        n=str(len(worst["events"])),
        freq=f"{freq['value']:.2f}",
        provenance=word(freq["provenance"]),
    )
    out = {
        "niosh.rwl_kg": sourced(round(rnle["rwl"], 1), "derived", note),
        "niosh.lifting_index": sourced(
            None if rnle.get("li") is None else round(rnle["li"], 2),
            "derived",
            note if rnle.get("li") is not None else join(note, N_("RWL 0: outside the equation")),
        ),
    }
    composite = result.get("composite_lifting_index")
    if composite:
        out["niosh.lifting_index"] = sourced(
            round(composite["cli"], 2),
            "derived",
            msg(N_("composite LI of %(n)s lifts"), n=str(len(composite["tasks"]))),
        )
    return out


def _reach(result: dict[str, Any]) -> dict[str, Any]:
    """ "k of n" and, per target, the verdict explained: the tolerance, the closest approach
    and when, and how long a hand was within the tolerance (in all and the longest stretch)."""
    checks = result.get("reach") or []
    if not checks:
        return sourced(None, "missing", N_("no target points at the station"))
    times = {t["target"]: t for t in result.get("reach_times") or []}
    reached = sum(1 for r in checks if r["reached"])
    lines: list[Note] = []
    for r in checks:
        t = times.get(r["target"])
        parts: list[Note] = [
            msg(
                N_("%(target)s: %(verdict)s%(tolerance)s"),
                target=r["target"],
                verdict=word(N_("reached") if r["reached"] else N_("not reached")),
                tolerance=msg(N_(" (tolerance %(mm)s mm)"), mm=f"{t['tolerance_m'] * 1000:.0f}")
                if t
                else "",
            ),
            msg(
                N_("closest %(mm)s mm (%(hand)s hand, %(t)s s)"),
                mm=f"{r['closest_m'] * 1000:.0f}",
                hand=word(str(r["hand"])),
                t=f"{r['time_s']:.1f}",
            ),
        ]
        if t and t["within_s"] > 0:
            parts.append(
                msg(
                    N_("within the tolerance %(s)s s in all, longest %(long)s s from %(from)s s"),
                    s=f"{t['within_s']:.1f}",
                    long=f"{t['longest_s']:.1f}",
                    **{"from": f"{t['longest_from_s']:.1f}"},
                )
            )
        elif t:
            parts.append(N_("never within the tolerance"))
        missed = [p["label"] for p in r["population"] if not p["reached"]]
        if missed:
            parts.append(msg(N_("not reached by %(bodies)s"), bodies=", ".join(missed)))
        lines.append(join(*parts, sep=", "))
    names = {r.get("population_name") for r in checks} - {None}
    if names:
        lines.append(
            msg(
                N_("bodies: %(names)s (%(source)s)"),
                names=", ".join(sorted(str(n) for n in names)),
                source=checks[0].get("source", ""),
            )
        )
    return sourced(
        f"{reached} of {len(checks)}",
        "derived",
        join(*lines),
    )


def _defaults_in(e: dict[str, Any]) -> Note:
    names = [
        label
        for key, label in (("forces", N_("action forces")), ("loads", N_("load handling")))
        if e.get(key) and is_default(e[key])
    ]
    if not names:
        return ""
    return msg(
        N_("; includes defaults for %(items)s (not entered: to check)"),
        items=join(*names, sep=", "),
    )


def analysis_fields(result: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The posture, load and reach fields from a stored analysis result."""
    fields: dict[str, dict[str, Any]] = {}
    for method in ("rula", "reba", "owas"):
        best = _rated(result, method)
        fields |= ws.posture_items(result, method, best and {**best[1], "task": best[2]})
    fields |= ws.niosh_items(_worst_lift(result), result.get("lift_marks") or [])
    fields |= ws.eaws_items(result.get("eaws"))
    fields |= {
        "rula.score": _posture_score(result, "rula"),
        "reba.score": _posture_score(result, "reba"),
        "owas.class": _posture_score(result, "owas"),
        "reach.result": _reach(result),
        **_niosh(result),
    }
    e = result.get("eaws")
    if e:
        lines = [
            msg(
                N_("%(line)s %(s)s s/min: %(points)s"),
                line=engine(str(ln["name"])),
                s=f"{ln['seconds_per_min']:.0f}",
                points=f"{ln['points']:g}",
            )
            for ln in e["postures"]["lines"]
            if ln["points"]
        ]
        fields |= {
            "eaws.posture_points": sourced(
                round(e["postures"]["total"], 1),
                "derived",
                join(*lines, sep=", ") if lines else N_("no posture line scores"),
            ),
            "eaws.force_points": _from_engine(e.get("forces"), N_("action forces")),
            "eaws.load_points": _from_engine(e.get("loads"), N_("load handling")),
            "eaws.total_points": sourced(
                round(e["overall"], 1),
                "derived",
                msg(
                    N_("whole body %(whole)s, upper limbs %(upper)s: %(colour)s%(defaults)s"),
                    whole=f"{e['whole_body']:.1f}",
                    upper=f"{e['upper_limbs']['value']:.1f}",
                    colour=word(str(e["colour"])),
                    defaults=_defaults_in(e),
                ),
            ),
            "expert.rating": sourced(
                None,
                "missing",
                msg(N_("EAWS traffic light: %(colour)s"), colour=word(str(e["colour"]))),
            ),
        }
    return fields
