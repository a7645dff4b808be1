"""The analysis core: one :class:`~tracking.body.JointSeries` and the station data in, every
result out. No I/O here; :mod:`ergonomics.cli` reads files and prints.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from ergonomics import critical
from ergonomics._arrays import frame_durations
from ergonomics.angles.body import (
    ANGLE_FIELDS,
    WORLD_UP,
    BodyAngles,
    angles_from_positions,
    check_up,
    masked_positions,
)
from ergonomics.angles.thresholds import Thresholds
from ergonomics.angles.vertical import VerticalCheck, check_up_against_skeleton
from ergonomics.anthropometry import POPULATIONS
from ergonomics.critical import CriticalInterval
from ergonomics.inputs import StationInput
from ergonomics.methods import eaws, niosh
from ergonomics.posture import ReferencePosture, capture_posture, typical_frame
from ergonomics.provenance import Provenance, Sourced, derived, entered
from ergonomics.reach import ReachResult, reach_targets
from ergonomics.scoring import FrameScores, check_methods, score_frames
from ergonomics.screening.lifting import LiftScreening, screen_lift
from ergonomics.serialize import to_jsonable
from ergonomics.summary import TaskSummary, summarise
from ergonomics.tasks import TaskWindow, marked_tasks, suggest_tasks
from tracking.body import JointSeries


@dataclass(frozen=True, eq=False)
class Analysis:
    """Everything computed for one series."""

    station: StationInput
    methods: tuple[str, ...]
    duration_s: float
    frames: FrameScores
    critical: list[CriticalInterval]
    tasks: list[TaskWindow]
    suggested_tasks: list[TaskWindow]
    summaries: list[TaskSummary]
    eaws: eaws.EawsResult | None
    lifts: list[LiftScreening] = field(default_factory=list)
    composite_lifting_index: niosh.CompositeResult | None = None
    reach: list[ReachResult] = field(default_factory=list)
    postures: list[ReferencePosture] = field(default_factory=list)
    vertical: VerticalCheck | None = None

    @property
    def angles(self) -> BodyAngles:
        """The angles all scores were computed from."""
        return self.frames.angles

    def to_dict(self, *, include_frames: bool = True) -> dict[str, Any]:
        """JSON-ready dict; ``include_frames`` adds the per-frame angles and scores."""
        out: dict[str, Any] = {
            "format": "ergotrack.ergonomics-analysis/1",
            "station": to_jsonable(self.station),
            "methods": list(self.methods),
            "frames": len(self.angles),
            "duration_s": self.duration_s,
            "critical": to_jsonable(self.critical),
            "tasks": to_jsonable(self.tasks),
            "suggested_tasks": to_jsonable(self.suggested_tasks),
            "summaries": to_jsonable(self.summaries),
            "eaws": to_jsonable(self.eaws),
            "lifts": to_jsonable(self.lifts),
            "composite_lifting_index": to_jsonable(self.composite_lifting_index),
            "reach": to_jsonable(self.reach),
            "postures": [p.to_dict() for p in self.postures],
            "vertical": None if self.vertical is None else self.vertical.to_dict(),
            "provenance": {name: dict(m.provenance) for name, m in self.frames.methods.items()},
            # Scoring options that differ from the methods' defaults (e.g. a neck extension
            # tolerance): the sheet shows them.
            "options": self.frames.thresholds.non_default(),
        }
        if include_frames:
            out["per_frame"] = {
                "t_s": to_jsonable(self.angles.t_s),
                "angles": to_jsonable({k: getattr(self.angles, k) for k in ANGLE_FIELDS}),
                "scores": {
                    name: to_jsonable({"score": m.score, "level": m.level, **m.parts})
                    for name, m in self.frames.methods.items()
                },
                "eaws_line": to_jsonable(self.frames.eaws_line),
            }
        return out


def _eaws(
    fs: FrameScores, station: StationInput, duration_s: float, lifts: list[LiftScreening]
) -> eaws.EawsResult:
    e = station.eaws
    dt = frame_durations(fs.angles.t_s)
    cycle = station.cycle_time_s or max(duration_s, float(dt.sum()))
    threshold = 3.0 if station.gender == "m" else 2.0
    section1 = eaws.postures_section(
        fs.eaws_line if fs.eaws_line is not None else np.full(dt.shape, np.nan),
        dt,
        cycle,
        exclude=fs.inputs.load_kg > threshold,
        twisted=fs.flags.trunk_twisted,
        side_bent=fs.flags.trunk_side_bent,
        asymmetry_points=e.sourced("asymmetry_points"),
        entered_durations_s={15: e.lying_s, 16: e.climbing_s},
    )

    def note(name: str) -> str:
        return "" if name in e.entered_fields else "default"

    extra = {
        "0a": entered(eaws.extra_0a(e.moving_objects), note("moving_objects")),
        "0b": entered(eaws.extra_0b(e.accessibility), note("accessibility")),
        "0c": entered(
            eaws.extra_0c(e.vibration_intensity, e.vibration_per_min)[2],
            note("vibration_intensity"),
        ),
        "0d": entered(
            eaws.extra_0d(e.joint_intensity, e.joint_s_per_min)[2], note("joint_intensity")
        ),
        "0e": entered(eaws.extra_0e(e.other_load), note("other_load")),
    }
    loads: Sourced[float]
    if e.loads_points is not None:
        loads = e.sourced("loads_points")
    elif lifts:
        loads = derived(
            sum(x.eaws_load_points.value for x in lifts), "screening estimate of the lifts"
        )
    else:
        loads = entered(0.0, "default")
    return eaws.EawsResult(
        extra, section1, e.sourced("forces_points"), loads, e.sourced("upper_limb_points")
    )


def analyze_series(
    series: JointSeries,
    station: StationInput | None = None,
    *,
    methods: Sequence[str] | None = None,
    up: npt.ArrayLike = WORLD_UP,
    floor_offset_m: float = 0.0,
    thresholds: Thresholds | None = None,
    up_source: str = "the world frame's +y",
    up_from_floor: bool = True,
) -> Analysis:
    """Analyse ``series`` with ``methods`` (default all) and the entered ``station`` data.
    ``up_source`` says where ``up`` came from; the analysis' ``vertical`` compares it with the
    skeleton's standing vertical (:mod:`ergonomics.angles.vertical`) and warns;
    ``up_from_floor`` is ``False`` where ``up`` rests on no floor (a camera's own ``+y``)."""
    station = station or StationInput()
    names = check_methods(methods)
    u = check_up(up)
    positions = masked_positions(series)
    angles = angles_from_positions(positions, series, up=u, floor_offset_m=floor_offset_m)
    fs = score_frames(angles, station, [m for m in names if m != "niosh"], thresholds)
    t_s = angles.t_s
    dt = frame_durations(t_s)
    duration = float(dt.sum())
    found: list[CriticalInterval] = []
    for name, mf in fs.methods.items():
        if name in fs.zones:
            limit = 2.0 if name == "en1005_4" else None
            found += critical.from_zones(name, fs.zones[name], t_s, frequency_limit_per_min=limit)
        else:
            found += critical.sustained(
                name,
                f"{name} level >= {mf.critical_level:g}",
                mf.level >= mf.critical_level,
                t_s,
                mf.score,
                mf.hold_s,
            )
    windows = marked_tasks(station, t_s) or [
        TaskWindow("whole recording", float(t_s[0]), float(t_s[-1] + dt[-1]), Provenance.DERIVED)
    ]
    suggested = suggest_tasks(fs.flags.walking, t_s)
    lifts: list[LiftScreening] = []
    composite = None
    if "niosh" in names and station.lifts:
        kneel = np.fmax(fs.flags.kneeling, fs.flags.squatting)
        lifts = [
            screen_lift(
                lift,
                positions,
                angles,
                station,
                up=u,
                floor_offset_m=floor_offset_m,
                kneeling_or_squatting=kneel,
            )
            for lift in station.lifts
        ]
        rnle = [x.lift for x in lifts if x.lift is not None]
        if len(rnle) >= 2 and len({x.duration for x in rnle}) == 1:
            names_ok = [x.name for x in lifts if x.lift is not None]
            composite = niosh.composite_lifting_index(rnle, names_ok)
    reach = (
        reach_targets(
            positions,
            t_s,
            station.targets,
            up=u,
            floor_offset_m=floor_offset_m,
            body_height_m=station.body_height_m,
            population=POPULATIONS[station.population],
            body=station.body,
            posture_at={k: m.score for k, m in fs.methods.items()},
            angles_at=fs.angles,
        )
        if station.targets
        else []
    )
    postures = []
    for p in station.postures:
        window = next((w for w in windows if w.name == p.task), None) if p.task else None
        # The scored (running-median) angles, so the description matches the scores.
        k = typical_frame(fs.angles, window.mask(t_s) if window is not None else None)
        ref = capture_posture(
            p.name,
            fs.angles,
            k,
            scores={name: m.score for name, m in fs.methods.items()},
            source={"task": p.task or "whole recording"},
        )
        if p.description:
            ref = dataclasses.replace(ref, description=p.description + "; " + ref.description)
        postures.append(ref)
    return Analysis(
        station=station,
        methods=names,
        duration_s=duration,
        frames=fs,
        critical=sorted(found, key=lambda c: (c.start_s, c.method)),
        tasks=windows,
        suggested_tasks=suggested,
        summaries=summarise(windows, t_s, fs.methods),
        eaws=_eaws(fs, station, duration, lifts) if "eaws" in names else None,
        lifts=lifts,
        composite_lifting_index=composite,
        reach=reach,
        postures=postures,
        vertical=check_up_against_skeleton(positions, u, up_source, from_floor=up_from_floor),
    )
