"""The audit log in sentences: who did what to which record, each change in words.

``{field: [old, new]}`` as stored reads as "RULA grand score (1–7): 7 (derived) → 5
(entered)"; Python values never show (``None`` is "empty", ``False`` "no", a mapping its
items, a list its items).
"""

from __future__ import annotations

from typing import Any

from web.audit.models import AuditEntry

VERBS = {
    "create": "created",
    "update": "changed",
    "delete": "deleted",
    "finalize": "signed off",
    "measure": "measured the segment lengths of",
    "import": "imported",
    "erase": "erased",
}
ENTITIES = {
    "assessment": "sheet",
    "station": "station",
    "worker": "worker",
    "recording_session": "session",
    "rig_registration": "rig registration",
    "app_user": "user",
}


def words(value: Any) -> str:
    """A stored value as a person reads it."""
    if value is None or value == "":
        return "empty"
    if value is True:
        return "yes"
    if value is False:
        return "no"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, dict):
        return "; ".join(f"{field_name(str(k))} {words(v)}" for k, v in value.items()) or "empty"
    if isinstance(value, list | tuple):
        if len(value) == 2 and isinstance(value[1], str) and value[1] in _PROVENANCES:
            return f"{words(value[0])} ({value[1] if value[1] != 'missing' else 'to enter'})"
        return ", ".join(words(v) for v in value) or "none"
    return str(value)


_PROVENANCES = {"measured", "derived", "entered", "default", "missing"}


def field_name(key: str) -> str:
    """A stored field's name in words (a sheet field by its label)."""
    from web.assessments.sheet import FIELDS

    if key.startswith("fields."):
        f = FIELDS.get(key.removeprefix("fields."))
        if f is not None:
            return f.label
    return key.removeprefix("fields.").replace("_id", "").replace("_", " ").replace(".", " ")


def sentence(e: AuditEntry) -> str:
    """``eva changed sheet 3 (revision 1) of session 2.``"""
    verb = VERBS.get(e.action, e.action)
    what = e.summary or f"{ENTITIES.get(e.entity, e.entity)} {e.entity_id or ''}".strip()
    return f"{e.username} {verb} {what}."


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
