"""Workers: list, create, edit (optimistic locking), delete (admins); every change audited."""

from __future__ import annotations

from typing import Any

from sqlmodel import Session, col, select

from web import crud
from web.auth.models import User
from web.errors import Conflict
from web.i18n.catalog import gettext as _
from web.settings import Settings
from web.workers.models import Worker
from web.workers.schemas import WorkerIn, WorkerUpdate


def list_workers(session: Session) -> list[Worker]:
    return list(session.exec(select(Worker).order_by(col(Worker.code))).all())


def get_worker(session: Session, worker_id: int) -> Worker:
    return crud.get_or_404(session, Worker, worker_id)


def snapshot(worker: Worker) -> dict[str, Any]:
    return worker.model_dump(exclude={"id"}, mode="json")


def _check_code_free(session: Session, code: str, own_id: int | None = None) -> None:
    clash = session.exec(select(Worker).where(Worker.code == code)).first()
    if clash is not None and clash.id != own_id:
        raise Conflict(
            _("worker code '%(code)s' is used already") % {"code": code},
            errors=[{"loc": "code", "msg": _("already used by another worker")}],
        )


def create_worker(session: Session, data: WorkerIn, *, user: User) -> Worker:
    _check_code_free(session, data.code)
    worker = Worker(**data.model_dump())
    return crud.create(session, worker, user=user, snapshot=snapshot, summary=f"worker {data.code}")


def check_not_erased(worker: Worker) -> None:
    """An erased worker's record is a pseudonym only: it takes no edits and no new sessions."""
    if worker.erasure:
        raise Conflict(
            _("worker %(code)s was erased (%(how)s): the record takes no edits and no new sessions")
            % {"code": worker.code, "how": _(str(worker.erasure))}
        )


def update_worker(session: Session, worker: Worker, data: WorkerUpdate, *, user: User) -> Worker:
    check_not_erased(worker)
    _check_code_free(session, data.code, own_id=worker.id)
    return crud.edit(
        session,
        worker,
        data.version,
        data.model_dump(exclude={"version", "id"}),
        user=user,
        snapshot=snapshot,
        summary=f"worker {worker.code}",
    )


def delete_worker(
    session: Session, settings: Settings, worker: Worker, version: int, *, user: User
) -> None:
    """Delete a worker without sessions: the erasure's ``delete`` (the audit log keeps no
    personal data of theirs either); one with sessions needs a reviewed erasure (409)."""
    from web.workers import erasure

    p = erasure.plan(session, worker)
    if p.sessions:
        raise Conflict(
            _(
                "worker %(code)s has %(n)s session(s): review the erasure first "
                "(GET /api/workers/%(id)s/erasure) and choose to pseudonymise or delete"
            )
            % {"code": worker.code, "n": len(p.sessions), "id": worker.id},
            errors=[{"loc": "mode", "msg": _("choose pseudonymise or delete")}],
        )
    erasure.erase(
        session, settings, worker, mode="delete", version=version, token=p.token, user=user
    )
