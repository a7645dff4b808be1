"""``/api/sessions``: import a recording file as a session, list and read sessions."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, Path, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from starlette.concurrency import run_in_threadpool

from tracking.recording import read_recording
from web.analysis import service as views
from web.analysis.drawn import analysis_for_view
from web.analysis.models import SessionAnalysis
from web.analysis.service import get_analysis
from web.deps import LOGGED_IN, CurrentUser, SessionDep, SettingsDep
from web.errors import Invalid, NotFound
from web.etags import revalidated
from web.i18n.catalog import gettext as _
from web.schemas import MAX_ID, Page, PathId
from web.sessions import lifts, playback, service
from web.sessions.models import RecordingSession
from web.sessions.schemas import AnalysisPublic, LiftMarksUpdate, SessionPublic, TaskMarksUpdate
from web.sessions.upload import stream_form

router = APIRouter(prefix="/api/sessions", tags=["sessions"], dependencies=LOGGED_IN)


async def valid_session(session_id: PathId, session: SessionDep) -> RecordingSession:
    return service.get_session(session, session_id)


SessionRowDep = Annotated[RecordingSession, Depends(valid_session)]


@router.get("", response_model=Page[SessionPublic])
async def list_sessions(
    session: SessionDep,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
    offset: Annotated[int, Query(ge=0, le=MAX_ID)] = 0,
) -> Page[SessionPublic]:
    """Newest first; ``count`` is the number of all sessions."""
    rows, total = service.list_sessions(session, limit=limit, offset=offset)
    return Page(data=[SessionPublic.model_validate(r) for r in rows], count=total)


class ImportFields(BaseModel):
    """The import form's fields beside its ``file`` (multipart/form-data)."""

    model_config = ConfigDict(extra="forbid")

    station_id: int = Field(ge=1, le=MAX_ID)
    worker_id: int = Field(ge=1, le=MAX_ID)
    notes: str = Field(default="", max_length=10_000)


def _import_body() -> dict[str, Any]:
    """The OpenAPI request body of an import (read by :func:`stream_form`, not by FastAPI)."""
    schema = ImportFields.model_json_schema()
    schema["properties"]["file"] = {
        "type": "string",
        "format": "binary",
        "description": "an .etrec recording",
    }
    schema["required"] = [*schema.get("required", []), "file"]
    schema["additionalProperties"] = False
    return {
        "requestBody": {
            "required": True,
            "content": {"multipart/form-data": {"schema": schema}},
        }
    }


def import_fields(values: dict[str, str]) -> ImportFields:
    """The form's fields checked like a body (a 422 in the app's error shape)."""
    try:
        return ImportFields.model_validate({k: v for k, v in values.items() if k != "csrf_token"})
    except ValidationError as exc:
        raise RequestValidationError(
            [{**e, "loc": ("body", *e["loc"])} for e in exc.errors()]
        ) from None


@router.post("", response_model=SessionPublic, status_code=201, openapi_extra=_import_body())
async def import_session(
    request: Request, session: SessionDep, settings: SettingsDep, user: CurrentUser
) -> RecordingSession:
    """Import a recording; a damaged or unreadable file is a 422 and stores nothing. The file
    is streamed to its place as it arrives and refused (413) once past the import limit."""
    form = await stream_form(
        request, settings.recordings_dir, max_file_bytes=settings.upload_max_mb << 20
    )
    received = form.file
    try:
        if received is None:
            raise Invalid(
                _("no recording: send it as the form's 'file'"),
                errors=[{"loc": "body.file", "msg": "Field required"}],
            )
        fields = import_fields(form.fields)
        return await run_in_threadpool(
            service.import_recording,
            session,
            settings,
            station_id=fields.station_id,
            worker_id=fields.worker_id,
            filename=received.filename or "upload.etrec",
            upload=received,
            notes=fields.notes,
            user=user,
        )
    finally:
        if received is not None:
            received.path.unlink(missing_ok=True)


@router.get("/{session_id}", response_model=SessionPublic)
async def read_session(row: SessionRowDep) -> RecordingSession:
    return row


async def analysis_of(session: SessionDep, row: SessionRowDep) -> SessionAnalysis:
    found = get_analysis(session, row.id)  # type: ignore[arg-type]
    if found is None:
        raise NotFound(
            _("session %(id)s has no analysis yet: POST .../analysis runs it") % {"id": row.id}
        )
    return found


AnalysisDep = Annotated[SessionAnalysis, Depends(analysis_of)]


@router.get("/{session_id}/analysis", response_model=AnalysisPublic)
async def read_analysis(a: AnalysisDep) -> SessionAnalysis:
    """The stored analysis: result (every method, critical intervals, reach, lifts, EAWS),
    the skeleton it used, and the key frames."""
    return a


@router.post("/{session_id}/analysis", response_model=AnalysisPublic)
def run_analysis(
    row: SessionRowDep, session: SessionDep, settings: SettingsDep, user: CurrentUser
) -> SessionAnalysis:
    """Analyse again from the stored recording (409 once a sheet of the session is final)."""
    return service.reanalyse(session, settings, row, user=user)


@router.put("/{session_id}/lift-marks", response_model=AnalysisPublic)
def set_lift_marks(
    row: SessionRowDep,
    data: LiftMarksUpdate,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> SessionAnalysis:
    """Replace the lifts marked in the recording (``[{"task", "origin_s", "destination_s"}]``,
    one per lift task of the station, versioned, audited) and analyse again: NIOSH reads the
    hands at those instants (422 for a task that is not a lift of the station, a destination
    before its origin or after the recording's end)."""
    return lifts.set_lift_marks(session, settings, row, data, user=user)


@router.put("/{session_id}/task-marks", response_model=AnalysisPublic)
def set_task_marks(
    row: SessionRowDep,
    data: TaskMarksUpdate,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> SessionAnalysis:
    """Replace the task windows (versioned) and analyse again."""
    return service.set_task_marks(session, settings, row, data, user=user)


@router.get("/{session_id}/plots/{name}.svg", response_class=Response)
async def plot(
    name: str, request: Request, row: SessionRowDep, session: SessionDep, settings: SettingsDep
) -> Response:
    """``tracking`` (share of tracked joints per camera), ``angles`` or ``scores`` over time.
    With an ``ETag``: a browser that has this drawing gets 304 (``If-None-Match``)."""
    if name not in views.PLOTS:
        raise NotFound(f"no plot {name!r}; plots: {', '.join(views.PLOTS)}")
    found = analysis_for_view(session, row.id)  # type: ignore[arg-type]
    if found is None and name == "tracking":
        svg = views.recording_tracking_svg(
            row, lambda: read_recording(service.stored_path(settings, row))
        )
    elif found is None or (found[0].status != "done" and name != "tracking"):
        raise NotFound(f"session {row.id} is not analysed: no {name} plot")
    else:
        svg = views.drawn_plot(name, *found)
    return revalidated(request, svg, "image/svg+xml")


@router.get("/{session_id}/key-frames/{index}.svg", response_class=Response)
async def key_frame(
    index: Annotated[int, Path(ge=0, le=10_000)],
    request: Request,
    row: SessionRowDep,
    session: SessionDep,
) -> Response:
    """Key frame ``index`` (0-based, as listed in the analysis) drawn from the side and front.
    With an ``ETag``, as the plots."""
    found = analysis_for_view(session, row.id)  # type: ignore[arg-type]
    if found is None:
        raise NotFound(
            _("session %(id)s has no analysis yet: POST .../analysis runs it") % {"id": row.id}
        )
    frames = views.drawn_key_frames(*found)
    if not 0 <= index < len(frames):
        raise NotFound(f"no key frame {index}; this analysis has {len(frames)}")
    return revalidated(request, frames[index]["svg"], "image/svg+xml")


@router.get("/{session_id}/frames")
def playback_frames(
    row: SessionRowDep,
    session: SessionDep,
    settings: SettingsDep,
    start_s: Annotated[
        float, Query(ge=0, le=86_400, allow_inf_nan=False, description="from (s)")
    ] = 0.0,
    stop_s: Annotated[
        float | None, Query(gt=0, le=86_400, allow_inf_nan=False, description="to (s)")
    ] = None,
    step: Annotated[int, Query(ge=1, le=10_000, description="every step-th frame")] = 1,
) -> dict[str, Any]:
    """The analysed skeleton for playback: joint positions per frame (metres, world frame or
    the camera's floor frame, y up), ``t_s`` from its first frame (the plots' time axis) and
    ``timestamp_ns``; every ``step``-th frame from ``start_s`` to ``stop_s``, at most
    5000 a request (422 beyond, or for a window outside the recording)."""
    pb = playback.playback_of(session, settings, row)
    return playback.frames(pb, start_s=start_s, stop_s=stop_s, step=step)
