"""The stored analysis of one session (the ergonomics engine's result, compacted for pages)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

import sqlalchemy as sa
from sqlmodel import Field, SQLModel

from web._columns import created_at, json_column


class SessionAnalysis(SQLModel, table=True):
    """One per session; re-analysing replaces it (sheets keep the values they copied)."""

    __tablename__ = "session_analysis"
    __table_args__ = (sa.CheckConstraint("status IN ('done', 'failed')", name="status"),)

    id: int | None = Field(default=None, primary_key=True)
    session_id: int = Field(
        foreign_key="recording_session.id", ondelete="CASCADE", unique=True, index=False
    )
    status: str = Field(max_length=8)
    #: Why the analysis failed (``status == "failed"``), in words for the page.
    error: str = Field(default="", sa_type=sa.Text)
    #: Which skeleton was analysed, in which frame (fused with which extrinsics, or one camera).
    skeleton: str = Field(default="", max_length=500)
    #: The station's version the entered data came from.
    station_version: int = Field(default=0)
    #: ``Analysis.to_dict(include_frames=False)`` (NaN as null).
    result: dict[str, Any] = json_column(default=dict)
    #: Per-frame angles and scores, reduced to at most ``TIMELINE_POINTS`` points.
    timeline: dict[str, Any] = json_column(default=dict)
    #: Skeletons at the key frames: ``[{"label", "time_s", "frame", "positions", ...}]``.
    key_frames: list[dict[str, Any]] = json_column(default=list)
    #: ``{"up": [x, y, z], "floor_offset_m": d}`` of the analysed frame.
    frame: dict[str, Any] = json_column(default=dict)
    #: The analysed skeleton for playback (``web.analysis.skeleton_file``): its file, relative
    #: to the recordings folder, and that file's SHA-256; empty when none is stored.
    skeleton_file: str = Field(default="", max_length=255)
    skeleton_sha256: str = Field(default="", max_length=64)
    created_at: datetime = created_at()
