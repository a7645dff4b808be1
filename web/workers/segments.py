"""A worker's segment lengths measured from one of their sessions, on request.

The lengths are those of the skeleton the session's analysis uses (fused when the rig's poses
are known; :func:`web.sessions.playback.playback_of`), measured by
:func:`tracking.body.segments.measure_bone_lengths` (median over the frames where both joints
of a bone are Tracked, with the number of frames and the interquartile range). They are stored
on the worker with provenance ``measured``, the source session and the time, as a versioned,
audited edit; a new measurement replaces the old one.
"""

from __future__ import annotations

from typing import Any

from sqlmodel import Session, col, select

from tracking.body.segments import measure_bone_lengths
from web import crud
from web._columns import jsonable
from web.auth.models import User
from web.db import utcnow
from web.errors import Conflict, Invalid
from web.i18n.catalog import gettext as _
from web.sessions import playback
from web.sessions.models import RecordingSession
from web.settings import Settings
from web.workers.models import Worker

METHOD = (
    "median over the frames where both joints are Tracked; spread = interquartile range "
    "(75th - 25th percentile)"
)


def sessions_of(session: Session, worker_id: int) -> list[RecordingSession]:
    """The worker's sessions, newest first."""
    query = select(RecordingSession).where(RecordingSession.worker_id == worker_id)
    return list(session.exec(query.order_by(col(RecordingSession.id).desc())).all())


def _audited(worker: Worker) -> dict[str, Any]:
    return {
        "segment_lengths_m": worker.segment_lengths_m,
        "segments_session_id": worker.segments_session_id,
        "segments_measured_at": str(worker.segments_measured_at),
    }


def measure(
    session: Session,
    settings: Settings,
    worker: Worker,
    *,
    session_id: int,
    version: int,
    user: User,
) -> Worker:
    """Measure ``worker``'s segment lengths from their session ``session_id`` and store them
    (422 for a session of someone else or none, 409 for an old ``version`` or no bone seen)."""
    if worker.erasure:
        raise Conflict(
            _("worker %(code)s was erased: the record takes no measurements")
            % {"code": worker.code}
        )
    row = session.get(RecordingSession, session_id)
    if row is None:
        raise _bad(f"no session with id {session_id}")
    if row.worker_id != worker.id:
        raise _bad(f"session {session_id} is not a session of worker {worker.code}")
    skeleton = playback.playback_of(session, settings, row).skeleton
    lengths = measure_bone_lengths(skeleton.series)
    if not (lengths.frames > 0).any():
        raise Conflict(
            _("session %(id)s: no bone had both joints tracked in any frame; nothing stored")
            % {"id": session_id}
        )
    now = utcnow()
    bones = lengths.to_dict()
    stats = {
        "provenance": "measured",
        "session_id": row.id,
        "measured_at": now.isoformat(),
        "skeleton": skeleton.description,
        "frames_in_session": lengths.n_frames,
        "method": METHOD,
        "bones": bones,
    }
    apply = {
        "segment_lengths_m": {k: b["length_m"] for k, b in bones.items() if b["length_m"]},
        "segments_measured_at": now,
        "segments_session_id": row.id,
        "segment_stats": jsonable(stats),
    }
    return crud.edit(
        session,
        worker,
        version,
        apply,
        user=user,
        snapshot=_audited,
        summary=f"segment lengths of worker {worker.code} measured from session {row.id}",
        action="measure",
    )


def _bad(msg: str) -> Invalid:
    return Invalid(msg, errors=[{"loc": "session_id", "msg": msg}])
