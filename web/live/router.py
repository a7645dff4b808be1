"""``/api/live``: the fused skeletons as server-sent events, and recording from the live view."""

from __future__ import annotations

import asyncio
import json
import time
from collections.abc import AsyncIterator
from datetime import UTC
from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import StreamingResponse
from pydantic import Field
from sqlmodel import Session
from starlette.concurrency import run_in_threadpool

from tracking.body import SensorFrame
from web.deps import LOGGED_IN, CurrentUser, SessionDep, SettingsDep
from web.errors import AppError, Conflict, Invalid
from web.i18n.catalog import gettext as _
from web.live.inputs import LiveStation
from web.live.recorder import LiveRecorder, LiveRecording
from web.live.scores import LiveScorer
from web.rig.link import FusionLink, FusionRefused
from web.rig.router import LinkDep
from web.schemas import MAX_ID, Id, Input, Name
from web.sessions import service as sessions
from web.sessions.models import RecordingSession
from web.sessions.schemas import SessionPublic
from web.stations.models import Station

router = APIRouter(prefix="/api/live", tags=["live"], dependencies=LOGGED_IN)

#: Most events per second on the stream.
MAX_RATE_HZ = 10.0
#: How long one read waits for a new fused frame.
WAIT_S = 1.0


def recorder(request: Request) -> LiveRecorder:
    live: LiveRecorder = request.app.state.live
    return live


def _event(data: dict[str, Any], kind: str | None = None) -> str:
    head = f"event: {kind}\n" if kind else ""
    return f"{head}data: {json.dumps(data, separators=(',', ':'))}\n\n"


def _frame_event(
    frame: SensorFrame,
    scorer: LiveScorer,
    seq: int,
    live: LiveRecorder,
    station: LiveStation | None = None,
) -> dict[str, Any]:
    rec = live.current
    inputs = (station or LiveStation(None, None)).current(rec)
    return {
        "seq": seq,
        "frame": frame.frame_number,
        "timestamp_ns": frame.timestamp_ns,
        "persons": scorer.persons(frame, inputs.station),
        "inputs": inputs.view,
        "recording": rec.view() if rec is not None else {"state": "idle"},
    }


async def live_events(
    link: FusionLink,
    live: LiveRecorder,
    request: Request | None,
    limit: int | None,
    station: LiveStation | None = None,
) -> AsyncIterator[str]:
    """One ``data:`` event per fused frame (at most :data:`MAX_RATE_HZ` a second); a
    ``problem`` event while the fusion service cannot be read (it is tried again every
    second). Scores use ``station``'s task data (the defaults without one)."""
    scorer = LiveScorer()
    after, seq, sent, last = -1, 0, 0, 0.0
    yield ": ergotrack live\n\n"
    while limit is None or sent < limit:
        if request is not None and await request.is_disconnected():
            return
        pause = 1.0 / MAX_RATE_HZ - (time.monotonic() - last)
        if pause > 0:
            await asyncio.sleep(pause)
        try:
            frame = await run_in_threadpool(link.latest_frame, after, WAIT_S)
        except AppError as exc:  # not reachable, or no fused frame yet
            sent += 1
            yield _event({"problem": exc.message}, "problem")
            await asyncio.sleep(1.0)
            continue
        last = time.monotonic()
        if frame is None:
            yield ": waiting\n\n"
            continue
        after = frame.frame_number
        seq += 1
        sent += 1
        data = await run_in_threadpool(_frame_event, frame, scorer, seq, live, station)
        yield _event(data)


@router.get("/stream", response_class=StreamingResponse)
async def stream(
    request: Request,
    link: LinkDep,
    limit: Annotated[int | None, Query(ge=1, le=100_000, description="stop after N events")] = None,
    station_id: Annotated[
        int | None, Query(ge=1, le=MAX_ID, description="score with this station's task data")
    ] = None,
) -> StreamingResponse:
    """``text/event-stream``: per fused frame ``{"seq", "frame", "timestamp_ns", "persons":
    [{"id", "joints", "rula": {"score", "level"}, "reba": {...}}], "inputs", "recording"}``.

    Scores use the task data of the running recording's station, else of ``station_id``
    (422 if there is no such station), else the engine's defaults; ``inputs`` says which
    station, task and load, each value ``entered`` or ``default`` (``web.live.inputs``)."""
    live = recorder(request)
    engine = request.app.state.engine
    if station_id is not None:
        with Session(engine) as session:
            if session.get(Station, station_id) is None:
                msg = _("no station with id %(id)s") % {"id": station_id}
                raise Invalid(msg, errors=[{"loc": "station_id", "msg": msg}])
    return StreamingResponse(
        live_events(link, live, request, limit, LiveStation(engine, station_id)),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"},
    )


class RecordingStart(Input):
    station_id: Id
    worker_id: Id
    notes: str = Field(default="", max_length=10_000)


class MarkStart(Input):
    name: Name


@router.get("/recording")
def recording(request: Request) -> dict[str, Any]:
    """The recording in progress (``{"state": "recording", ...}``) or ``{"state": "idle"}``."""
    rec = recorder(request).current
    return rec.view() if rec is not None else {"state": "idle"}


def start_recording(
    request: Request,
    link: FusionLink,
    session: SessionDep,
    data: RecordingStart,
    user_id: int | None,
) -> dict[str, Any]:
    live = recorder(request)
    if live.current is not None:
        raise Conflict(_("a recording is already running: stop it first"))
    sessions.check_refs(session, data.station_id, data.worker_id)
    link.status()  # 502 when the service cannot be reached
    rec = LiveRecording(data.station_id, data.worker_id, data.notes, user_id, link)
    try:
        newest = link.latest_frame(-1, 0.0)
    except FusionRefused:  # no frame fused yet
        newest = None
    rec.since = newest.frame_number if newest is not None else -1
    return live.start(rec).view()


@router.post("/recording/start", status_code=201)
def start(
    request: Request, link: LinkDep, session: SessionDep, data: RecordingStart, user: CurrentUser
) -> dict[str, Any]:
    """Start recording the fused frames for ``station_id`` and ``worker_id`` (409 while one
    runs, 422 for an unknown station or worker, 502 when the fusion service is not reachable)."""
    return start_recording(request, link, session, data, user.id)


@router.post("/recording/marks", status_code=201)
def mark_start(request: Request, data: MarkStart) -> dict[str, Any]:
    """A task starts now (an open task ends first)."""
    rec = recorder(request).running()
    rec.mark_start(data.name)
    return rec.view()


@router.post("/recording/marks/end")
def mark_end(request: Request) -> dict[str, Any]:
    """The open task ends now (409 when none is open)."""
    rec = recorder(request).running()
    rec.mark_end()
    return rec.view()


@router.post("/recording/stop", response_model=SessionPublic, status_code=201)
def stop(
    request: Request, session: SessionDep, settings: SettingsDep, user: CurrentUser
) -> RecordingSession:
    """Stop; the frames become a new ``live`` session with the task marks, analysed at once
    (409 when no person was fused while recording: nothing is stored)."""
    rec = recorder(request).take()
    recording_, marks = rec.finish()
    if recording_ is None:
        raise Conflict(
            _("no person was fused while recording (%(n)s frames): nothing was stored")
            % {"n": len(rec.frames)}
        )
    stamp = rec.started_at.astimezone(UTC).strftime("%Y%m%d-%H%M%S")
    return sessions.import_live(
        session,
        settings,
        station_id=rec.station_id,
        worker_id=rec.worker_id,
        recording=recording_,
        filename=f"live-{stamp}.etrec",
        marks=marks,
        notes=rec.notes,
        user=user,
    )
