"""``/populations`` (page) and ``/api/populations``: the design populations, and an admin's
import of a licensed table (CSV: ``dimension, sex, P5, P50, P95, source``, millimetres)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Depends, Request
from fastapi.responses import HTMLResponse, Response
from pydantic import Field
from sqlmodel import Session
from starlette.datastructures import UploadFile

from ergonomics.anthropometry import POPULATIONS
from web.deps import LOGGED_IN, AdminUser, SessionDep
from web.i18n import catalog
from web.pages import render, submit, user_language
from web.populations import service
from web.populations.table import COLUMNS, MAX_BYTES
from web.schemas import Input

api = APIRouter(prefix="/api/populations", tags=["populations"], dependencies=LOGGED_IN)
pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


async def synced(session: SessionDep) -> None:
    """A route dependency: the imported populations registered before the route reads a
    worker's anthropometry or analyses (one small query, on the event loop as the login
    lookup: no hand-over to the thread pool for the reads the benchmark times)."""
    service.sync(session)


SYNCED = [Depends(synced)]


class PopulationImport(Input):
    name: str = Field(min_length=3, max_length=200, description="e.g. DIN 33402-2:2020, Germany")
    csv: str = Field(max_length=MAX_BYTES, description="the table: " + ", ".join(COLUMNS))


def listing(session: Session) -> list[dict[str, Any]]:
    service.sync(session)
    rows = {r.key: r for r in service.imported(session)}
    return [
        {
            "key": key,
            "name": pop.name,
            "source": pop.source,
            "imported": key in rows,
            "imported_at": rows[key].imported_at if key in rows else None,
            "sizes": [
                {"label": b.label, "sex": b.sex, "percentile": b.percentile}
                | {
                    d: round(getattr(b, d) * 1000)
                    for d in (
                        "stature_m",
                        "shoulder_height_m",
                        "forward_grip_reach_m",
                        "vertical_grip_reach_m",
                    )
                }
                for b in pop.sizes
            ],
        }
        for key, pop in POPULATIONS.items()
    ]


@api.get("")
def list_populations(session: SessionDep) -> list[dict[str, Any]]:
    """The populations held and imported, with their bodies (mm)."""
    return listing(session)


@api.post("", status_code=201)
def import_population(
    data: PopulationImport, session: SessionDep, user: AdminUser
) -> dict[str, Any]:
    """Import a licensed table (admins; 422 with each problem by row, 409 for a name in use)."""
    row = service.import_table(session, data.name, data.csv.encode(), user=user)
    return {"key": row.key, "name": row.name, "source": row.source}


@pages.get("/populations", response_class=HTMLResponse)
def populations_page(request: Request, session: SessionDep) -> Response:
    return render(request, "populations.html", {"populations": listing(session), "values": {}})


@pages.post("/populations", response_class=HTMLResponse)
async def populations_import(request: Request, session: SessionDep, user: AdminUser) -> Response:
    async with request.form() as form:  # closes the uploaded file's spool
        name = str(form.get("name") or "")
        upload = form.get("file")
        data = await upload.read(MAX_BYTES + 1) if isinstance(upload, UploadFile) else b""
    ctx = {"populations": listing(session), "values": {"name": name}}

    def action() -> str:
        with catalog.speaking(user_language(request)):
            service.import_table(session, name, data, user=user)
        return "/populations"

    return submit(request, "populations.html", ctx, action)
