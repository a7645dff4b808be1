"""Worker input and output. The code is a pseudonym: never a name or a staff number."""

from __future__ import annotations

from datetime import datetime
from typing import Any, Literal

from pydantic import Field, model_validator

from web.schemas import MAX_ID, Input, Output, RoundTrip, Versioned
from web.workers.anthropometry import AnthropometryIn, check_against

Sex = Literal["female", "male"]


class WorkerIn(Input):
    code: str = Field(
        min_length=2,
        max_length=32,
        pattern=r"^[A-Za-z0-9][A-Za-z0-9_-]*$",
        description="pseudonymous code (letters, digits, - and _)",
    )
    stature_mm: int = Field(ge=1000, le=2300, description="body height, mm")
    mass_kg: float = Field(ge=30, le=250, description="body mass, kg")
    sex: Sex = Field(description="for the methods' force limits (EAWS, NIOSH)")
    notes: str = Field(default="", max_length=10_000)
    #: Percentile of a named population, or measured dimensions (``None``: not entered).
    anthropometry: AnthropometryIn | None = None

    @model_validator(mode="after")
    def _anthropometry_fits(self) -> WorkerIn:
        errors = check_against(self.anthropometry, self.sex, self.stature_mm)
        if errors:
            raise ValueError("; ".join(errors.values()))
        return self


class WorkerUpdate(WorkerIn, Versioned, RoundTrip):
    """What ``GET /api/workers/{id}`` returns can be sent back as it is (the measured
    segments are read-only: ``POST .../segments`` measures them)."""

    READ_ONLY = RoundTrip.READ_ONLY | {
        "segment_lengths_m",
        "segments_measured_at",
        "segments_session_id",
        "segment_stats",
        "erasure",
        "erased_at",
    }


class WorkerPublic(Output):
    id: int
    version: int
    code: str
    #: ``None`` only for a worker erased with ``delete`` (kept as the pseudonym of signed-off
    #: sheets).
    stature_mm: int | None
    mass_kg: float | None
    sex: Sex | None
    notes: str
    anthropometry: dict[str, Any] | None
    #: ``""``, or ``"pseudonymised"`` / ``"deleted"`` with the time it was erased.
    erasure: str
    erased_at: datetime | None
    #: Measured from tracking on request; ``None`` until then.
    segment_lengths_m: dict[str, float] | None
    segments_measured_at: datetime | None
    #: The session they were measured from, and per bone ``{"length_m", "frames",
    #: "spread_m"}`` with ``provenance`` (``measured``), ``method`` and ``skeleton``.
    segments_session_id: int | None
    segment_stats: dict[str, Any] | None
    created_at: datetime
    updated_at: datetime


class SegmentMeasure(Input, Versioned):
    """Measure the segment lengths from one of the worker's sessions."""

    session_id: int = Field(ge=1, le=MAX_ID, description="a session of this worker")


class ErasurePlanPublic(Output):
    """What erasing the worker would touch; ``token`` confirms this plan in the erasure."""

    worker_id: int
    version: int
    token: str
    sessions: list[int]
    #: Recording files removed when deleting (those another worker's session holds stay).
    recordings: int
    shared_recordings: int
    analyses: int
    drafts: list[int]
    #: Signed-off sheets: kept as documents of record under the pseudonym, in either mode.
    finals: list[int]
    #: Sessions kept (without their recording) because a signed-off sheet stands on them.
    anchored: list[int]


class ErasureIn(Input, Versioned):
    mode: Literal["pseudonymise", "delete"] = Field(
        description="pseudonymise: a new code, free text cleared, data kept; delete: sessions, "
        "recordings, analyses, draft sheets and body facts deleted"
    )
    token: str = Field(
        min_length=1, max_length=64, description="the reviewed plan's token (GET .../erasure)"
    )


class ErasurePublic(Output):
    mode: str
    pseudonym: str
    sessions_deleted: int
    sessions_kept: int
    recordings_deleted: int
    analyses_deleted: int
    drafts_deleted: int
    finals_kept: int
    worker_deleted: bool
    files_left: list[str]
    summary: str
