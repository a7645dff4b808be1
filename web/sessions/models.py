"""Sessions: a recording of one worker at one station (imported file or, later, live)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

import sqlalchemy as sa
from sqlmodel import Field, SQLModel

from web._columns import created_at, json_column, optional_time, version_column


class RecordingSession(SQLModel, table=True):
    __tablename__ = "recording_session"
    __table_args__ = (sa.CheckConstraint("source IN ('import', 'live')", name="source"),)

    id: int | None = Field(default=None, primary_key=True)
    station_id: int = Field(foreign_key="station.id", ondelete="RESTRICT", index=True)
    worker_id: int = Field(foreign_key="worker.id", ondelete="RESTRICT", index=True)
    source: str = Field(max_length=8)
    original_filename: str = Field(default="", max_length=255)
    #: The stored file, ``<recordings dir>/<sha256>.etrec``.
    file_sha256: str = Field(max_length=64)
    file_size: int
    duration_s: float
    n_sensors: int
    n_frames: int
    #: ``tracking.recording.summarize(recording).to_dict()``.
    summary: dict[str, Any] = json_column(default=dict)
    notes: str = Field(default="", sa_type=sa.Text)
    #: Task windows marked live or afterwards: ``[{"name", "start_s", "end_s"}]``.
    task_marks: list[dict[str, Any]] = Field(
        default_factory=list, sa_type=sa.JSON, sa_column_kwargs={"server_default": "[]"}
    )
    #: Lifts marked in the recording (NIOSH origin and destination instants, seconds on the
    #: task marks' time axis), one per lift task of the station: ``[{"task", "origin_s",
    #: "destination_s", "by", "by_name", "at"}]`` (``web.sessions.lifts``).
    lift_marks: list[dict[str, Any]] = Field(
        default_factory=list, sa_type=sa.JSON, sa_column_kwargs={"server_default": "[]"}
    )
    created_by_id: int | None = Field(default=None, foreign_key="app_user.id", ondelete="SET NULL")
    #: When the worker's erasure removed the recording; the row stays only because a
    #: signed-off sheet stands on it (``web.workers.erasure``).
    erased_at: datetime | None = optional_time()
    version: int = version_column()
    created_at: datetime = created_at()
