"""Importing a recording file as a session: all or nothing.

The upload is written to a temporary file in the recordings folder as it arrives
(:mod:`web.sessions.upload`), read completely with
:func:`tracking.recording.read_recording`, and only then moved to
``<recordings dir>/<sha256>.etrec`` and entered in the database. A damaged or unreadable file
(:class:`~tracking.errors.RecordingError`) is a 422 and leaves neither a file nor a row.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from pathlib import Path
from typing import IO, Any

from sqlalchemy.orm import defer
from sqlmodel import Session, col, func, select

from tracking.errors import DamagedRecordingError, RecordingError
from tracking.recording import Recording, read_recording, summarize, write_recording
from web import crud
from web._columns import jsonable
from web.analysis import service as analysis_service
from web.analysis.engine import tracked_share
from web.analysis.models import SessionAnalysis
from web.assessments.models import Assessment, Status
from web.auth.models import User
from web.errors import Conflict, Invalid, TooLarge
from web.i18n.catalog import gettext as _
from web.rig import service as rig_service
from web.sessions.models import RecordingSession
from web.sessions.schemas import TaskMarksUpdate
from web.sessions.upload import ReceivedFile
from web.settings import Settings
from web.stations.models import Station
from web.workers.models import Worker

_CHUNK = 1 << 20


#: Not shown in session lists: left unloaded by ``list_sessions(brief=True)`` (the summary is
#: about a kilobyte of JSON a row); reading one then raises instead of a query per row.
_NOT_LISTED = ("summary", "task_marks", "notes")


def list_sessions(
    session: Session, *, limit: int | None = None, offset: int = 0, brief: bool = False
) -> tuple[list[RecordingSession], int]:
    """Newest first, ``limit`` from ``offset``; and how many there are in all. ``brief``: the
    rows without their summary, task marks and notes (for list pages)."""
    query = select(RecordingSession).order_by(col(RecordingSession.id).desc()).offset(offset)
    if brief:
        query = query.options(
            *(defer(getattr(RecordingSession, c), raiseload=True) for c in _NOT_LISTED)
        )
    rows = list(session.exec(query.limit(limit) if limit is not None else query).all())
    total = session.exec(select(func.count()).select_from(RecordingSession)).one()
    return rows, int(total)


def get_session(session: Session, session_id: int) -> RecordingSession:
    return crud.get_or_404(session, RecordingSession, session_id, "session")


def stored_path(settings: Settings, row: RecordingSession) -> Path:
    return settings.recordings_dir / f"{row.file_sha256}.etrec"


def _refers(session: Session, station_id: int, worker_id: int) -> tuple[Station, Worker]:
    station, worker = session.get(Station, station_id), session.get(Worker, worker_id)
    errors = []
    if station is None:
        errors.append({"loc": "station_id", "msg": f"no station with id {station_id}"})
    if worker is None:
        errors.append({"loc": "worker_id", "msg": f"no worker with id {worker_id}"})
    if errors:
        raise Invalid("; ".join(e["msg"] for e in errors), errors=errors)
    assert station is not None and worker is not None
    if worker.erasure:
        message = _("worker %(code)s was erased: the record takes no new sessions") % {
            "code": worker.code
        }
        raise Invalid(message, errors=[{"loc": "worker_id", "msg": message}])
    return station, worker


def _receive(upload: IO[bytes], folder: Path, limit: int) -> tuple[Path, str, int]:
    """Copy the upload to a temporary file in ``folder``: (path, sha256, size)."""
    digest, size = hashlib.sha256(), 0
    fd, name = tempfile.mkstemp(prefix=".upload-", suffix=".tmp", dir=folder)
    path = Path(name)
    try:
        with os.fdopen(fd, "wb") as out:
            while chunk := upload.read(_CHUNK):
                size += len(chunk)
                if size > limit:
                    raise TooLarge(
                        _("the file is larger than the import limit of %(mib)s MiB")
                        % {"mib": limit >> 20},
                        errors=[{"loc": "file", "msg": _("too large")}],
                    )
                digest.update(chunk)
                out.write(chunk)
    except BaseException:
        path.unlink(missing_ok=True)
        raise
    return path, digest.hexdigest(), size


def _read(path: Path, filename: str) -> Recording:
    try:
        return read_recording(path)
    except DamagedRecordingError as exc:
        message = _("%(file)s is damaged at byte %(offset)s: %(why)s; nothing was imported") % {
            "file": filename,
            "offset": exc.offset,
            "why": exc.reason,
        }
    except RecordingError as exc:
        message = (
            _("%(file)s is not a readable recording at byte %(offset)s: %(why)s")
            if exc.offset is not None
            else _("%(file)s is not a readable recording: %(why)s")
        ) % {"file": filename, "offset": exc.offset, "why": exc.reason}
    raise Invalid(message, errors=[{"loc": "file", "msg": message}])


def import_recording(
    session: Session,
    settings: Settings,
    *,
    station_id: int,
    worker_id: int,
    filename: str,
    upload: IO[bytes] | ReceivedFile,
    notes: str,
    user: User,
) -> RecordingSession:
    """Store the uploaded recording as a new session, or raise and store nothing; then analyse
    it (an analysis that fails is stored as failed, the session stays). ``upload``: a file to
    copy, or one already received (:func:`~web.sessions.upload.stream_form`), which is moved
    into place or deleted."""
    row, recording = _store(
        session,
        settings,
        station_id=station_id,
        worker_id=worker_id,
        filename=filename,
        upload=upload,
        notes=notes,
        user=user,
    )
    analyse(session, settings, row, recording, user=user)
    return row


def import_live(
    session: Session,
    settings: Settings,
    *,
    station_id: int,
    worker_id: int,
    recording: Recording,
    filename: str,
    marks: list[dict[str, Any]],
    notes: str,
    user: User,
) -> RecordingSession:
    """A recording made in the live view: written as a file and stored through the same path
    as an upload (read back completely, all or nothing), with its task marks; then analysed."""
    folder = settings.recordings_dir
    folder.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=".live-", suffix=".etrec", dir=folder)
    os.close(fd)
    path = Path(name)
    try:
        write_recording(path, recording)
        with path.open("rb") as upload:
            row, stored = _store(
                session,
                settings,
                station_id=station_id,
                worker_id=worker_id,
                filename=filename,
                upload=upload,
                notes=notes,
                user=user,
                source="live",
                task_marks=marks,
            )
    finally:
        path.unlink(missing_ok=True)
    analyse(session, settings, row, stored, user=user)
    return row


def check_refs(session: Session, station_id: int, worker_id: int) -> tuple[Station, Worker]:
    """The station and the worker, or a 422 naming the one that does not exist."""
    return _refers(session, station_id, worker_id)


def analyse(
    session: Session,
    settings: Settings,
    row: RecordingSession,
    recording: Recording,
    *,
    user: User,
) -> SessionAnalysis:
    """Analyse the session's recording and store the result (see ``web.analysis``)."""
    poses = rig_service.poses_for(session, recording.streams)
    return analysis_service.analyse_session(
        session,
        row,
        user=user,
        recording=recording,
        recordings_dir=settings.recordings_dir,
        poses=poses,
    )


def reanalyse(
    session: Session, settings: Settings, row: RecordingSession, *, user: User
) -> SessionAnalysis:
    """Analyse again from the stored file (after the station or the task marks changed)."""
    not_frozen(session, row)
    not_erased(row)
    return analyse(session, settings, row, read_recording(stored_path(settings, row)), user=user)


def not_erased(row: RecordingSession) -> None:
    """A session whose recording was erased (its worker's erasure) has nothing to analyse."""
    if row.erased_at is not None:
        raise Conflict(
            _(
                "session %(id)s's recording was erased with its worker's personal data; it is "
                "kept only for the signed-off sheets that stand on it"
            )
            % {"id": row.id}
        )


def not_frozen(session: Session, row: RecordingSession) -> None:
    """A final sheet shows this analysis (plots, key frames): then it never changes."""
    final = session.exec(
        select(Assessment.id).where(
            Assessment.session_id == row.id, Assessment.status == Status.FINAL
        )
    ).first()
    if final is not None:
        raise Conflict(
            _(
                "sheet %(id)s of this session is final and shows its analysis: the analysis "
                "and the task marks no longer change (import the recording again for a new "
                "session)"
            )
            % {"id": final}
        )


def set_task_marks(
    session: Session,
    settings: Settings,
    row: RecordingSession,
    data: TaskMarksUpdate,
    *,
    user: User,
) -> SessionAnalysis:
    """Replace the session's task marks (versioned, audited) and analyse it again."""
    not_frozen(session, row)
    marks = [m.model_dump() for m in data.marks]
    crud.edit(
        session,
        row,
        data.version,
        {"task_marks": marks},
        user=user,
        snapshot=lambda r: {"task_marks": r.task_marks},
        summary=f"task marks of session {row.id}",
    )
    return reanalyse(session, settings, row, user=user)


def _store(
    session: Session,
    settings: Settings,
    *,
    station_id: int,
    worker_id: int,
    filename: str,
    upload: IO[bytes] | ReceivedFile,
    notes: str,
    user: User,
    source: str = "import",
    task_marks: list[dict[str, Any]] | None = None,
) -> tuple[RecordingSession, Recording]:
    folder = settings.recordings_dir
    if isinstance(upload, ReceivedFile):
        tmp, sha, size = upload.path, upload.sha256, upload.size
    else:
        _refers(session, station_id, worker_id)  # before copying anything
        folder.mkdir(parents=True, exist_ok=True)
        tmp, sha, size = _receive(upload, folder, settings.upload_max_mb << 20)
    final = folder / f"{sha}.etrec"
    created_file = False
    try:
        station, worker = _refers(session, station_id, worker_id)
        if size == 0:
            raise Invalid(_("the file is empty"), errors=[{"loc": "file", "msg": _("empty file")}])
        recording = _read(tmp, filename)
        facts = summarize(recording)
        if not final.exists():
            os.replace(tmp, final)
            created_file = True
        row = RecordingSession(
            station_id=station_id,
            worker_id=worker_id,
            source=source,
            original_filename=filename[:255],
            file_sha256=sha,
            file_size=size,
            duration_s=_finite(facts.duration_s),
            n_sensors=len(facts.sensors),
            n_frames=sum(s.frames for s in facts.sensors),
            summary=jsonable(facts.to_dict()),
            notes=notes,
            task_marks=task_marks or [],
            created_by_id=user.id,
        )
        summary = f"{filename} of worker {worker.code} at {station.name}"
        return crud.create(
            session, row, user=user, snapshot=_audit_view, summary=summary
        ), recording
    except BaseException:
        if created_file:
            final.unlink(missing_ok=True)
        raise
    finally:
        tmp.unlink(missing_ok=True)


def _finite(value: float) -> float:
    return value if math.isfinite(value) else 0.0


def _audit_view(row: RecordingSession) -> dict[str, Any]:
    return row.model_dump(include={"station_id", "worker_id", "source", "original_filename"})


def tracking_plot(recording: Recording) -> str:
    """SVG: per sensor, the share of joints tracked (not inferred) per body frame over time."""
    return analysis_service.tracking_chart(tracked_share(recording))
