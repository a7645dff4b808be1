"""Workers: pseudonymous code and the body facts the assessment needs (personal data)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

import sqlalchemy as sa
from sqlmodel import Field, SQLModel

from web._columns import created_at, json_column, optional_time, updated_at, version_column


class Worker(SQLModel, table=True):
    __tablename__ = "worker"
    __table_args__ = (
        sa.CheckConstraint("sex IN ('female', 'male')", name="sex"),
        sa.CheckConstraint("erasure IN ('', 'pseudonymised', 'deleted')", name="erasure"),
    )

    id: int | None = Field(default=None, primary_key=True)
    code: str = Field(max_length=32, unique=True)
    #: Body facts; ``None`` only once the worker is erased (``erasure == "deleted"``).
    stature_mm: int | None = Field(default=None, nullable=True)
    mass_kg: float | None = Field(default=None, nullable=True)
    sex: str | None = Field(default=None, max_length=8, nullable=True)
    notes: str = Field(default="", sa_type=sa.Text)
    #: Segment lengths in metres, measured from tracking on request (``None`` until then).
    segment_lengths_m: dict[str, float] | None = json_column(nullable=True)
    segments_measured_at: datetime | None = optional_time()
    #: The session the segment lengths were measured from (provenance ``measured``).
    segments_session_id: int | None = Field(default=None, nullable=True)
    #: Per bone ``{"length_m", "frames", "spread_m"}`` and how it was measured
    #: (``web.workers.segments.measure``).
    segment_stats: dict[str, Any] | None = json_column(nullable=True)
    #: Body dimensions and the population they are read against
    #: (``web.workers.anthropometry``); ``None`` until entered.
    anthropometry: dict[str, Any] | None = json_column(nullable=True)
    #: ``""``; ``"pseudonymised"`` or ``"deleted"`` once erased (``web.workers.erasure``).
    erasure: str = Field(default="", max_length=16, sa_column_kwargs={"server_default": ""})
    erased_at: datetime | None = optional_time()
    version: int = version_column()
    created_at: datetime = created_at()
    updated_at: datetime = updated_at()
