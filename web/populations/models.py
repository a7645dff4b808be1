"""An imported design population (its percentile table, as read from the licensed CSV)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlmodel import Field, SQLModel

from web._columns import created_at, json_column


class PopulationTable(SQLModel, table=True):
    __tablename__ = "population_table"

    id: int | None = Field(default=None, primary_key=True)
    #: ``imported-<slug of the name>``: never one of the populations held in the code.
    key: str = Field(max_length=80, unique=True)
    name: str = Field(max_length=200, unique=True)
    source: str = Field(max_length=500)
    #: ``[{"label", "sex", "percentile", "stature_m", ...}]``: the table's bodies (metres).
    sizes: list[dict[str, Any]] = json_column(default=list)
    imported_by_id: int | None = Field(default=None, foreign_key="app_user.id", ondelete="SET NULL")
    imported_at: datetime = created_at()
