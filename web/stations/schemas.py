"""Station input and output: tasks, target points, reference postures, the room transform."""

from __future__ import annotations

from datetime import datetime

import numpy as np
from pydantic import Field, field_validator, model_validator

from ergonomics.angles.body import ANGLE_FIELDS
from ergonomics.inputs import LoadPattern, RebaCoupling
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.schemas import Input, Name, Output, RoundTrip, ShortName, Versioned

_MAX_COORD_M = 100.0
#: The angles a reference posture may name: the engine's angles in degrees
#: (``ergonomics.angles.body.ANGLE_FIELDS``), compared with ``ergonomics.posture.match_posture``.
POSTURE_ANGLES: tuple[str, ...] = tuple(a for a in ANGLE_FIELDS if a.endswith("_deg"))


def _unique_names(items: list[TaskIn] | list[TargetPoint] | list[ReferencePosture]) -> None:
    names = [i.name for i in items]
    doubles = sorted({n for n in names if names.count(n) > 1})
    if doubles:
        raise ValueError(
            _("names must be distinct; repeated: %(names)s") % {"names": ", ".join(doubles)}
        )


#: The lift geometry fields of a task: (field, label, upper limit); all or none are entered.
LIFT_FIELDS: tuple[tuple[str, str, float], ...] = (
    ("lift_v_origin_cm", N_("V at the origin (cm)"), 300.0),
    ("lift_h_origin_cm", N_("H at the origin (cm)"), 200.0),
    ("lift_v_destination_cm", N_("V at the destination (cm)"), 300.0),
    ("lift_h_destination_cm", N_("H at the destination (cm)"), 200.0),
    ("lift_a_deg", N_("A asymmetry (°)"), 180.0),
)


class TaskIn(Input):
    name: Name
    load_kg: float = Field(default=0.0, ge=0, le=1000, description="handled load, kg")
    force_n: float = Field(default=0.0, ge=0, le=10_000, description="action force, N")
    frequency_per_h: float = Field(default=0.0, ge=0, le=36_000, description="times per hour")
    duration_s: float | None = Field(default=None, gt=0, le=86_400, description="per execution")
    coupling: RebaCoupling | None = Field(
        default=None,
        description="hand coupling (REBA; NIOSH lifts, where unacceptable counts as poor); "
        "none: good",
    )
    load_pattern: LoadPattern | None = Field(
        default=None,
        description="RULA force/load: intermittent, static or repeated; none: intermittent",
    )
    wrist_bend_deg: float | None = Field(
        default=None,
        ge=-90,
        le=90,
        description="wrist flexion (+) / extension (-) for RULA and REBA, degrees; none: neutral "
        "(Kinect v2 cannot measure the wrist reliably)",
    )
    arm_supported: bool = Field(default=False, description="arm supported or person leaning")
    trunk_supported: bool = Field(default=False, description="full trunk support (ISO 11226)")
    seated: bool = Field(default=False, description="the worker sits")
    back_support: bool = Field(default=False, description="seated with a back support (EAWS)")
    wrist_deviated: bool = Field(default=False, description="wrist bent from the midline")
    wrist_twist_end_of_range: bool = Field(
        default=False, description="wrist twisted at or near the end of its range (RULA)"
    )
    shock: bool = Field(default=False, description="shock or rapid build-up of force")
    rapid_changes: bool = Field(
        default=False, description="rapid large-range posture changes or an unstable base (REBA)"
    )
    muscle_use: bool | None = Field(
        default=None,
        description="static (held > 1 min) or repeated (4/min or more) muscle use; none: "
        "derived from the motion",
    )
    lift_v_origin_cm: float | None = Field(
        default=None, ge=0, le=300, description="lift origin: hands' height above the floor, cm"
    )
    lift_h_origin_cm: float | None = Field(
        default=None,
        ge=0,
        le=200,
        description="lift origin: hands' horizontal distance from the ankles' midpoint, cm",
    )
    lift_v_destination_cm: float | None = Field(
        default=None, ge=0, le=300, description="lift destination: hands' height, cm"
    )
    lift_h_destination_cm: float | None = Field(
        default=None, ge=0, le=200, description="lift destination: horizontal distance, cm"
    )
    lift_a_deg: float | None = Field(
        default=None, ge=0, le=180, description="lift asymmetry angle A, degrees"
    )

    @model_validator(mode="after")
    def _lift_geometry_whole(self) -> TaskIn:
        given = [f for f, _label, _hi in LIFT_FIELDS if getattr(self, f) is not None]
        if given and len(given) != len(LIFT_FIELDS):
            missing = [_(label) for f, label, _hi in LIFT_FIELDS if f not in given]
            raise ValueError(
                _("the lift's origin and destination need every value; missing: %(fields)s")
                % {"fields": ", ".join(missing)}
            )
        return self


class TargetPoint(Input):
    """A point the worker must reach (e.g. the roof antenna's mount), Delmia scene frame."""

    name: Name
    x_m: float = Field(ge=-_MAX_COORD_M, le=_MAX_COORD_M)
    y_m: float = Field(ge=-_MAX_COORD_M, le=_MAX_COORD_M)
    z_m: float = Field(ge=-_MAX_COORD_M, le=_MAX_COORD_M)


class ReferencePosture(Input):
    """A planned posture (e.g. for a screwing task): named joint angles in degrees."""

    name: Name
    angles_deg: dict[str, float] = Field(min_length=1)

    @field_validator("angles_deg")
    @classmethod
    def _angles_in_range(cls, angles: dict[str, float]) -> dict[str, float]:
        # "trunk_flexion" names trunk_flexion_deg (the unit is degrees anyway).
        angles = {
            (k if k in POSTURE_ANGLES or f"{k}_deg" not in POSTURE_ANGLES else f"{k}_deg"): v
            for k, v in angles.items()
        }
        unknown = [k for k in angles if k not in POSTURE_ANGLES]
        if unknown:
            raise ValueError(
                _("unknown angle name %(names)s; known: %(known)s")
                % {"names": ", ".join(unknown), "known": ", ".join(POSTURE_ANGLES)}
            )
        bad = [k for k, v in angles.items() if not -180 <= v <= 180]
        if bad:
            raise ValueError(
                _("angles must lie in [-180, 180] degrees: %(names)s") % {"names": ", ".join(bad)}
            )
        return angles


class StationBase(Input):
    plant: ShortName
    line: ShortName
    name: Name
    cycle_time_s: float = Field(gt=0, le=86_400, description="takt time of the station, s")
    description: str = Field(default="", max_length=10_000)
    room_transform: list[float] | None = Field(
        default=None,
        description="DTrack room → Delmia scene, 16 numbers, row-major 4×4 rigid, metres",
    )
    target_points: list[TargetPoint] = Field(default_factory=list, max_length=200)
    reference_postures: list[ReferencePosture] = Field(default_factory=list, max_length=200)

    @field_validator("room_transform")
    @classmethod
    def _rigid(cls, values: list[float] | None) -> list[float] | None:
        if values is None:
            return None
        if len(values) != 16:
            raise ValueError(_("needs 16 numbers (a 4×4 matrix), got %(n)s") % {"n": len(values)})
        m = np.asarray(values, dtype=float).reshape(4, 4)
        if not np.allclose(m[3], [0, 0, 0, 1], atol=1e-9):
            raise ValueError(
                _("last row must be 0 0 0 1, got %(row)s") % {"row": " ".join(map(str, m[3]))}
            )
        r = m[:3, :3]
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-4) or np.linalg.det(r) < 0:
            raise ValueError(_("the upper-left 3×3 must be a rotation (orthonormal, det +1)"))
        if np.abs(m[:3, 3]).max() > 1000:
            raise ValueError(_("translation must be within ±1000 m"))
        return [float(v) for v in values]

    @field_validator("target_points", "reference_postures")
    @classmethod
    def _distinct(cls, items: list[TargetPoint]) -> list[TargetPoint]:
        _unique_names(items)
        return items


class StationIn(StationBase):
    tasks: list[TaskIn] = Field(default_factory=list, max_length=200)

    @field_validator("tasks")
    @classmethod
    def _distinct_tasks(cls, items: list[TaskIn]) -> list[TaskIn]:
        _unique_names(items)
        return items


class TaskUpdate(TaskIn, RoundTrip):
    """A task as GET returns it: its ``id`` is accepted, not kept (a station's tasks are
    replaced as a whole: they get new ids)."""


class StationUpdate(StationIn, Versioned, RoundTrip):
    """What ``GET /api/stations/{id}`` returns can be sent back as it is."""

    tasks: list[TaskUpdate] = Field(default_factory=list, max_length=200)  # type: ignore[assignment]


class TaskPublic(TaskIn, Output):
    id: int


class StationSummary(Output):
    id: int
    plant: str
    line: str
    name: str
    cycle_time_s: float
    version: int
    updated_at: datetime


class StationPublic(StationBase, Output):
    id: int
    version: int
    created_at: datetime
    updated_at: datetime
    tasks: list[TaskPublic]
