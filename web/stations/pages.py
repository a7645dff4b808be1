"""Station pages: list, detail, new and edit forms (same service as the API)."""

from __future__ import annotations

from typing import Any, get_args

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response
from sqlmodel import Session

from ergonomics.inputs import LoadPattern, RebaCoupling
from web.deps import LOGGED_IN, CurrentUser, SessionDep
from web.forms import FormInvalid, form_fields, parse, version_field
from web.i18n.numbers import form_values
from web.pages import render, submit
from web.stations import service, text
from web.stations.expert_inputs import TASK_FLAGS
from web.stations.models import Station
from web.stations.router import StationDep
from web.stations.schemas import LIFT_FIELDS, POSTURE_ANGLES, StationIn, StationUpdate

pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)

#: The yes/no expert inputs of a task, with their labels.
TASK_FLAG_LABELS = tuple(TASK_FLAGS.items())
#: Empty task rows a form offers below the existing ones.
BLANK_TASK_ROWS = 3


def _values(station: Station | None) -> dict[str, Any]:
    if station is None:
        return {"tasks": [], "target_points": "", "reference_postures": "", "room_transform": ""}
    return {
        **form_values(station.model_dump(exclude={"tasks"})),
        "tasks": [form_values(t.model_dump()) for t in station.tasks],
        "target_points": text.format_points(station.target_points),
        "reference_postures": text.format_postures(station.reference_postures),
        "room_transform": text.format_transform(station.room_transform),
    }


def _input(values: dict[str, Any]) -> dict[str, Any]:
    """Form fields → the API's input (the text editors parsed; their errors on their field)."""
    data = {k: v for k, v in values.items() if v != "" or k in {"description"}}
    errors: dict[str, str] = {}
    parsers = {
        "target_points": text.parse_points,
        "reference_postures": text.parse_postures,
        "room_transform": text.parse_transform,
    }
    for key, parser in parsers.items():
        try:
            data[key] = parser(values.get(key, ""))
        except ValueError as exc:
            errors[key] = str(exc)
    if errors:
        raise FormInvalid(errors)
    data.setdefault("tasks", [])
    return data


def _form(station: Station | None, values: dict[str, Any]) -> dict[str, Any]:
    tasks = values.get("tasks", [])
    rows: list[dict[str, Any]] = [*tasks, *({} for _ in range(BLANK_TASK_ROWS))]
    return {
        "station": station,
        "values": values,
        "task_rows": rows,
        "task_couplings": get_args(RebaCoupling),
        "task_load_patterns": get_args(LoadPattern),
        "task_flags": TASK_FLAG_LABELS,
        "lift_fields": LIFT_FIELDS,
        "posture_angles": POSTURE_ANGLES,
        "errors": {},
    }


@pages.get("/stations", response_class=HTMLResponse)
async def station_list(request: Request, session: SessionDep) -> Response:
    return render(request, "stations/list.html", {"stations": service.list_stations(session)})


@pages.get("/stations/new", response_class=HTMLResponse)
async def station_new(request: Request) -> Response:
    return render(request, "stations/form.html", _form(None, _values(None)))


@pages.post("/stations", response_class=HTMLResponse)
async def station_create(request: Request, session: SessionDep, user: CurrentUser) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        station = service.create_station(session, parse(StationIn, _input(values)), user=user)
        return f"/stations/{station.id}"

    return submit(request, "stations/form.html", _form(None, values), action)


@pages.get("/stations/{station_id}", response_class=HTMLResponse)
async def station_detail(request: Request, station: StationDep) -> Response:
    return render(
        request,
        "stations/detail.html",
        {"station": station, "task_flags": TASK_FLAG_LABELS, "lift_fields": LIFT_FIELDS},
    )


@pages.get("/stations/{station_id}/edit", response_class=HTMLResponse)
async def station_edit(request: Request, station: StationDep) -> Response:
    return render(request, "stations/form.html", _form(station, _values(station)))


@pages.post("/stations/{station_id}/edit", response_class=HTMLResponse)
async def station_update(
    request: Request, station: StationDep, session: SessionDep, user: CurrentUser
) -> Response:
    values = form_fields(await request.form())

    def action() -> str:
        data = parse(StationUpdate, _input(values))
        service.update_station(session, station, data, user=user)
        return f"/stations/{station.id}"

    return submit(request, "stations/form.html", _form(station, values), action)


def _delete_context(session: Session, station: Station) -> dict[str, Any]:
    return {"station": station, "sessions": service.session_count(session, station.id)}


@pages.get("/stations/{station_id}/delete", response_class=HTMLResponse)
async def station_delete_review(
    request: Request, station: StationDep, session: SessionDep
) -> Response:
    """The confirmation step: what deleting the station removes, before it is removed."""
    return render(request, "stations/delete.html", _delete_context(session, station))


@pages.post("/stations/{station_id}/delete", response_class=HTMLResponse)
async def station_delete(
    request: Request, station: StationDep, session: SessionDep, user: CurrentUser
) -> Response:
    form = await request.form()

    def action() -> str:
        service.delete_station(session, station, version_field(form), user=user)
        return "/stations"

    return submit(request, "stations/delete.html", _delete_context(session, station), action)
