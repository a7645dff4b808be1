"""Erasing a worker's personal data: pseudonymised or deleted, as the user chooses.

What happens is first shown (:func:`plan`: how many sessions, recordings, analyses and sheets)
and done only for the plan that was shown (its ``token``; anything added since is a 409). A
pseudonymised worker can later be deleted; a deleted one is erased for good.

* **Pseudonymise**: the worker's code becomes a fresh random pseudonym (``erased-…``) that
  nothing links to the person; notes and the sessions' free text (file names, notes) are
  cleared. The body facts, recordings, analyses and sheets stay under the pseudonym, so the
  station's assessments keep what they rest on.
* **Delete**: every session of the worker, its recording file (unless another worker's session
  holds the same file), its analysed skeleton file, its analysis and draft sheets are
  deleted; the worker's body facts, anthropometry, segment lengths and notes too.

Signed-off sheets are documents of record (the employer's risk assessment must be kept, e.g.
ArbSchG §6): in both modes they stay, with everything they showed at sign-off (scores, plots,
the body facts the scores rest on) except who the worker was: their code becomes the
pseudonym and the file name and notes are cleared, in the sheet and in its frozen document.
The session a signed-off sheet stands on stays as a row without its recording
(``erased_at``), and so does the worker, as the pseudonym without body facts.

The audit log keeps no personal data of the erased worker either: its entries about the worker
lose their old values, the code becomes the pseudonym in every summary, and one entry says in
a sentence what the erasure did. Files are removed after the database commit, so a failed
commit loses no recording the database still refers to.
"""

from __future__ import annotations

import hashlib
import json
import logging
import re
import secrets
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import sqlalchemy as sa
from sqlmodel import Session, col, select

from web import crud
from web.analysis import skeleton_file
from web.analysis.models import SessionAnalysis
from web.assessments.models import Assessment, Status
from web.audit.models import AuditEntry
from web.audit.service import record
from web.auth.models import User
from web.db import claim_version, utcnow
from web.errors import Conflict
from web.i18n.catalog import gettext as _
from web.sessions.models import RecordingSession
from web.settings import Settings
from web.workers.models import Worker

log = logging.getLogger(__name__)

Mode = Literal["pseudonymise", "delete"]
MODES: tuple[Mode, ...] = ("pseudonymise", "delete")
#: ``Worker.erasure`` after each mode.
ERASURE: dict[Mode, str] = {"pseudonymise": "pseudonymised", "delete": "deleted"}


@dataclass(frozen=True)
class Plan:
    """What erasing one worker touches, counted for the confirmation page."""

    worker_id: int
    sessions: tuple[int, ...]
    #: Recording files only this worker's sessions hold (removed when deleting).
    recordings: tuple[str, ...]
    #: Recording files another worker's session holds too (kept).
    shared_recordings: tuple[str, ...]
    analyses: int
    drafts: tuple[int, ...]
    #: Signed-off sheets, kept as documents of record (under the pseudonym).
    finals: tuple[int, ...]
    #: Sessions a signed-off sheet stands on (kept as rows without their recording).
    anchored: tuple[int, ...]
    version: int

    @property
    def token(self) -> str:
        """A digest of this plan: the erasure runs only for the plan the user saw."""
        data = json.dumps([self.worker_id, self.version, self.sessions, self.drafts, self.finals])
        return hashlib.sha256(data.encode()).hexdigest()[:32]


@dataclass
class Result:
    """What one erasure did."""

    mode: Mode
    pseudonym: str
    sessions_deleted: int = 0
    sessions_kept: int = 0
    recordings_deleted: int = 0
    analyses_deleted: int = 0
    drafts_deleted: int = 0
    finals_kept: int = 0
    drafts_kept: int = 0
    worker_deleted: bool = False
    #: Files the database no longer refers to but that could not be removed (logged).
    files_left: list[str] = field(default_factory=list)

    def sentence(self) -> str:
        """The audit log's summary (``<user> erased <this>.``)."""
        who = f"the personal data of worker {self.pseudonym} (a new pseudonym)"
        if self.mode == "pseudonymise":
            return (
                f"{who}: pseudonymised; {_n(self.sessions_kept, 'session')} with their "
                f"recordings and {_n(self.finals_kept + self.drafts_kept, 'sheet')} kept "
                "under the pseudonym, notes and file names cleared"
            )
        kept = (
            f"; {_n(self.finals_kept, 'signed-off sheet')} kept as "
            f"{'a document' if self.finals_kept == 1 else 'documents'} of record under "
            f"the pseudonym (their {_n(self.sessions_kept, 'session')} without recordings)"
            if self.finals_kept
            else "; the worker record deleted"
        )
        return (
            f"{who}: deleted {_n(self.sessions_deleted + self.sessions_kept, 'session')}, "
            f"{_n(self.recordings_deleted, 'recording')}, {_n(self.analyses_deleted, 'analysis')}"
            f" and {_n(self.drafts_deleted, 'draft sheet')}, and the body facts{kept}"
        )


def _n(count: int, what: str) -> str:
    plural = "analyses" if what == "analysis" else f"{what}s"
    return f"{count} {what if count == 1 else plural}"


def _sessions(session: Session, worker_id: int) -> list[RecordingSession]:
    query = select(RecordingSession).where(RecordingSession.worker_id == worker_id)
    return list(session.exec(query.order_by(col(RecordingSession.id))).all())


def plan(session: Session, worker: Worker) -> Plan:
    """What erasing ``worker`` would touch (nothing is changed)."""
    rows = _sessions(session, worker.id)  # type: ignore[arg-type]
    ids = tuple(r.id for r in rows if r.id is not None)
    sheets = (
        list(session.exec(select(Assessment).where(col(Assessment.session_id).in_(ids))).all())
        if ids
        else []
    )
    finals = tuple(sorted(a.id for a in sheets if a.status == Status.FINAL and a.id))
    drafts = tuple(sorted(a.id for a in sheets if a.status != Status.FINAL and a.id))
    anchored = tuple(sorted({a.session_id for a in sheets if a.status == Status.FINAL}))
    mine = {r.file_sha256 for r in rows if r.erased_at is None}
    shared = set(
        session.exec(
            select(RecordingSession.file_sha256).where(
                col(RecordingSession.file_sha256).in_(mine),
                RecordingSession.worker_id != worker.id,
            )
        ).all()
    )
    analyses = (
        len(
            session.exec(
                select(SessionAnalysis.id).where(col(SessionAnalysis.session_id).in_(ids))
            ).all()
        )
        if ids
        else 0
    )
    return Plan(
        worker_id=worker.id,  # type: ignore[arg-type]
        sessions=ids,
        recordings=tuple(sorted(mine - shared)),
        shared_recordings=tuple(sorted(shared)),
        analyses=analyses,
        drafts=drafts,
        finals=finals,
        anchored=anchored,
        version=worker.version,
    )


def new_pseudonym(session: Session) -> str:
    """A random code nobody can link to the person (``erased-`` and 8 hex digits)."""
    while True:
        code = f"erased-{secrets.token_hex(4)}"
        if session.exec(select(Worker.id).where(Worker.code == code)).first() is None:
            return code


def erase(
    session: Session,
    settings: Settings,
    worker: Worker,
    *,
    mode: Mode,
    version: int,
    token: str,
    user: User,
) -> Result:
    """Erase ``worker`` as ``mode`` says, if ``token`` is still the current :func:`plan`'s
    (409 otherwise, or when the worker was erased already); audited in one transaction."""
    if worker.erasure == ERASURE["delete"] or (worker.erasure and mode == "pseudonymise"):
        raise Conflict(
            _("worker %(code)s was erased already (%(how)s)")
            % {"code": worker.code, "how": _(str(worker.erasure))}
        )
    now_plan = plan(session, worker)
    if token != now_plan.token or version != worker.version:
        raise Conflict(
            _(
                "the worker's data changed since the erasure was reviewed (a new session, "
                "sheet or edit); review what will happen again"
            )
        )
    worker.version = claim_version(session, Worker, worker.id, version)  # type: ignore[arg-type]
    old_code = worker.code
    pseudonym = new_pseudonym(session)
    result = Result(mode=mode, pseudonym=pseudonym)
    rows = _sessions(session, worker.id)  # type: ignore[arg-type]
    filenames = {r.original_filename for r in rows if r.original_filename}
    anchored = set(now_plan.anchored)
    files: list[Path] = []
    for row in rows:
        if mode == "delete":
            files.append(settings.recordings_dir / skeleton_file.relative_path(row.id))  # type: ignore[arg-type]
            if row.file_sha256 in now_plan.recordings:
                files.append(settings.recordings_dir / f"{row.file_sha256}.etrec")
        _erase_session(session, row, mode=mode, keep=row.id in anchored, result=result)
    result.recordings_deleted = len(now_plan.recordings) if mode == "delete" else 0
    result.finals_kept = len(now_plan.finals)
    _scrub_sheets(session, now_plan.finals, pseudonym)
    if mode == "pseudonymise":
        _scrub_sheets(session, now_plan.drafts, pseudonym)
        result.drafts_kept = len(now_plan.drafts)
    _erase_worker(session, worker, mode=mode, pseudonym=pseudonym, result=result)
    _scrub_audit(
        session,
        worker.id,  # type: ignore[arg-type]
        old_code,
        pseudonym,
        now_plan.sessions,
        now_plan.drafts + now_plan.finals,
        filenames,
    )
    session.flush()
    record(
        session,
        user,
        "erase",
        worker,
        summary=result.sentence(),
        changes={"erasure": [None, ERASURE[mode]]},
    )
    crud.commit(session)
    for path in dict.fromkeys(files):
        try:
            path.unlink(missing_ok=True)
        except OSError as exc:  # the database no longer refers to it: say so, lose nothing
            log.error("erasure: could not remove %s: %s", path, exc)
            result.files_left.append(path.name)
    return result


def _erase_session(
    session: Session, row: RecordingSession, *, mode: Mode, keep: bool, result: Result
) -> None:
    sheets = session.exec(select(Assessment).where(Assessment.session_id == row.id)).all()
    if mode == "pseudonymise":
        row.notes, row.original_filename = "", ""
        session.add(row)
        result.sessions_kept += 1
        return
    for a in sheets:
        if a.status != Status.FINAL:
            session.delete(a)
            result.drafts_deleted += 1
    analysis = session.exec(
        select(SessionAnalysis).where(SessionAnalysis.session_id == row.id)
    ).first()
    if analysis is not None:
        session.delete(analysis)
        result.analyses_deleted += 1
    session.flush()
    if keep:
        row.notes, row.original_filename, row.erased_at = "", "", utcnow()
        session.add(row)
        result.sessions_kept += 1
    else:
        session.delete(row)
        result.sessions_deleted += 1


def _scrub_sheets(session: Session, ids: tuple[int, ...], pseudonym: str) -> None:
    """The worker's code becomes the pseudonym and the file name is cleared, in the sheet's
    fields and (a final sheet) in its frozen document; everything else stays as signed."""
    for sheet_id in ids:
        a = session.get(Assessment, sheet_id)
        if a is None:
            continue
        fields = dict(a.fields)
        if "worker.code" in fields:
            fields["worker.code"] = dict(fields["worker.code"]) | {"value": pseudonym}
        if "session.file" in fields:
            fields["session.file"] = dict(fields["session.file"]) | {"value": ""}
        a.fields = fields
        if a.frozen:
            doc = dict(a.frozen)
            if doc.get("worker"):
                doc["worker"] = dict(doc["worker"]) | {"code": pseudonym, "notes": ""}
            if doc.get("row"):
                doc["row"] = dict(doc["row"]) | {"original_filename": "", "notes": ""}
            a.frozen = doc
        session.add(a)


def _erase_worker(
    session: Session, worker: Worker, *, mode: Mode, pseudonym: str, result: Result
) -> None:
    worker.code, worker.notes = pseudonym, ""
    worker.erasure, worker.erased_at, worker.updated_at = ERASURE[mode], utcnow(), utcnow()
    if mode == "delete":
        worker.stature_mm = worker.mass_kg = worker.sex = None
        worker.anthropometry = worker.segment_lengths_m = worker.segment_stats = None
        worker.segments_measured_at = worker.segments_session_id = None
    session.add(worker)
    session.flush()
    if mode == "delete" and result.sessions_kept == 0:
        session.delete(worker)
        result.worker_deleted = True


def _scrub_audit(
    session: Session,
    worker_id: int,
    old_code: str,
    pseudonym: str,
    session_ids: tuple[int, ...],
    sheet_ids: tuple[int, ...],
    filenames: set[str],
) -> None:
    """The log keeps who did what, not the erased worker's data: the worker's entries lose
    their values; in the entries of their sessions and sheets and in every summary, the code
    becomes the pseudonym, file names and notes are cleared."""
    code = re.compile(rf"(?<![A-Za-z0-9_-]){re.escape(old_code)}(?![A-Za-z0-9_-])")

    def scrub(value: Any) -> Any:
        if isinstance(value, str):
            return "" if value in filenames else code.sub(pseudonym, value)
        if isinstance(value, list):
            return [scrub(v) for v in value]
        if isinstance(value, dict):
            return {k: scrub(v) for k, v in value.items() if k not in _FREE_TEXT}
        return value

    def of(entity: str, ids: tuple[int, ...]) -> Any:
        return sa.and_(
            col(AuditEntry.entity) == entity, col(AuditEntry.entity_id).in_(ids or (-1,))
        )

    query = select(AuditEntry).where(
        sa.or_(
            col(AuditEntry.summary).contains(old_code, autoescape=True),
            of("worker", (worker_id,)),
            of("recording_session", session_ids),
            of("assessment", sheet_ids),
        )
    )
    own = {("recording_session", i) for i in session_ids} | {("assessment", i) for i in sheet_ids}
    for entry in session.exec(query).all():
        entry.summary = code.sub(pseudonym, entry.summary)
        if (entry.entity, entry.entity_id) in own:
            for name in filenames:
                entry.summary = entry.summary.replace(name, "a recording")
        if entry.entity == "worker" and entry.entity_id == worker_id:
            entry.changes = {}
        else:
            entry.changes = scrub(entry.changes or {})
        session.add(entry)


#: Free text of sessions that may name the person: left out of their audit entries.
_FREE_TEXT = frozenset({"original_filename", "notes"})
