"""Lifts marked in a session's recording: for each lift task of the station (a load of more
than ``LIFT_MIN_KG``), the instants of the lift's origin and destination, marked by an expert
on the playback timeline where the hand trajectory shows no lift (or the wrong one).

The analysis then reads the NIOSH geometry (H, V, A) from the tracked hands at those instants
(``ergonomics.screening.lifting.screen_lift``, "entered instants"), before the geometry
entered with the task on the station form and before a lift detected in the trajectory. Each
mark keeps who marked it and when; an unchanged mark keeps them when others change.
"""

from __future__ import annotations

from typing import Any

from sqlmodel import Session

from web import crud
from web.analysis.engine import LIFT_MIN_KG
from web.analysis.models import SessionAnalysis
from web.auth.models import User
from web.db import utcnow
from web.errors import Invalid
from web.i18n.catalog import gettext as _
from web.sessions import service
from web.sessions.models import RecordingSession
from web.sessions.schemas import LiftMarksUpdate
from web.settings import Settings
from web.stations.models import Station

#: What the audit log keeps of a mark (who and when are the audit entry's own).
AUDITED = ("task", "origin_s", "destination_s")


def lift_tasks(station: Station) -> list[str]:
    """The station's tasks that are lifts (their load is more than ``LIFT_MIN_KG``)."""
    return [t.name for t in station.tasks if t.load_kg > LIFT_MIN_KG]


def _check(data: LiftMarksUpdate, row: RecordingSession, station: Station) -> None:
    errors: list[dict[str, str]] = []
    known, seen = set(lift_tasks(station)), set()
    for i, m in enumerate(data.lifts):
        if m.task not in known:
            msg = _(
                "'%(task)s' is not a lift of this station (its tasks over %(kg)s kg: %(tasks)s)"
            ) % {
                "task": m.task,
                "kg": f"{LIFT_MIN_KG:g}",
                "tasks": ", ".join(sorted(known)) or _("none"),
            }
            errors.append({"loc": f"lifts.{i}.task", "msg": msg})
        elif m.task in seen:
            msg = _("'%(task)s' is marked twice: one lift per task") % {"task": m.task}
            errors.append({"loc": f"lifts.{i}.task", "msg": msg})
        seen.add(m.task)
        if m.destination_s > row.duration_s + 0.5:
            msg = _("the destination (%(t)s s) lies after the recording's end (%(end)s s)") % {
                "t": f"{m.destination_s:g}",
                "end": f"{row.duration_s:.1f}",
            }
            errors.append({"loc": f"lifts.{i}.destination_s", "msg": msg})
    if errors:
        raise Invalid("; ".join(f"{e['loc']}: {e['msg']}" for e in errors), errors=errors)


def set_lift_marks(
    session: Session,
    settings: Settings,
    row: RecordingSession,
    data: LiftMarksUpdate,
    *,
    user: User,
) -> SessionAnalysis:
    """Replace the session's marked lifts (validated, versioned, audited) and analyse again."""
    service.not_frozen(session, row)
    station = crud.get_or_404(session, Station, row.station_id)
    _check(data, row, station)
    before = {str(m["task"]): m for m in row.lift_marks}
    at = utcnow().isoformat(timespec="seconds")
    marks: list[dict[str, Any]] = []
    for m in data.lifts:
        new = {"task": m.task, "origin_s": m.origin_s, "destination_s": m.destination_s}
        old = before.get(m.task)
        if old is not None and all(old.get(k) == new[k] for k in AUDITED):
            marks.append(old)  # unchanged: who marked it and when stay
        else:
            marks.append(
                new | {"by": user.username, "by_name": user.full_name or user.username, "at": at}
            )
    crud.edit(
        session,
        row,
        data.version,
        {"lift_marks": marks},
        user=user,
        snapshot=lambda r: {"lift_marks": [{k: m.get(k) for k in AUDITED} for m in r.lift_marks]},
        summary=f"lifts marked in session {row.id}",
    )
    return service.reanalyse(session, settings, row, user=user)
