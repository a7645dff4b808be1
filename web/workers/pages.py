"""Worker pages: list, detail, new and edit forms."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response
from sqlmodel import Session, col, select

from web.audit.models import AuditEntry
from web.audit.sentences import sentence
from web.deps import LOGGED_IN, AdminUser, CurrentUser, SessionDep, SettingsDep
from web.forms import FormInvalid, form_fields, parse
from web.i18n.catalog import gettext as _
from web.pages import redirect, render, submit
from web.workers import erasure, segments, service
from web.workers.models import Worker
from web.workers.router import WorkerDep
from web.workers.schemas import ErasureIn, SegmentMeasure, WorkerIn, WorkerUpdate

pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


def _form(worker: Worker | None, values: dict[str, Any]) -> dict[str, Any]:
    return {"worker": worker, "values": values, "errors": {}}


@pages.get("/workers", response_class=HTMLResponse)
async def worker_list(request: Request, session: SessionDep) -> Response:
    ctx: dict[str, Any] = {
        "workers": service.list_workers(session),
        "erased": None,
        "sentence": sentence,
    }
    pseudonym = request.query_params.get("erased", "")
    if pseudonym.startswith("erased-"):  # after an erasure that deleted the record
        query = select(AuditEntry).where(
            AuditEntry.action == "erase",
            col(AuditEntry.summary).contains(pseudonym, autoescape=True),
        )
        ctx["erased"] = session.exec(query.order_by(col(AuditEntry.id).desc())).first()
    return render(request, "workers/list.html", ctx)


@pages.get("/workers/new", response_class=HTMLResponse)
async def worker_new(request: Request) -> Response:
    return render(request, "workers/form.html", _form(None, {}))


@pages.post("/workers", response_class=HTMLResponse)
async def worker_create(request: Request, session: SessionDep, user: CurrentUser) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        worker = service.create_worker(session, parse(WorkerIn, values), user=user)
        return f"/workers/{worker.id}"

    return submit(request, "workers/form.html", _form(None, values), action)


def _detail(session: Session, worker: Worker) -> dict[str, Any]:
    return {
        "worker": worker,
        "erasure_entry": _erasure_entry(session, worker.id) if worker.erasure else None,
        "sentence": sentence,
        "sessions": segments.sessions_of(session, worker.id),  # type: ignore[arg-type]
        "values": {},
        "errors": {},
    }


@pages.get("/workers/{worker_id}", response_class=HTMLResponse)
async def worker_detail(request: Request, worker: WorkerDep, session: SessionDep) -> Response:
    return render(request, "workers/detail.html", _detail(session, worker))


@pages.post("/workers/{worker_id}/segments", response_class=HTMLResponse)
async def worker_measure(
    request: Request,
    worker: WorkerDep,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        data = parse(SegmentMeasure, values)
        segments.measure(
            session, settings, worker, session_id=data.session_id, version=data.version, user=user
        )
        return f"/workers/{worker.id}"

    return submit(
        request, "workers/detail.html", _detail(session, worker) | {"values": values}, action
    )


@pages.get("/workers/{worker_id}/edit", response_class=HTMLResponse)
async def worker_edit(request: Request, worker: WorkerDep) -> Response:
    return render(request, "workers/form.html", _form(worker, worker.model_dump()))


@pages.post("/workers/{worker_id}/edit", response_class=HTMLResponse)
async def worker_update(
    request: Request, worker: WorkerDep, session: SessionDep, user: CurrentUser
) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        service.update_worker(session, worker, parse(WorkerUpdate, values), user=user)
        return f"/workers/{worker.id}"

    return submit(request, "workers/form.html", _form(worker, values), action)


def _erasure_entry(session: Session, worker_id: int | None) -> AuditEntry | None:
    """The audit entry of the worker's erasure (its sentence says what was erased)."""
    query = select(AuditEntry).where(
        AuditEntry.entity == "worker",
        AuditEntry.entity_id == worker_id,
        AuditEntry.action == "erase",
    )
    return session.exec(query.order_by(col(AuditEntry.id).desc())).first()


def _erase_context(session: Session, worker: Worker, values: dict[str, Any]) -> dict[str, Any]:
    return {"worker": worker, "plan": erasure.plan(session, worker), "values": values, "errors": {}}


@pages.get("/workers/{worker_id}/erase", response_class=HTMLResponse)
def worker_erase_review(
    request: Request, worker: WorkerDep, session: SessionDep, user: AdminUser
) -> Response:
    """The confirmation step: what erasing will do, both ways, before anything happens."""
    if worker.erasure:
        return redirect(f"/workers/{worker.id}")
    return render(request, "workers/erase.html", _erase_context(session, worker, {}))


@pages.post("/workers/{worker_id}/erase", response_class=HTMLResponse)
async def worker_erase(
    request: Request,
    worker: WorkerDep,
    session: SessionDep,
    settings: SettingsDep,
    user: AdminUser,
) -> Response:
    values = form_fields(await request.form())
    ctx = _erase_context(session, worker, values)
    worker_id, code = worker.id, worker.code

    def action() -> str:
        errors = {}
        if values.get("mode") not in erasure.MODES:
            errors["mode"] = _("choose to pseudonymise or to delete")
        if values.get("confirm_code", "") != code:
            errors["confirm_code"] = _("type the code %(code)s exactly as shown") % {"code": code}
        if errors:
            raise FormInvalid(errors)
        data = parse(ErasureIn, {k: values.get(k) for k in ("mode", "version", "token")})
        result = erasure.erase(
            session,
            settings,
            worker,
            mode=data.mode,
            version=data.version,
            token=data.token,
            user=user,
        )
        if result.worker_deleted:
            return f"/workers?erased={result.pseudonym}"
        return f"/workers/{worker_id}"

    return submit(request, "workers/erase.html", ctx, action)
