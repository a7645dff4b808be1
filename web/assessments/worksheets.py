"""The methods' own worksheets on the sheet: every item, the table lookups, the final score,
the action level in the method's words and colour, each with its provenance.

Layouts (``../shared/reference/ergonomics-methods.md``):

* RULA (McAtamney & Corlett 1993): A, arm and wrist: steps 1–4, posture score A (Table A),
  muscle use, force/load, score C; B, neck, trunk and legs: steps 9–11, posture score B
  (Table B), muscle use, force/load, score D; grand score (Table C) and action level 1–4.
* REBA (Hignett & McAtamney 2000): A, trunk, neck, legs, Table A, load/force, score A; B,
  upper arm, lower arm, wrist, Table B, coupling, score B; Table C, activity, REBA score and
  risk level with its action.
* OWAS (Karhu et al. 1977): back, arms, legs and load codes, the posture code, the action
  category.
* NIOSH (Waters et al. 1993): H, V, D, A, F, C, LC and each multiplier, RWL, LI.
* EAWS (Schaub et al. 2013): extra points (section 0), postures (1), action forces (2),
  manual materials handling (3), upper limbs (4), whole body and the traffic light.

The items come from the stored analysis (``result["worksheets"]``: the scores at the key
frame the sheet rates, ``web.analysis.worksheet_frames``; ``result["lifts"]``;
``result["eaws"]``) and are copied into the sheet's fields, so a sheet keeps them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ergonomics.methods import owas, reba, rula
from web.i18n.catalog import N_
from web.i18n.notes import Note, engine, english, join, msg, word


@dataclass(frozen=True)
class Item:
    """One worksheet line: its key (``rula.upper_arm``), label and where its value lies."""

    key: str
    label: str
    part: str = ""


RULA_ITEMS: tuple[Item, ...] = (
    Item("rula.upper_arm", N_("A1 Upper arm position"), "upper_arm"),
    Item("rula.lower_arm", N_("A2 Lower arm position"), "lower_arm"),
    Item("rula.wrist", N_("A3 Wrist position"), "wrist"),
    Item("rula.wrist_twist", N_("A4 Wrist twist"), "wrist_twist"),
    Item("rula.posture_a", N_("A5 Posture score A (Table A)"), "posture_a"),
    Item("rula.muscle_use", N_("A6/B13 Muscle use"), "muscle_use"),
    Item("rula.force_load", N_("A7/B14 Force/load"), "force_load"),
    Item("rula.score_c", N_("A8 Wrist and arm score (score C)"), "score_c"),
    Item("rula.neck", N_("B9 Neck position"), "neck"),
    Item("rula.trunk", N_("B10 Trunk position"), "trunk"),
    Item("rula.legs", N_("B11 Legs"), "legs"),
    Item("rula.posture_b", N_("B12 Posture score B (Table B)"), "posture_b"),
    Item("rula.score_d", N_("B15 Neck, trunk and leg score (score D)"), "score_d"),
    Item("rula.grand_table_c", N_("Grand score from Table C (score C × score D)"), "@score"),
    Item("rula.action_level", N_("RULA action level")),
)
REBA_ITEMS: tuple[Item, ...] = (
    Item("reba.trunk", N_("A1 Trunk"), "trunk"),
    Item("reba.neck", N_("A2 Neck"), "neck"),
    Item("reba.legs", N_("A3 Legs"), "legs"),
    Item("reba.table_a", N_("A4 Posture score (Table A)"), "table_a"),
    Item("reba.load", N_("A5 Load/force"), "load"),
    Item("reba.score_a", N_("A6 Score A"), "score_a"),
    Item("reba.upper_arm", N_("B7 Upper arm"), "upper_arm"),
    Item("reba.lower_arm", N_("B8 Lower arm"), "lower_arm"),
    Item("reba.wrist", N_("B9 Wrist"), "wrist"),
    Item("reba.table_b", N_("B10 Posture score (Table B)"), "table_b"),
    Item("reba.coupling", N_("B11 Coupling"), "coupling"),
    Item("reba.score_b", N_("B12 Score B"), "score_b"),
    Item("reba.table_c", N_("C Table C (score A × score B)"), "table_c"),
    Item("reba.activity", N_("Activity score"), "activity"),
    Item("reba.risk", N_("REBA risk level")),
)
OWAS_ITEMS: tuple[Item, ...] = (
    Item("owas.back", N_("Back code (1–4)"), "back"),
    Item("owas.arms", N_("Arms code (1–3)"), "arms"),
    Item("owas.legs", N_("Legs code (1–7)"), "legs"),
    Item("owas.load", N_("Load code (1–3)"), "load"),
    Item("owas.code", N_("Posture code (back, arms, legs, load)")),
    Item("owas.action", N_("OWAS action category")),
)
NIOSH_ITEMS: tuple[Item, ...] = (
    Item("niosh.lift", N_("Lift rated")),
    Item("niosh.h_cm", N_("H horizontal location (cm)")),
    Item("niosh.v_cm", N_("V vertical location at the origin (cm)")),
    Item("niosh.d_cm", N_("D vertical travel distance (cm)")),
    Item("niosh.a_deg", N_("A asymmetry angle (°)")),
    Item("niosh.f_per_min", N_("F frequency (lifts/min)")),
    Item("niosh.coupling", N_("C coupling")),
    Item("niosh.multipliers", N_("LC · HM · VM · DM · AM · FM · CM")),
    Item("niosh.li_level", N_("NIOSH lifting index rating")),
)
EAWS_ITEMS: tuple[Item, ...] = (
    Item("eaws.extra_points", N_("EAWS section 0: extra points")),
    Item("eaws.upper_limb_points", N_("EAWS section 4: upper limbs (points)")),
    Item("eaws.whole_body", N_("EAWS whole body (sections 0–3, points)")),
    Item("eaws.traffic_light", N_("EAWS traffic light")),
)
ALL_ITEMS = RULA_ITEMS + REBA_ITEMS + OWAS_ITEMS + NIOSH_ITEMS + EAWS_ITEMS

#: The method's own action words (RULA / OWAS action levels, REBA action per risk level).
REBA_ACTION = {
    0: "none necessary",
    1: "may be necessary",
    2: "necessary",
    3: "necessary soon",
    4: "necessary now",
}
#: Traffic colours of each level (green / yellow / orange / red), as the worksheets colour them.
RULA_COLOUR = {1: "green", 2: "yellow", 3: "orange", 4: "red"}
REBA_COLOUR = {0: "green", 1: "green", 2: "yellow", 3: "orange", 4: "red"}
OWAS_COLOUR = {1: "green", 2: "yellow", 3: "orange", 4: "red"}

#: Which measured angle explains each body-part item (field, per side, words).
ANGLES: dict[str, tuple[str, bool, str]] = {
    "upper_arm": ("upper_arm_flexion_deg", True, N_("upper arm flexion")),
    "lower_arm": ("elbow_flexion_deg", True, N_("elbow flexion")),
    "neck": ("neck_flexion_deg", False, N_("neck flexion")),
    "trunk": ("trunk_flexion_deg", False, N_("trunk flexion")),
    "back": ("trunk_inclination_deg", False, N_("trunk inclination")),
}
SIDES = (N_("left"), N_("right"))


def sourced(value: Any, provenance: str, note: Note = "", colour: str = "") -> dict[str, Any]:
    """A worksheet line; a structured note is kept beside its English text
    (``web.i18n.notes``)."""
    out: dict[str, Any] = {"value": value, "provenance": provenance}
    if isinstance(note, dict):
        out |= {"note": english(note), "note_msg": note}
    else:
        out["note"] = note
    return out | ({"colour": colour} if colour else {})


def _int(x: Any) -> Any:
    return int(x) if isinstance(x, float) and x.is_integer() else x


def _task_entered(result: dict[str, Any], task_name: str) -> set[str]:
    for t in (result.get("station") or {}).get("tasks", []):
        if t.get("name") == task_name:
            return set(t.get("entered_fields") or [])
    return set()


def _part_source(
    method: str,
    part: str,
    ws: dict[str, Any],
    result: dict[str, Any],
    entered: set[str],
) -> tuple[str, Note]:
    """``(provenance, note)`` of one body-part item at the rated frame."""
    parts = ws["parts"]
    where = msg(N_("frame %(frame)s at %(t)s s"), frame=str(ws["frame"]), t=f"{ws['t_s']:.1f}")
    side = int(parts.get("side") or 0)
    if part in ANGLES:
        field, per_side, words = ANGLES[part]
        angle = ws["angles"].get(field)
        if per_side and isinstance(angle, list):
            angle = angle[side]
        which = msg(N_(" (%(side)s, the worse side)"), side=word(SIDES[side])) if per_side else ""
        if angle is None:
            return "missing", msg(
                N_("%(angle)s not tracked at %(where)s"), angle=word(words), where=where
            )
        return "measured", msg(
            N_("%(angle)s %(deg)s°%(side)s, %(where)s"),
            angle=word(words),
            deg=f"{angle:.0f}",
            side=which,
            where=where,
        )
    if part == "wrist":
        if parts.get("wrist_entered"):
            if "wrist_bend_deg" in entered:
                return "entered", N_("wrist bend entered at the station")
            return "default", N_("neutral wrist assumed (Kinect v2 cannot measure the wrist)")
        return "measured", msg(N_("wrist bend measured (low confidence), %(where)s"), where=where)
    if part == "wrist_twist":
        if "wrist_twist_end_of_range" in entered:
            return "entered", N_("wrist twist entered at the station")
        return "default", N_("mid-range twist assumed (Kinect v2 cannot see wrist twist)")
    if part == "legs":
        if parts.get("legs_entered"):
            return "default", msg(
                N_("legs not tracked at %(where)s: balanced, straight assumed"), where=where
            )
        return "derived", N_("from ankle heights and knee angles")
    if part in ("force_load", "load"):
        text = (result.get("provenance") or {}).get(method, {}).get(part, "")
        if "derived from entered force" in text:
            return "derived", N_("from the entered force (N / g)")
        if "load_kg" in entered:
            return "entered", N_("load entered at the station")
        return "default", N_("no load entered at the station: 0 kg assumed")
    if part == "coupling":
        if "coupling" in entered:
            return "entered", N_("coupling entered at the station")
        return "default", N_("good coupling assumed (not entered)")
    if part in ("muscle_use", "activity"):
        if "muscle_use" in entered:
            return "entered", N_("muscle use entered at the station")
        return "derived", N_("from the motion: held > 1 min or repeated ≥ 4/min")
    if part in ("arms", "load"):
        return "derived", N_("from wrist heights") if part == "arms" else N_("from the scored load")
    tables = {
        "posture_a": N_("RULA Table A (upper arm, lower arm, wrist, twist)"),
        "posture_b": N_("RULA Table B (neck, trunk, legs)"),
        "score_c": N_("score A + muscle use + force/load"),
        "score_d": N_("score B + muscle use + force/load"),
        "table_a": N_("REBA Table A (trunk, neck, legs)"),
        "table_b": N_("REBA Table B (upper arm, lower arm, wrist)"),
        "score_a": N_("Table A + load/force"),
        "score_b": N_("Table B + coupling"),
        "table_c": N_("REBA Table C (score A, score B)"),
    }
    return "derived", tables.get(part, N_("derived from measured angles"))


def _rated_frame(result: dict[str, Any], method: str, key_frame: int | None) -> dict[str, Any]:
    for ws in (result.get("worksheets") or {}).get(method, []):
        if ws["frame"] == key_frame:
            return dict(ws)
    return {}


def posture_items(
    result: dict[str, Any], method: str, rated: dict[str, Any] | None
) -> dict[str, dict[str, Any]]:
    """The body-part items of ``method`` at the frame its score was rated at (``rated``: the
    worst sustained posture ``{"key_frame", ...}`` and its task name under ``"task"``)."""
    items = {"rula": RULA_ITEMS, "reba": REBA_ITEMS, "owas": OWAS_ITEMS}[method]
    ws = _rated_frame(result, method, rated.get("key_frame") if rated else None)
    if not ws:
        why = N_("no posture rated (nothing held long enough)") if not rated else N_("not analysed")
        return {i.key: sourced(None, "missing", why) for i in items}
    entered = _task_entered(result, str((rated or {}).get("task", "")))
    out: dict[str, dict[str, Any]] = {}
    for i in items:
        if not i.part:
            continue
        if i.part == "@score":
            out[i.key] = sourced(_int(ws["score"]), "derived", N_("RULA Table C"))
            continue
        provenance, note = _part_source(method, i.part, ws, result, entered)
        out[i.key] = sourced(_int(ws["parts"].get(i.part)), provenance, note)
    if method == "owas":
        codes = [ws["parts"].get(p) for p in ("back", "arms", "legs", "load")]
        code = "".join(str(int(c)) for c in codes) if None not in codes else None
        out["owas.code"] = sourced(code, "derived", N_("back, arms, legs, load"))
    return out


def level_items(fields: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Action levels in the method's words and colour, from the sheet's scores as they stand
    (derived or entered), so an entered score gets its own level."""
    out: dict[str, dict[str, Any]] = {}

    def level(key: str, name: str, fn: Callable[[float], tuple[str, str]]) -> None:
        f = fields.get(key) or {}
        value = f.get("value")
        if value is None:
            out[name] = sourced(None, "missing", N_("no score"))
            return
        text, colour = fn(float(value))
        note = msg(
            N_("from the score %(score)s (%(provenance)s)"),
            score=str(value),
            provenance=word(str(f.get("provenance", ""))),
        )
        out[name] = sourced(text, "derived", note, colour)

    def rula_level(s: float) -> tuple[str, str]:
        lv = int(rula.action_level(s))
        return f"{lv}: {rula.ACTION_LEVEL_TEXT[lv]}", RULA_COLOUR[lv]

    def reba_level(s: float) -> tuple[str, str]:
        lv = int(reba.action_level(s))
        return (
            f"{reba.RISK[lv + 1]} risk, action {REBA_ACTION[lv]} (level {lv})",
            REBA_COLOUR[lv],
        )

    def owas_level(s: float) -> tuple[str, str]:
        ac = int(s)
        return f"AC {ac}: {owas.ACTION_TEXT[ac]}", OWAS_COLOUR[ac]

    def li_level(li: float) -> tuple[str, str]:
        if li <= 1.0:
            return "LI ≤ 1: nearly all workers can do the lift", "green"
        if li <= 3.0:
            return "1 < LI ≤ 3: increased risk for some workers, redesign", "yellow"
        return "LI > 3: high risk for most workers, redesign now", "red"

    def eaws_light(points: float) -> tuple[str, str]:
        if points <= 25.0:
            return "green (0–25): low risk, no action", "green"
        if points <= 50.0:
            return "yellow (> 25–50): possible risk, redesign where possible", "yellow"
        return "red (> 50): high risk, action needed", "red"

    level("rula.score", "rula.action_level", rula_level)
    level("reba.score", "reba.risk", reba_level)
    level("owas.class", "owas.action", owas_level)
    level("niosh.lifting_index", "niosh.li_level", li_level)
    level("eaws.total_points", "eaws.traffic_light", eaws_light)
    return out


def _marked(worst: dict[str, Any], marks: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The mark of the rated lift in the recording, where its instants were marked there."""
    if worst.get("note") != "entered instants":
        return None
    return next((m for m in marks if m.get("task") == worst.get("name")), None)


def niosh_items(
    worst: dict[str, Any] | None, marks: list[dict[str, Any]] | None = None
) -> dict[str, dict[str, Any]]:
    """H, V, D, A, F, C and the multipliers of the lift the sheet rates (``marks``: the lifts
    marked in the recording, ``web.sessions.lifts``)."""
    keys = [i.key for i in NIOSH_ITEMS if i.key != "niosh.li_level"]
    if not worst or not worst.get("lift") or not worst.get("rnle"):
        return {k: sourced(None, "missing", N_("no lift rated")) for k in keys}
    lift, rnle, geo = worst["lift"], worst["rnle"], worst.get("geometry") or {}
    m = rnle["origin"]
    marked = _marked(worst, marks or [])

    def geo_src(name: str) -> tuple[str, str]:
        g = geo.get(name) or {}
        prov = g.get("provenance", "derived")
        if prov == "measured" and marked:
            return prov, N_("from the hands at the origin marked in the recording")
        return prov, (
            N_("from the hand trajectory at the origin")
            if prov == "measured"
            else N_("entered with the task on the station form")
        )

    freq = worst.get("frequency_per_min") or {}
    fprov = "default" if freq.get("note") == "default" else freq.get("provenance", "derived")
    lift_item = sourced(
        worst["name"],
        "entered",
        msg(N_("station task; %(n)s lift(s) found"), n=str(len(worst.get("events", [])))),
    )
    if marked:
        lift_item = sourced(
            worst["name"],
            "entered",
            msg(
                N_(
                    "station task; origin %(origin)s s and destination %(destination)s s "
                    "marked in the recording by %(name)s"
                ),
                origin=f"{float(marked['origin_s']):g}",
                destination=f"{float(marked['destination_s']):g}",
                name=str(marked.get("by_name") or marked.get("by") or ""),
            ),
        ) | {"by": marked.get("by"), "at": marked.get("at")}
    out = {
        "niosh.lift": lift_item,
        "niosh.h_cm": sourced(round(lift["h_origin"], 1), *geo_src("h_origin_cm")),
        "niosh.v_cm": sourced(round(lift["v_origin"], 1), *geo_src("v_origin_cm")),
        "niosh.d_cm": sourced(
            round(abs(lift["v_destination"] - lift["v_origin"]), 1),
            "derived",
            N_("|V destination − V origin|"),
        ),
        "niosh.a_deg": sourced(round(lift["a_origin"], 1), *geo_src("a_origin_deg")),
        "niosh.f_per_min": sourced(
            round(lift["frequency"], 2),
            fprov,
            engine(freq["note"])
            if freq.get("note")
            else (N_("station task's frequency") if fprov == "entered" else ""),
        ),
        "niosh.coupling": sourced(lift["coupling"], "entered", N_("station task")),
        "niosh.multipliers": sourced(
            f"{m['lc']:g} kg · {m['hm']:.2f} · {m['vm']:.2f} · {m['dm']:.2f} · "
            f"{m['am']:.2f} · {m['fm']:.2f} · {m['cm']:.2f}",
            "derived",
            join(*(engine(z) for z in rnle.get("zeroed_by") or []))
            if rnle.get("zeroed_by")
            else N_("RWL = their product"),
        ),
    }
    return out


def eaws_items(e: dict[str, Any] | None) -> dict[str, dict[str, Any]]:
    if not e:
        return {
            k: sourced(None, "missing", N_("not analysed"))
            for k in ("eaws.extra_points", "eaws.upper_limb_points", "eaws.whole_body")
        }
    extra = e.get("extra") or {}
    extra_total = sum(float(v.get("value") or 0.0) for v in extra.values())
    all_default = all(v.get("note") == "default" for v in extra.values())
    ul = e.get("upper_limbs") or {}
    ul_default = ul.get("provenance") == "entered" and ul.get("note") == "default"
    return {
        "eaws.extra_points": sourced(
            round(extra_total, 1),
            "default" if all_default else "entered",
            N_("not entered at the station: 0 assumed, to check") if all_default else "",
        ),
        "eaws.upper_limb_points": sourced(
            round(float(ul.get("value") or 0.0), 1),
            "default" if ul_default else ul.get("provenance", "derived"),
            N_("not entered: 0 assumed, to check") if ul_default else ul.get("note", ""),
        ),
        "eaws.whole_body": sourced(
            round(float(e["whole_body"]), 1), "derived", N_("sections 0 + 1 + 2 + 3")
        ),
    }


#: Each method's verdict as a traffic colour, to say where they disagree.
def _class(fields: dict[str, dict[str, Any]], key: str) -> str:
    colour = (fields.get(key) or {}).get("colour", "")
    return {"orange": "red"}.get(colour, colour)


WHY = {
    frozenset({"RULA", "EAWS"}): N_(
        "RULA rates the worst posture held at least 4 s; EAWS weighs postures by their time "
        "per minute over the cycle, so a short severe posture raises RULA and leaves EAWS low"
    ),
    frozenset({"REBA", "EAWS"}): N_(
        "REBA rates the worst posture held at least 4 s; EAWS weighs postures by their time "
        "per minute over the cycle"
    ),
    frozenset({"RULA", "REBA"}): N_(
        "RULA weighs the arms and wrists more, REBA the whole body, the legs and the coupling"
    ),
    frozenset({"OWAS", "RULA"}): N_(
        "OWAS codes the back, arms and legs coarsely (arms only above or below the shoulder)"
    ),
    frozenset({"OWAS", "REBA"}): N_(
        "OWAS codes the back, arms and legs coarsely (arms only above or below the shoulder)"
    ),
    frozenset({"OWAS", "EAWS"}): N_("OWAS rates one posture, EAWS the time per minute in each"),
    frozenset({"NIOSH", "EAWS"}): N_(
        "NIOSH rates one lift's geometry against 23 kg; EAWS section 3 the load handling over "
        "the shift by a screening scheme"
    ),
}


def agreement(fields: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Where the methods' verdicts disagree, and why (a derived sheet field)."""
    verdicts = {
        name: c
        for name, key in (
            ("RULA", "rula.action_level"),
            ("REBA", "reba.risk"),
            ("OWAS", "owas.action"),
            ("NIOSH", "niosh.li_level"),
            ("EAWS", "eaws.traffic_light"),
        )
        if (c := _class(fields, key))
    }
    if len(set(verdicts.values())) <= 1:
        shown = [
            msg(N_("%(method)s %(colour)s"), method=k, colour=word(v)) for k, v in verdicts.items()
        ]
        return sourced(
            "agree", "derived", join(*shown, sep=", ") if shown else N_("no verdicts yet")
        )
    order = {"green": 0, "yellow": 1, "red": 2}
    worst = max(verdicts.items(), key=lambda kv: order.get(kv[1], 0))
    lines: list[Note] = []
    for name, colour in verdicts.items():
        if colour != worst[1]:
            why = WHY.get(frozenset({worst[0], name}), N_("the methods rate different things"))
            lines.append(
                msg(
                    N_("%(worst)s %(worst_colour)s but %(method)s %(colour)s: %(why)s"),
                    worst=worst[0],
                    worst_colour=word(worst[1]),
                    method=name,
                    colour=word(colour),
                    why=word(why),
                )
            )
    return sourced("disagree", "derived", join(*lines), worst[1])
