"""Rig pages: sensors and the registration wizard (live progress by ``/static/rig.js``)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response
from sqlmodel import Session

from web.auth.roles import OWNS_RIG
from web.deps import LOGGED_IN, SessionDep
from web.errors import AppError
from web.forms import form_fields, parse
from web.i18n.catalog import gettext as _
from web.pages import render, submit
from web.rig import service
from web.rig.link import FusionLink
from web.rig.router import RegistrationDep, RegistrationStart, RigOwner, fusion_link
from web.rig.service_words import registration_words, rejected_words

pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


def _rig(request: Request, session: Session) -> dict[str, Any]:
    link: FusionLink | None = request.app.state.fusion
    ctx: dict[str, Any] = {"link": link, "status": None, "wizard": None, "problem": None}
    if link is not None:
        try:
            ctx["status"] = link.status()
            ctx["wizard"] = registration_words(link.registration())
        except AppError as exc:
            ctx["problem"] = exc.message
    rows = service.history(session)
    ctx["history"] = rows
    ctx["current"] = rows[0] if rows else None
    ctx["current_view"] = (
        service.top_view(rows[0].extrinsics, _("Registration %(id)s (in use)") % {"id": rows[0].id})
        if rows
        else None
    )
    ctx["owns_rig"] = OWNS_RIG
    ctx["rejected_words"] = rejected_words
    ctx["pairs"] = service.pair_rows(rows[0].extrinsics) if rows else []
    return ctx


@pages.get("/rig", response_class=HTMLResponse)
def rig(request: Request, session: SessionDep) -> Response:
    return render(request, "rig/index.html", _rig(request, session) | {"values": {}, "errors": {}})


@pages.post("/rig/registration", response_class=HTMLResponse)
async def start(request: Request, session: SessionDep, user: RigOwner) -> Response:
    values = form_fields(await request.form())
    ctx = _rig(request, session) | {"values": values}

    def action() -> str:
        link = fusion_link(request)
        link.start_registration(
            parse(RegistrationStart, {"seconds": values.get("seconds")}).seconds
        )
        return "/rig"

    return submit(request, "rig/index.html", ctx, action)


@pages.post("/rig/registration/accept", response_class=HTMLResponse)
def accept(request: Request, session: SessionDep, user: RigOwner) -> Response:
    ctx: dict[str, Any] = _rig(request, session) | {"values": {}}

    def action() -> str:
        row = service.accept(session, fusion_link(request), user=user)
        return f"/rig/registrations/{row.id}"

    return submit(request, "rig/index.html", ctx, action)


@pages.get("/rig/registrations/{registration_id}", response_class=HTMLResponse)
def registration(request: Request, r: RegistrationDep) -> Response:
    ctx = {
        "r": r,
        "view": service.top_view(r.extrinsics, _("Registration %(id)s") % {"id": r.id}),
        "pairs": service.pair_rows(r.extrinsics),
        "labels": service.quality_labels(r.extrinsics),
    }
    return render(request, "rig/registration.html", ctx)
