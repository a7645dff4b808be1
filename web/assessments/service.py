"""Assessment sheets: make a draft from a session, edit it, sign it off, revise a final one.

A final sheet never changes: edits and sign-off of a final sheet are 409s, and a revision is a
new draft (``revision + 1``, ``revision_of_id`` pointing back) with the old sheet's values.
"""

from __future__ import annotations

from typing import Any

from sqlmodel import Session, col, select

from web import crud
from web.analysis.service import get_analysis
from web.assessments.frozen import freeze
from web.assessments.models import Assessment, Status
from web.assessments.schemas import AssessmentUpdate
from web.assessments.sheet import EDITABLE, FIELDS, initial_fields, with_verdicts
from web.assessments.values import NotAccepted, parse_entered
from web.auth.models import User
from web.db import utcnow
from web.errors import Conflict, Invalid
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.notes import english, msg
from web.sessions.models import RecordingSession
from web.stations.models import Station
from web.stations.service import station_heading
from web.workers.models import Worker

FINAL_NEVER_CHANGES = N_("a final sheet never changes: make a revision of it instead")


def get_assessment(session: Session, assessment_id: int) -> Assessment:
    return crud.get_or_404(session, Assessment, assessment_id, "assessment")


def list_assessments(session: Session) -> list[Assessment]:
    return list(session.exec(select(Assessment).order_by(col(Assessment.id).desc())).all())


def list_for_session(session: Session, session_id: int) -> list[Assessment]:
    query = select(Assessment).where(Assessment.session_id == session_id)
    return list(session.exec(query.order_by(col(Assessment.id))).all())


def snapshot(a: Assessment) -> dict[str, Any]:
    """Audited view: each field's value and provenance, notes, status, sign-off."""
    view: dict[str, Any] = {
        f"fields.{k}": [v["value"], v["provenance"]] for k, v in a.fields.items()
    }
    return view | {"notes": a.notes, "status": a.status, "signed_off_by_id": a.signed_off_by_id}


def context(session: Session, a: Assessment) -> tuple[RecordingSession, Station, Worker]:
    row = crud.get_or_404(session, RecordingSession, a.session_id, "session")
    return (
        row,
        station_heading(session, row.station_id),
        crud.get_or_404(session, Worker, row.worker_id),
    )


def _recording_kept(row: RecordingSession | None) -> None:
    if row is not None and row.erased_at is not None:
        raise Conflict(
            _(
                "session %(id)s's recording and analysis were erased with its worker's "
                "personal data: it takes no new sheets or revisions"
            )
            % {"id": row.id}
        )


def create_assessment(session: Session, row: RecordingSession, *, user: User) -> Assessment:
    _recording_kept(row)
    station = crud.get_or_404(session, Station, row.station_id)
    worker = crud.get_or_404(session, Worker, row.worker_id)
    analysis = get_analysis(session, row.id)  # type: ignore[arg-type]
    result = analysis.result if analysis is not None and analysis.status == "done" else None
    sheet = Assessment(
        session_id=row.id,  # type: ignore[arg-type]
        fields=initial_fields(station, worker, row, result),
        created_by_id=user.id,
    )
    return crud.create(
        session, sheet, user=user, snapshot=snapshot, summary=f"sheet for session {row.id}"
    )


def update_assessment(
    session: Session, a: Assessment, data: AssessmentUpdate, *, user: User
) -> Assessment:
    if a.status == Status.FINAL:
        raise Conflict(_(FINAL_NEVER_CHANGES))
    unknown = sorted(set(data.entered) - set(FIELDS))
    fixed = sorted(set(data.entered) & (set(FIELDS) - EDITABLE))
    errors = [{"loc": f"entered.{k}", "msg": _("no such field on the sheet")} for k in unknown]
    errors += [
        {"loc": f"entered.{k}", "msg": "comes from the records; not editable"} for k in fixed
    ]
    typed: dict[str, Any] = {}
    for key, raw in data.entered.items():
        if key in EDITABLE:
            try:
                typed[key] = parse_entered(FIELDS[key].accepts, raw)
            except NotAccepted as exc:
                errors.append({"loc": f"entered.{key}", "msg": f"{FIELDS[key].label}: {exc}"})
    if errors:
        raise Invalid("; ".join(f"{e['loc']}: {e['msg']}" for e in errors), errors=errors)
    fields = dict(a.fields)
    at = utcnow().isoformat(timespec="seconds")
    for key, value in typed.items():
        before = fields.get(key, {})
        if not _same(before.get("value"), value):
            fields[key] = entered_value(value, before, user, at)
    changes = {"fields": with_verdicts(fields)} | (
        {"notes": data.notes} if data.notes is not None else {}
    )
    return crud.edit(
        session, a, data.version, changes, user=user, snapshot=snapshot, summary=_label(a)
    )


def _same(old: Any, new: Any) -> bool:
    """Whether a posted value is the stored one (the form posts every field; a number shown
    rounded and posted back is the same number)."""
    if isinstance(old, int | float) and isinstance(new, int | float):
        return abs(float(old) - float(new)) <= 1e-9 * max(1.0, abs(float(old)))
    return bool(old == new)


def entered_value(value: Any, before: dict[str, Any], user: User, at: str) -> dict[str, Any]:
    """A value an expert typed: ``entered`` by them at ``at``; ``was`` keeps what the sheet
    had computed (the first value that was not entered), so the sheet can show both."""
    name = user.full_name or user.username
    was = before.get("was") if before.get("provenance") == "entered" else before
    said = N_("entered by %(name)s") if value is not None else N_("cleared by %(name)s")
    note = msg(said, name=name)
    out: dict[str, Any] = {
        "value": value,
        "provenance": "entered",
        "note": english(note),
        "note_msg": note,
        "by": user.username,
        "at": at,
    }
    if was and was.get("value") is not None:
        out["was"] = {k: was.get(k) for k in ("value", "provenance", "note")}
        if was.get("note_msg"):
            out["was"]["note_msg"] = was["note_msg"]
    return out


def finalize(
    session: Session, a: Assessment, version: int, *, user: User, records: dict[str, Any]
) -> Assessment:
    """Sign off: the sheet becomes final, with the signer and the time, and keeps ``records``
    (the page's station, worker, session and analysis now) as its frozen document."""
    if a.status == Status.FINAL:
        raise Conflict(_("this sheet is final already"))
    now = utcnow()
    changes = {
        "status": Status.FINAL,
        "signed_off_by_id": user.id,
        "signed_off_at": now,
        "frozen": freeze(records, signed_at=now),
    }
    return crud.edit(
        session,
        a,
        version,
        changes,
        user=user,
        snapshot=snapshot,
        summary=_label(a),
        action="finalize",
    )


def revise(session: Session, a: Assessment, *, user: User) -> Assessment:
    """A new draft from a final sheet (the old one stays as it is)."""
    if a.status != Status.FINAL:
        raise Conflict(_("only a final sheet is revised; edit this draft itself"))
    _recording_kept(session.get(RecordingSession, a.session_id))
    newer = session.exec(select(Assessment).where(Assessment.revision_of_id == a.id)).first()
    if newer is not None:
        raise Conflict(
            _("this sheet was revised already (sheet %(id)s); revise the newest") % {"id": newer.id}
        )
    draft = Assessment(
        session_id=a.session_id,
        revision=a.revision + 1,
        revision_of_id=a.id,
        fields=dict(a.fields),
        notes=a.notes,
        created_by_id=user.id,
    )
    return crud.create(
        session, draft, user=user, snapshot=snapshot, summary=f"revision of {_label(a)}"
    )


def _label(a: Assessment) -> str:
    return f"sheet {a.id} (revision {a.revision}) of session {a.session_id}"
