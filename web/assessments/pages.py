"""Sheet pages: make a sheet from a session, view and edit it, sign it off, revise it."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response

from web.assessments import service
from web.assessments.router import AssessmentDep, SignerUser, sheet_context, signing_context
from web.assessments.schemas import AssessmentUpdate
from web.assessments.sheet import EDITABLE
from web.deps import LOGGED_IN, CurrentUser, SessionDep, SettingsDep
from web.forms import form_fields, parse, version_field
from web.pages import redirect, render, submit
from web.sessions.router import SessionRowDep

pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


@pages.post("/sessions/{session_id}/assessments", response_class=HTMLResponse)
def sheet_create(row: SessionRowDep, session: SessionDep, user: CurrentUser) -> Response:
    sheet = service.create_assessment(session, row, user=user)
    return redirect(f"/assessments/{sheet.id}")


@pages.get("/assessments/{assessment_id}", response_class=HTMLResponse)
async def sheet_page(
    request: Request, a: AssessmentDep, session: SessionDep, settings: SettingsDep
) -> Response:
    ctx: dict[str, Any] = sheet_context(session, settings, a) | {"values": {}, "errors": {}}
    return render(request, "assessments/sheet.html", ctx)


@pages.post("/assessments/{assessment_id}", response_class=HTMLResponse)
async def sheet_save(
    request: Request,
    a: AssessmentDep,
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
) -> Response:
    values = form_fields(await request.form())
    entered = {k.removeprefix("field:"): v for k, v in values.items() if k.startswith("field:")}
    data = {
        "version": values.get("version"),
        "notes": values.get("notes", ""),
        "entered": {k: v for k, v in entered.items() if k in EDITABLE},
    }
    ctx = sheet_context(session, settings, a) | {"values": entered}

    def action() -> str:
        service.update_assessment(session, a, parse(AssessmentUpdate, data), user=user)
        return f"/assessments/{a.id}"

    return submit(request, "assessments/sheet.html", ctx, action)


@pages.post("/assessments/{assessment_id}/finalize", response_class=HTMLResponse)
async def sheet_finalize(
    request: Request,
    a: AssessmentDep,
    session: SessionDep,
    settings: SettingsDep,
    user: SignerUser,
) -> Response:
    version = version_field(await request.form())
    records = signing_context(session, settings, a)
    service.finalize(session, a, version, user=user, records=records)
    return redirect(f"/assessments/{a.id}")


@pages.post("/assessments/{assessment_id}/revise", response_class=HTMLResponse)
def sheet_revise(a: AssessmentDep, session: SessionDep, user: CurrentUser) -> Response:
    draft = service.revise(session, a, user=user)
    return redirect(f"/assessments/{draft.id}")
