"""The audit log in sentences: who did what to which record, each change in words, in the
reader's language.

``{field: [old, new]}`` as stored reads as "RULA grand score (1–7): 7 (derived) → 5
(entered)"; Python values never show (``None`` is "empty", ``False`` "no", a mapping its
items, a list its items). The stored summary ("sheet 3 (revision 1) of session 2") is English;
in another language the sentence names the record by its kind and number.
"""

from __future__ import annotations

import re
from typing import Any

from web.audit.models import AuditEntry
from web.i18n.catalog import DEFAULT, N_, current
from web.i18n.catalog import gettext as _
from web.i18n.numbers import written
from web.method_names import ANGLE_WORDS, skeleton_words, value_words

#: One sentence per action (whole sentences, so each language orders its words).
SENTENCES = {
    "create": N_("%(user)s created %(what)s."),
    "update": N_("%(user)s changed %(what)s."),
    "delete": N_("%(user)s deleted %(what)s."),
    "finalize": N_("%(user)s signed off %(what)s."),
    "measure": N_("%(user)s measured the segment lengths of %(what)s."),
    "import": N_("%(user)s imported %(what)s."),
    "analyse": N_("%(user)s analysed %(what)s."),
    "revise": N_("%(user)s made a revision of %(what)s."),
    "lock": N_("%(user)s locked %(what)s."),
    "unlock": N_("%(user)s unlocked %(what)s."),
    "erase": N_("%(user)s erased %(what)s."),
}
OTHER = N_("%(user)s: %(action)s %(what)s.")
ENTITIES = {
    "assessment": N_("sheet"),
    "station": N_("station"),
    "worker": N_("worker"),
    "recording_session": N_("session"),
    "rig_registration": N_("rig registration"),
    "app_user": N_("user"),
    "session_analysis": N_("analysis"),
    "population_table": N_("population"),
}
#: The stored fields of stations, tasks, workers and sessions in words.
FIELDS = {
    "name": N_("name"),
    "plant": N_("plant"),
    "line": N_("line"),
    "cycle_time_s": N_("cycle time (s)"),
    "description": N_("description"),
    "tasks": N_("tasks"),
    "load_kg": N_("load (kg)"),
    "force_n": N_("force (N)"),
    "frequency_per_h": N_("frequency (/h)"),
    "duration_s": N_("duration (s)"),
    "coupling": N_("coupling"),
    "load_pattern": N_("load pattern"),
    "wrist_bend_deg": N_("wrist bend (°)"),
    "muscle_use": N_("muscle use"),
    "lift_h_origin_cm": N_("lift H at the origin (cm)"),
    "lift_v_origin_cm": N_("lift V at the origin (cm)"),
    "lift_h_destination_cm": N_("lift H at the destination (cm)"),
    "lift_v_destination_cm": N_("lift V at the destination (cm)"),
    "lift_a_deg": N_("lift asymmetry A (°)"),
    "target_points": N_("target points"),
    "reference_postures": N_("reference postures"),
    "room_transform": N_("room transform"),
    "code": N_("code"),
    "stature_mm": N_("stature (mm)"),
    "mass_kg": N_("body mass (kg)"),
    "sex": N_("sex"),
    "notes": N_("notes"),
    "status": N_("status"),
    "analysis": N_("analysis"),
    "skeleton": N_("skeleton"),
    "task_marks": N_("task marks"),
    "lift_marks": N_("lifts marked in the recording"),
    "task": N_("task"),
    "origin_s": N_("origin (s)"),
    "destination_s": N_("destination (s)"),
    "x_m": "x (m)",
    "y_m": "y (m)",
    "z_m": "z (m)",
    "angles_deg": N_("angles (°)"),
}
_PROVENANCES = {"measured", "derived", "entered", "default", "missing"}


def words(value: Any) -> str:
    """A stored value as a person reads it."""
    if value is None or value == "":
        return _("empty")
    if value is True:
        return _("yes")
    if value is False:
        return _("no")
    if isinstance(value, float):
        return written(f"{value:g}")
    if isinstance(value, dict):
        items = "; ".join(f"{field_name(str(k))} {words(v)}" for k, v in value.items())
        return items or _("empty")
    if isinstance(value, list | tuple):
        if len(value) == 2 and isinstance(value[1], str) and value[1] in _PROVENANCES:
            source = value[1] if value[1] != "missing" else "to enter"
            return f"{words(value[0])} ({_(source)})"
        return ", ".join(words(v) for v in value) or _("none")
    if isinstance(value, str):
        return skeleton_words(value_words(value))
    return str(value)


def field_name(key: str) -> str:
    """A stored field's name in words (a sheet field by its label)."""
    from web.assessments.sheet import FIELDS as SHEET_FIELDS
    from web.stations.expert_inputs import TASK_FLAGS

    if key.startswith("fields."):
        f = SHEET_FIELDS.get(key.removeprefix("fields."))
        if f is not None:
            return _(f.label)
    if key in FIELDS:
        return _(FIELDS[key])
    if key in TASK_FLAGS:
        return _(TASK_FLAGS[key])
    if key in ANGLE_WORDS:
        return _(ANGLE_WORDS[key])
    # A reference by id ("station_id") names the record's kind, in words where known.
    return _(key.removeprefix("fields.").replace("_id", "").replace("_", " ").replace(".", " "))


_ERASED_AS = re.compile(r"^the personal data of worker (?P<pseudonym>\S+) \(a new pseudonym\): ")
_PSEUDONYMISED = re.compile(
    r"pseudonymised; (?P<sessions>\d+) sessions? with their recordings and (?P<sheets>\d+) "
    r"sheets? kept under the pseudonym, notes and file names cleared$"
)
_DELETED = re.compile(
    r"deleted (?P<sessions>\d+) sessions?, (?P<recordings>\d+) recordings?, (?P<analyses>\d+) "
    r"analys[ie]s and (?P<drafts>\d+) draft sheets?, and the body facts"
    r"(?:; (?P<finals>\d+) signed-off sheets? kept as (?:a document|documents) of record under the "
    r"pseudonym "
    r"\(their (?P<kept>\d+) sessions? without recordings\)|; the worker record deleted)$"
)


#: The stored summaries (English, the record's name when it was written) and their words:
#: each pattern's groups are the user's data or numbers, shown as they are, except
#: ``what`` (a summary itself), ``role``, ``status`` and ``kind`` (words).
_SUMMARIES: tuple[tuple[re.Pattern[str], str], ...] = (
    (re.compile(r"^sheet for session (?P<id>\d+)$"), N_("sheet for session %(id)s")),
    (
        re.compile(r"^sheet (?P<id>\d+) \(revision (?P<rev>\d+)\) of session (?P<sid>\d+)$"),
        N_("sheet %(id)s (revision %(rev)s) of session %(sid)s"),
    ),
    (re.compile(r"^revision of (?P<what>.+)$"), N_("revision of %(what)s")),
    (
        re.compile(r"^(?P<file>.+) of worker (?P<code>\S+) at (?P<station>.+)$"),
        N_("%(file)s of worker %(code)s at %(station)s"),
    ),
    (
        re.compile(r"^registration of (?P<n>\d+) sensors?$"),
        N_("registration of %(n)s sensors"),
    ),
    (
        re.compile(r"^analysis of session (?P<id>\d+): (?P<status>\w+)$"),
        N_("analysis of session %(id)s: %(status)s"),
    ),
    (re.compile(r"^lifts marked in session (?P<id>\d+)$"), N_("lifts marked in session %(id)s")),
    (re.compile(r"^task marks of session (?P<id>\d+)$"), N_("task marks of session %(id)s")),
    (
        re.compile(r"^segment lengths of worker (?P<code>\S+) measured from session (?P<id>\d+)$"),
        N_("segment lengths of worker %(code)s measured from session %(id)s"),
    ),
    (re.compile(r"^worker (?P<code>\S+)$"), N_("worker %(code)s")),
    (re.compile(r"^user (?P<name>\S+) \((?P<role>\w+)\)$"), N_("user %(name)s (%(role)s)")),
    (
        re.compile(r"^(?P<kind>user|address) (?P<key>'.*') locked after (?P<n>\d+) failed logins$"),
        N_("%(kind)s %(key)s locked after %(n)s failed logins"),
    ),
    (
        re.compile(
            r"^(?P<kind>user|address) (?P<key>'.*') unlocked after (?P<n>\d+) failed logins$"
        ),
        N_("%(kind)s %(key)s unlocked after %(n)s failed logins"),
    ),
    (
        re.compile(r"^population (?P<name>.+) \((?P<source>.+)\)$"),
        N_("population %(name)s (%(source)s)"),
    ),
    (re.compile(r"^station (?P<label>.+)$"), N_("station %(label)s")),
)
_SUMMARY_WORDS = {"what", "role", "status", "kind"}
#: Words of the summaries above (a throttled login is a user name or an address).
SUMMARY_WORDS: tuple[str, ...] = (N_("address"), N_("(login throttle)"))


def summary_words(summary: str) -> str:
    """A stored summary in the reader's language where its form is known (names, codes and
    numbers as stored), else as it is."""
    for pattern, message in _SUMMARIES:
        m = pattern.match(summary)
        if m:
            args = {
                k: (summary_words(v) if k == "what" else _(v)) if k in _SUMMARY_WORDS else v
                for k, v in m.groupdict().items()
            }
            return _(message) % args
    return summary


def erasure_sentence(e: AuditEntry) -> str | None:
    """A worker's erasure in the reader's language, naming the pseudonym (never the erased
    code) and what was pseudonymised, deleted and kept, from the stored summary
    (``web.workers.erasure.Erasure.sentence``); ``None`` for a summary of another form."""
    head = _ERASED_AS.match(e.summary or "")
    if head is None:
        return None
    rest = (e.summary or "")[head.end() :]
    args: dict[str, str] = {"user": e.username, "pseudonym": head["pseudonym"]}
    m = _PSEUDONYMISED.match(rest)
    if m:
        return _(
            "%(user)s pseudonymised the personal data of worker %(pseudonym)s (a new "
            "pseudonym): kept under the pseudonym: sessions with their recordings %(sessions)s, "
            "sheets %(sheets)s; notes and file names cleared."
        ) % (args | m.groupdict())
    m = _DELETED.match(rest)
    if m:
        text = _(
            "%(user)s deleted the personal data of worker %(pseudonym)s (a new pseudonym): "
            "sessions %(sessions)s, recordings %(recordings)s, analyses %(analyses)s, draft "
            "sheets %(drafts)s and the body facts"
        ) % (args | m.groupdict())
        if m["finals"] is not None:
            text += _(
                "; kept as documents of record under the pseudonym: signed-off sheets "
                "%(finals)s (their sessions %(kept)s without recordings)"
            ) % {"finals": m["finals"], "kept": m["kept"]}
        else:
            text += _("; the worker record deleted")
        return text + "."
    return None


def sentence(e: AuditEntry) -> str:
    """``eva changed sheet 3 (revision 1) of session 2.`` (in English the stored summary
    names the record; in another language its kind and number; a worker's erasure names
    the pseudonym and what happened, in every language)."""
    if e.action == "erase" and current() != DEFAULT:
        erased = erasure_sentence(e)
        if erased is not None:
            return erased
    named = f"{_(ENTITIES.get(e.entity, e.entity))} {e.entity_id or ''}".strip()
    what = (e.summary or named) if current() == DEFAULT else named
    user = _(e.username) if e.username == "(login throttle)" else e.username
    template = SENTENCES.get(e.action)
    if template is None:
        return _(OTHER) % {"user": user, "action": e.action, "what": what}
    return _(template) % {"user": user, "what": what}


def change_lines(e: AuditEntry) -> list[str]:
    """One line per change: ``Station: Roof antenna → Roof antenna (rebuilt)``."""
    lines = []
    for key, pair in (e.changes or {}).items():
        old, new = [*pair, None, None][:2] if isinstance(pair, list) else (None, pair)
        if e.action == "create":
            lines.append(f"{field_name(key)}: {words(new)}")
        else:
            lines.append(f"{field_name(key)}: {words(old)} → {words(new)}")
    return lines
