"""Stations: list, create, edit (optimistic locking), delete; every change audited."""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import lazyload
from sqlmodel import Session, col, func, select

from web import crud
from web.auth.models import User
from web.errors import Conflict, NotFound
from web.i18n.catalog import gettext as _
from web.stations.models import Station, Task
from web.stations.schemas import StationIn, StationUpdate


def list_stations(session: Session) -> list[Station]:
    query = select(Station).order_by(col(Station.plant), col(Station.line), col(Station.name))
    return list(session.exec(query).all())


def get_station(session: Session, station_id: int) -> Station:
    return crud.get_or_404(session, Station, station_id)


def station_heading(session: Session, station_id: int) -> Station:
    """The station for a session page's or sheet's heading (404 if gone): its tasks are not
    loaded with it (one query less; they would load if touched)."""
    station = session.get(Station, station_id, options=[lazyload(Station.tasks)])  # type: ignore[arg-type]
    if station is None:
        raise NotFound(_("no station with id %(id)s") % {"id": station_id})
    return station


def snapshot(station: Station) -> dict[str, Any]:
    """The station as the audit log shows it (tasks included)."""
    data = station.model_dump(exclude={"id"})
    data["tasks"] = [t.model_dump(exclude={"id", "station_id", "position"}) for t in station.tasks]
    return data


def _fields(data: StationIn) -> dict[str, Any]:
    return data.model_dump(exclude={"tasks", "version", "id"}, mode="json")


def _tasks(data: StationIn) -> list[Task]:
    return [Task(position=i, **t.model_dump(exclude={"id"})) for i, t in enumerate(data.tasks)]


def _check_name_free(session: Session, data: StationIn, own_id: int | None = None) -> None:
    clash = session.exec(
        select(Station).where(
            Station.plant == data.plant, Station.line == data.line, Station.name == data.name
        )
    ).first()
    if clash is not None and clash.id != own_id:
        raise Conflict(
            _("plant '%(plant)s', line '%(line)s' already has a station named '%(name)s'")
            % {"plant": data.plant, "line": data.line, "name": data.name},
            errors=[{"loc": "name", "msg": _("already used on this line")}],
        )


def create_station(session: Session, data: StationIn, *, user: User) -> Station:
    _check_name_free(session, data)
    station = Station(**_fields(data), tasks=_tasks(data))
    return crud.create(session, station, user=user, snapshot=snapshot, summary=_label(station))


def update_station(
    session: Session, station: Station, data: StationUpdate, *, user: User
) -> Station:
    _check_name_free(session, data, own_id=station.id)
    return crud.edit(
        session,
        station,
        data.version,
        {**_fields(data), "tasks": _tasks(data)},
        user=user,
        snapshot=snapshot,
        summary=_label(station),
    )


def session_count(session: Session, station_id: int | None) -> int:
    """How many sessions were recorded at the station (they keep it from being deleted)."""
    from web.sessions.models import RecordingSession

    query = select(func.count()).where(RecordingSession.station_id == station_id)
    return int(session.exec(query).one())


def delete_station(session: Session, station: Station, version: int, *, user: User) -> None:
    crud.remove(session, station, version, user=user, summary=f"station {_label(station)}")


def _label(station: Station) -> str:
    return f"{station.plant} / {station.line} / {station.name}"
