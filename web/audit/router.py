"""The audit log, for admins: ``/api/audit`` and the ``/audit`` page."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import HTMLResponse, Response

from web.audit.sentences import change_lines, sentence, summary_words
from web.audit.service import entries
from web.deps import LOGGED_IN, AdminUser, SessionDep
from web.pages import render
from web.schemas import MAX_ID, Output, Page

api = APIRouter(prefix="/api/audit", tags=["audit"], dependencies=LOGGED_IN)
pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


class AuditPublic(Output):
    id: int
    at: datetime
    username: str
    action: str
    entity: str
    entity_id: int | None
    summary: str
    changes: dict[str, Any]


@api.get("", response_model=Page[AuditPublic])
def audit_log(
    session: SessionDep,
    _admin: AdminUser,
    entity: Annotated[str | None, Query(max_length=32)] = None,
    entity_id: Annotated[int | None, Query(ge=1, le=MAX_ID)] = None,
) -> Page[AuditPublic]:
    rows = entries(session, entity=entity, entity_id=entity_id)
    return Page(data=[AuditPublic.model_validate(r) for r in rows], count=len(rows))


@pages.get("/audit", response_class=HTMLResponse)
def audit_page(
    request: Request,
    session: SessionDep,
    _admin: AdminUser,
    entity: Annotated[str | None, Query(max_length=32)] = None,
    entity_id: Annotated[int | None, Query(ge=1, le=MAX_ID)] = None,
) -> Response:
    rows = entries(session, entity=entity, entity_id=entity_id)
    ctx = {
        "entries": rows,
        "entity": entity,
        "sentence": sentence,
        "change_lines": change_lines,
        "summary_words": summary_words,
    }
    return render(request, "audit.html", ctx)
