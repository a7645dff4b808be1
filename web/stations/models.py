"""Stations of a line and their tasks (loads, forces, frequencies, and the expert's inputs
the methods need that no skeleton gives: coupling, load pattern, support, sitting, wrist).

No ``from __future__ import annotations`` here: SQLModel resolves relationships from the
annotations at class creation.
"""

from datetime import datetime
from typing import Any

import sqlalchemy as sa
from sqlmodel import Field, Relationship, SQLModel

from web._columns import created_at, json_column, updated_at, version_column


class Station(SQLModel, table=True):
    __tablename__ = "station"
    __table_args__ = (
        sa.UniqueConstraint("plant", "line", "name", name="station_plant_line_name_key"),
        sa.CheckConstraint("cycle_time_s > 0", name="cycle_time_positive"),
    )

    id: int | None = Field(default=None, primary_key=True)
    plant: str = Field(max_length=100)
    line: str = Field(max_length=100)
    name: str = Field(max_length=200)
    cycle_time_s: float
    description: str = Field(default="", sa_type=sa.Text)
    #: DTrack room frame → the station's Delmia scene: 16 floats, row-major 4×4, metres.
    room_transform: list[float] | None = json_column(nullable=True)
    #: ``[{"name", "x_m", "y_m", "z_m"}]`` in the Delmia scene frame.
    target_points: list[dict[str, Any]] = json_column(default=list)
    #: ``[{"name", "angles_deg": {angle: degrees}}]``.
    reference_postures: list[dict[str, Any]] = json_column(default=list)
    version: int = version_column()
    created_at: datetime = created_at()
    updated_at: datetime = updated_at()

    tasks: list["Task"] = Relationship(
        back_populates="station",
        sa_relationship_kwargs={
            "order_by": "Task.position",
            "cascade": "all, delete-orphan",
            "lazy": "selectin",
        },
    )


class Task(SQLModel, table=True):
    __tablename__ = "station_task"

    id: int | None = Field(default=None, primary_key=True)
    station_id: int | None = Field(
        default=None, foreign_key="station.id", ondelete="CASCADE", index=True
    )
    position: int = Field(default=0)
    name: str = Field(max_length=200)
    load_kg: float = Field(default=0.0)
    force_n: float = Field(default=0.0)
    frequency_per_h: float = Field(default=0.0)
    duration_s: float | None = Field(default=None)
    #: Hand coupling (REBA; NIOSH lifts, "unacceptable" scored as "poor"); NULL: the default.
    coupling: str | None = Field(default=None, max_length=20)
    #: RULA force/load pattern: intermittent, static, repeated; NULL: the default.
    load_pattern: str | None = Field(default=None, max_length=20)
    #: Entered wrist flexion/extension (deg) for RULA/REBA; NULL: neutral.
    wrist_bend_deg: float | None = Field(default=None)
    arm_supported: bool = Field(default=False)
    trunk_supported: bool = Field(default=False)
    seated: bool = Field(default=False)
    #: Seated with a back support (EAWS sitting lines).
    back_support: bool = Field(default=False)
    #: Wrist bent from the midline (RULA/REBA +1); Kinect v2 cannot see it.
    wrist_deviated: bool = Field(default=False)
    #: RULA wrist twist 2 (at or near the end of range); Kinect v2 cannot see it.
    wrist_twist_end_of_range: bool = Field(default=False)
    #: Shock or rapid build-up of force (RULA force/load 3, REBA +1).
    shock: bool = Field(default=False)
    #: REBA activity +1: rapid large-range changes or an unstable base.
    rapid_changes: bool = Field(default=False)
    #: RULA muscle use / REBA static or repeated activity; NULL: derived from the motion.
    muscle_use: bool | None = Field(default=None)
    #: The lift's geometry measured at the workplace (NIOSH H, V at origin and destination,
    #: cm; asymmetry A, degrees); NULL: not entered (the lift is read from the skeleton).
    lift_h_origin_cm: float | None = Field(default=None)
    lift_v_origin_cm: float | None = Field(default=None)
    lift_h_destination_cm: float | None = Field(default=None)
    lift_v_destination_cm: float | None = Field(default=None)
    lift_a_deg: float | None = Field(default=None)

    station: Station | None = Relationship(back_populates="tasks")
