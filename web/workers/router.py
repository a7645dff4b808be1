"""``/api/workers``: the JSON API of workers (personal data: every route needs a login)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Query, Response

from web.deps import LOGGED_IN, AdminUser, CurrentUser, SessionDep, SettingsDep
from web.schemas import MAX_ID, Page, PathId, check_same_id
from web.workers import erasure, segments, service
from web.workers.models import Worker
from web.workers.schemas import (
    ErasureIn,
    ErasurePlanPublic,
    ErasurePublic,
    SegmentMeasure,
    WorkerIn,
    WorkerPublic,
    WorkerUpdate,
)

router = APIRouter(prefix="/api/workers", tags=["workers"], dependencies=LOGGED_IN)


async def valid_worker(worker_id: PathId, session: SessionDep) -> Worker:
    return service.get_worker(session, worker_id)


WorkerDep = Annotated[Worker, Depends(valid_worker)]


@router.get("", response_model=Page[WorkerPublic])
async def list_workers(session: SessionDep) -> Page[WorkerPublic]:
    rows = service.list_workers(session)
    return Page(data=[WorkerPublic.model_validate(r) for r in rows], count=len(rows))


@router.post("", response_model=WorkerPublic, status_code=201)
def create_worker(data: WorkerIn, session: SessionDep, user: CurrentUser) -> Worker:
    return service.create_worker(session, data, user=user)


@router.get("/{worker_id}", response_model=WorkerPublic)
async def read_worker(worker: WorkerDep) -> Worker:
    return worker


@router.put("/{worker_id}", response_model=WorkerPublic)
def update_worker(
    worker: WorkerDep, data: WorkerUpdate, session: SessionDep, user: CurrentUser
) -> Worker:
    check_same_id(data.id, worker.id, "worker")
    return service.update_worker(session, worker, data, user=user)


@router.delete("/{worker_id}", status_code=204)
def delete_worker(
    worker: WorkerDep,
    session: SessionDep,
    settings: SettingsDep,
    user: AdminUser,
    version: Annotated[int, Query(ge=1, le=MAX_ID, description="the version being deleted")],
) -> Response:
    """Delete a worker without sessions (one with sessions: 409, see ``.../erasure``)."""
    service.delete_worker(session, settings, worker, version, user=user)
    return Response(status_code=204)


def plan_public(p: erasure.Plan) -> ErasurePlanPublic:
    return ErasurePlanPublic(
        worker_id=p.worker_id,
        version=p.version,
        token=p.token,
        sessions=list(p.sessions),
        recordings=len(p.recordings),
        shared_recordings=len(p.shared_recordings),
        analyses=p.analyses,
        drafts=list(p.drafts),
        finals=list(p.finals),
        anchored=list(p.anchored),
    )


@router.get("/{worker_id}/erasure", response_model=ErasurePlanPublic)
def erasure_plan(worker: WorkerDep, session: SessionDep, user: AdminUser) -> ErasurePlanPublic:
    """What erasing the worker would touch; send its ``token`` back to erase (admins)."""
    return plan_public(erasure.plan(session, worker))


@router.post("/{worker_id}/erasure", response_model=ErasurePublic)
def erase_worker(
    worker: WorkerDep,
    data: ErasureIn,
    session: SessionDep,
    settings: SettingsDep,
    user: AdminUser,
) -> ErasurePublic:
    """Pseudonymise or delete the worker's personal data and recordings (see
    ``web.workers.erasure``); 409 when the data changed since the plan was read."""
    r = erasure.erase(
        session, settings, worker, mode=data.mode, version=data.version, token=data.token, user=user
    )
    return ErasurePublic(**vars(r), summary=r.sentence())


@router.post("/{worker_id}/segments", response_model=WorkerPublic)
def measure_segments(
    worker: WorkerDep,
    data: SegmentMeasure,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Worker:
    """Measure the segment lengths from the worker's session ``session_id`` (median per bone
    over the frames where both joints are Tracked, with frames used and spread), stored with
    provenance ``measured`` (422: not this worker's session; 409: an older ``version``)."""
    return segments.measure(
        session, settings, worker, session_id=data.session_id, version=data.version, user=user
    )
