"""Session output (input is a multipart upload, see the router)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import Field, model_validator

from web.i18n.catalog import gettext as _
from web.i18n.numbers import written
from web.schemas import Input, Name, Output, Versioned


class SessionPublic(Output):
    id: int
    station_id: int
    worker_id: int
    source: str
    original_filename: str
    file_sha256: str
    file_size: int
    duration_s: float
    n_sensors: int
    n_frames: int
    summary: dict[str, Any]
    notes: str
    task_marks: list[dict[str, Any]]
    lift_marks: list[dict[str, Any]]
    version: int
    created_at: datetime


class TaskMarkIn(Input):
    """A task's window in the session (seconds from the recording's start)."""

    name: Name
    start_s: float = Field(ge=0, le=86_400)
    end_s: float = Field(gt=0, le=86_400)

    @model_validator(mode="after")
    def _ordered(self) -> TaskMarkIn:
        if self.end_s <= self.start_s:
            raise ValueError(
                _("end_s (%(end)s) must be after start_s (%(start)s)")
                % {"end": written(str(self.end_s)), "start": written(str(self.start_s))}
            )
        return self


class TaskMarksUpdate(Input, Versioned):
    marks: list[TaskMarkIn] = Field(max_length=500)


class LiftMarkIn(Input):
    """A lift in the session: its station task and the instants of its origin and destination
    (seconds on the task windows' time axis)."""

    task: Name
    origin_s: float = Field(ge=0, le=86_400)
    destination_s: float = Field(gt=0, le=86_400)

    @model_validator(mode="after")
    def _ordered(self) -> LiftMarkIn:
        if self.destination_s <= self.origin_s:
            raise ValueError(
                f"the destination ({self.destination_s} s) must come after the origin "
                f"({self.origin_s} s)"
            )
        return self


class LiftMarksUpdate(Input, Versioned):
    lifts: list[LiftMarkIn] = Field(max_length=100)


class AnalysisPublic(Output):
    session_id: int
    status: str
    error: str
    skeleton: str
    station_version: int
    result: dict[str, Any]
    key_frames: list[dict[str, Any]]
    created_at: datetime
