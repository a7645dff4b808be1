"""Session pages: list, import form, review."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response
from sqlmodel import Session, select
from starlette.datastructures import FormData

from tracking.recording import read_recording
from web.analysis import service as analysis_views
from web.assessments import service as assessments
from web.deps import LOGGED_IN, CurrentUser, SessionDep, SettingsDep
from web.errors import Invalid
from web.forms import form_fields, parse
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.pages import render, submit
from web.schemas import MAX_ID
from web.sessions import lifts, playback, service
from web.sessions.models import RecordingSession
from web.sessions.router import SessionRowDep
from web.sessions.schemas import LiftMarksUpdate, TaskMarksUpdate
from web.sessions.upload import stream_form
from web.settings import Settings
from web.stations.models import Station
from web.stations.service import list_stations, station_heading
from web.workers.models import Worker
from web.workers.service import list_workers

pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)
#: Sessions per list page.
PAGE_SIZE = 50


def _form(session: Session, values: dict[str, Any]) -> dict[str, Any]:
    return {
        "stations": list_stations(session),
        "workers": [w for w in list_workers(session) if not w.erasure],
        "values": values,
        "errors": {},
    }


#: What an import form asks to choose.
CHOOSE = {"station": N_("choose a station"), "worker": N_("choose a worker")}


def _id(values: dict[str, Any], key: str, what: str) -> int:
    raw = str(values.get(key, ""))
    if not raw.isdigit() or len(raw) > 10 or int(raw) > MAX_ID:
        message = _(CHOOSE[what])
        raise Invalid(message, errors=[{"loc": key, "msg": message}])
    return int(raw)


@pages.get("/sessions", response_class=HTMLResponse)
async def session_list(request: Request, session: SessionDep) -> Response:
    # Names only: the list shows no more of them (stations' tasks would be a query more).
    stations = {s.id: s for s in session.execute(select(Station.id, Station.name))}
    workers = {w.id: w for w in session.execute(select(Worker.id, Worker.code))}
    raw = request.query_params.get("page", "1")
    page = int(raw) if raw.isdigit() and int(raw) > 0 else 1
    rows, total = service.list_sessions(
        session, limit=PAGE_SIZE, offset=(page - 1) * PAGE_SIZE, brief=True
    )
    ctx = {
        "sessions": rows,
        "stations": stations,
        "workers": workers,
        "page": page,
        "pages": max(1, -(-total // PAGE_SIZE)),
        "total": total,
    }
    return render(request, "sessions/list.html", ctx)


@pages.get("/sessions/new", response_class=HTMLResponse)
def session_new(request: Request, session: SessionDep) -> Response:
    return render(request, "sessions/new.html", _form(session, {}))


@pages.post("/sessions", response_class=HTMLResponse)
async def session_import(
    request: Request, session: SessionDep, settings: SettingsDep, user: CurrentUser
) -> Response:
    # Streamed to its place as it arrives (never spooled whole); a refusal while it arrives
    # (too large, not a form, a wrong CSRF token) is the error page.
    form = await stream_form(
        request, settings.recordings_dir, max_file_bytes=settings.upload_max_mb << 20
    )
    values = form_fields(FormData(form.fields))
    received = form.file

    def action() -> str:
        if received is None or not received.filename:
            raise Invalid(
                _("choose a recording file"), errors=[{"loc": "file", "msg": _("no file")}]
            )
        row = service.import_recording(
            session,
            settings,
            station_id=_id(values, "station_id", "station"),
            worker_id=_id(values, "worker_id", "worker"),
            filename=received.filename,
            upload=received,
            notes=values.get("notes", ""),
            user=user,
        )
        return f"/sessions/{row.id}"

    try:
        return submit(request, "sessions/new.html", _form(session, values), action)
    finally:
        if received is not None:
            received.path.unlink(missing_ok=True)


@pages.get("/sessions/{session_id}", response_class=HTMLResponse)
async def session_detail(
    request: Request, row: SessionRowDep, session: SessionDep, settings: SettingsDep
) -> Response:
    return render(request, "sessions/detail.html", _detail(session, settings, row))


def _detail(session: Session, settings: Settings, row: RecordingSession) -> dict[str, Any]:
    if row.erased_at is not None:  # only the signed-off sheets that stand on it remain
        views: dict[str, Any] = {"analysis": None, "plots": [], "key_frames": [], "critical": []}
    else:
        views = analysis_views.page_context(
            session, row, lambda: read_recording(service.stored_path(settings, row))
        )
    station = station_heading(session, row.station_id)
    marked = {str(m["task"]): m for m in row.lift_marks}
    return {
        "row": row,
        "station": station,
        "lifts": [(t, marked.get(t, {})) for t in lifts.lift_tasks(station)],
        "worker": session.get(Worker, row.worker_id),
        "sheets": assessments.list_for_session(session, row.id),  # type: ignore[arg-type]
        "max_frames": playback.MAX_FRAMES,  # the player's request size
        **views,
    }


@pages.post("/sessions/{session_id}/task-marks", response_class=HTMLResponse)
async def session_task_marks(
    request: Request,
    row: SessionRowDep,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Response:
    """The task windows from the session page's form (times in seconds; :func:`parse` reads a
    decimal comma), then the analysis again: for imported sessions as for live ones."""
    values = form_fields(await request.form())
    data = {"version": values.get("version"), "marks": values.get("marks", [])}
    ctx = _detail(session, settings, row) | {"values": values}

    def action() -> str:
        service.set_task_marks(session, settings, row, parse(TaskMarksUpdate, data), user=user)
        return f"/sessions/{row.id}"

    return submit(request, "sessions/detail.html", ctx, action)


@pages.post("/sessions/{session_id}/lifts", response_class=HTMLResponse)
async def session_lift_marks(
    request: Request,
    row: SessionRowDep,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Response:
    """The lifts' origin and destination instants from the session page's form (one row per
    lift task of the station; a row left empty is not marked; :func:`parse` reads a decimal
    comma), then the analysis again."""
    values = form_fields(await request.form())
    rows = [m for m in values.get("lifts", []) if m.get("origin_s") or m.get("destination_s")]
    data = {"version": values.get("version"), "lifts": rows}
    ctx = _detail(session, settings, row) | {"lift_values": values}

    def action() -> str:
        lifts.set_lift_marks(session, settings, row, parse(LiftMarksUpdate, data), user=user)
        return f"/sessions/{row.id}"

    return submit(request, "sessions/detail.html", ctx, action)


@pages.post("/sessions/{session_id}/analysis", response_class=HTMLResponse)
def session_analyse(
    request: Request,
    row: SessionRowDep,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Response:
    def action() -> str:
        service.reanalyse(session, settings, row, user=user)
        return f"/sessions/{row.id}"

    return submit(request, "sessions/detail.html", _detail(session, settings, row), action)
