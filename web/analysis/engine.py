"""From a stored recording to the results a sheet needs; no database here.

* **Which skeleton.** A recording of several cameras is fused first with the rig's accepted
  registration (its poses and clocks; the description names it); the longest fused track is
  the worker. A simulated recording's ground truth is never used: the app analyses what the
  rig would give. One camera, or cameras without poses, give the longest
  track of the camera that saw a body most often, in camera space with its floor plane as up
  (without one: the skeleton's standing vertical, :mod:`ergonomics.angles.vertical`, or the
  camera's own +y where the skeleton gives none; the analysis' ``vertical`` says which).
* **Which station data.** The station's record becomes the engine's
  :class:`~ergonomics.inputs.StationInput`, every value ``entered``: cycle time, the worker's
  stature and sex, each task's load and force as its window's (scored together as
  ``max(load_kg, force_n / g)``, RULA/REBA "force/load"; task marks of the session give the
  windows; without marks the heaviest load of at most :data:`LIFT_MIN_KG` applies to the whole
  recording, which a note says), tasks of more than :data:`LIFT_MIN_KG` as lifts to screen
  (NIOSH, EAWS section 3) with their frequency, and the target points for reach (the
  station's ``room_transform`` maps the tracking room to the scene the points are given in, so
  they are mapped back; the registered world frame is taken as the tracking room).
* **What is kept.** The result without per-frame arrays, a timeline of angles and scores
  reduced to :data:`TIMELINE_POINTS` points (maximum per bin for scores, so no peak is lost),
  and the skeletons at the key frames of the critical intervals and reach checks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ergonomics.analysis import Analysis, analyze_series
from ergonomics.angles.body import WORLD_UP
from ergonomics.anthropometry import DEFAULT_POPULATION
from ergonomics.inputs import (
    FROM_FORCE,
    STANDARD_GRAVITY,
    LiftInput,
    ReachTarget,
    StationInput,
    TaskInput,
)
from tracking.body import JointSeries, TrackingState
from tracking.conventions import NS_PER_S
from tracking.errors import ValidationError
from tracking.fusion.offline import fuse_recording
from tracking.recording import Recording
from tracking.sync import ClockModel
from web.analysis.reach_times import reach_times
from web.analysis.worksheet_frames import worksheet_frames
from web.stations.expert_inputs import TASK_FLAGS
from web.stations.models import Station, Task
from web.workers.anthropometry import body_of
from web.workers.models import Worker

#: Most points per timeline series kept for the plots.
TIMELINE_POINTS = 1200
#: A task with a heavier load is screened as a lift (EAWS section 3 starts above 3 kg).
LIFT_MIN_KG = 3.0
#: Most key frames kept (the longest critical intervals first, then the reach checks).
MAX_KEY_FRAMES = 8
#: Timeline angles: field, per-side reduction, label.
TIMELINE_ANGLES: tuple[tuple[str, str], ...] = (
    ("trunk_flexion_deg", "trunk flexion"),
    ("neck_flexion_deg", "neck flexion"),
    ("upper_arm_elevation_deg", "upper arm elevation (worse side)"),
    ("knee_flexion_deg", "knee flexion (worse side)"),
)
TIMELINE_SCORES: tuple[str, ...] = ("rula", "reba", "owas")


@dataclass(frozen=True)
class TaskMark:
    """A task's window in a session, marked live or afterwards (seconds from the start)."""

    name: str
    start_s: float
    end_s: float


@dataclass(frozen=True)
class Skeleton:
    """The series analysed and the frame it is in."""

    series: JointSeries
    up: tuple[float, float, float]
    floor_offset_m: float
    description: str
    issues: list[dict[str, Any]] = field(default_factory=list)
    #: Where ``up`` came from, and whether it rests on a measured floor (a floor clip plane,
    #: the registration's floor, the skeleton's standing vertical) or is a camera's own +y.
    up_source: str = "the world frame's +y"
    up_from_floor: bool = True


class AcceptedRegistration(NamedTuple):
    """The rig's accepted registration for a recording's cameras: ``poses`` ``{sensor:
    cam_to_world}`` (``None``: none known), what it is (``label``, e.g. "registration 3 of
    2026-12-19 10:12 UTC") and the sensors' ``clocks`` it stores (empty: timestamps as they
    are)."""

    poses: Mapping[str, npt.ArrayLike] | None = None
    label: str = ""
    clocks: Mapping[str, ClockModel] = {}


def _longest(tracks: Sequence[JointSeries], where: str) -> JointSeries:
    if not tracks:
        raise ValidationError(f"no skeleton in {where}: nothing to analyse")
    return max(tracks, key=len)


def choose_skeleton(
    recording: Recording,
    poses: Mapping[str, npt.ArrayLike] | None = None,
    poses_label: str = "",
    clocks: Mapping[str, ClockModel] | None = None,
) -> Skeleton:
    """The worker's skeleton in ``recording`` (see the module docstring); ``clocks`` the
    registration's clock per sensor (fusion maps the timestamps with them)."""
    streams = {sid: s for sid, s in recording.streams.items() if s.n_bodies}
    if not streams:
        raise ValidationError("the recording holds no body frames: nothing to analyse")
    world = recording.meta.get("source") == "fusion" or set(streams) == {"fusion"}
    usable = {sid: m for sid, m in (poses or {}).items() if sid in streams}
    if len(streams) > 1 and usable:
        fused, issues = fuse_recording(recording, usable, clocks, causal=False)
        stream = fused.streams["fusion"]
        series = _longest(list(stream.tracks().values()), "the fused recording")
        left_out = sorted(set(streams) - set(usable))
        note = f"; left out (no pose): {', '.join(left_out)}" if left_out else ""
        label = poses_label or "known poses"
        return Skeleton(
            series,
            WORLD_UP,
            0.0,
            f"fused from {', '.join(sorted(usable))} with {label}{note}",
            issues.to_list(),
            up_source=f"the registered world frame's +y ({label})",
        )
    sid = max(streams, key=lambda s: streams[s].n_bodies)
    stream = streams[sid]
    series = _longest(list(stream.tracks().values()), f"sensor {sid}")
    if world:
        return Skeleton(series, WORLD_UP, 0.0, f"{sid} (world frame)", up_source=f"{sid}'s +y")
    why = (
        ""
        if len(streams) == 1
        else " (not fused: no accepted registration of these cameras; register the rig)"
    )
    floor = _floor(stream.floor_plane)
    if floor is not None:
        up, offset = floor
        return Skeleton(
            series, up, offset, f"camera {sid}, camera space, floor plane as up{why}",
            up_source=f"the floor clip plane of camera {sid}",
        )  # fmt: skip
    return _skeleton_up(series, sid, why)


def _skeleton_up(series: JointSeries, sid: str, why: str) -> Skeleton:
    """A camera-space series without a floor plane: up from the skeleton's standing frames
    (:func:`~ergonomics.angles.vertical.estimate_up`), else the camera's own +y, said so."""
    from ergonomics.angles.body import masked_positions
    from ergonomics.angles.vertical import estimate_up

    est = estimate_up(masked_positions(series))
    if isinstance(est, str):
        return Skeleton(
            series, WORLD_UP, 0.0, f"camera {sid}, camera space, no floor plane{why}",
            up_source=f"camera {sid}'s own +y (no floor plane)", up_from_floor=False,
        )  # fmt: skip
    ux, uy, uz = (float(v) for v in est.up)
    return Skeleton(
        series, (ux, uy, uz), est.floor_offset_m,
        f"camera {sid}, camera space, no floor plane: up from the skeleton{why}",
        up_source=(
            f"the skeleton's standing vertical (camera {sid} has no floor plane; "
            f"{est.standing_frames} standing frames, +-{est.ci95_deg:.1f} deg at 95 %)"
        ),
    )  # fmt: skip


def worker_skeleton(
    recording: Recording,
    poses: Mapping[str, npt.ArrayLike] | None = None,
    poses_label: str = "",
    clocks: Mapping[str, ClockModel] | None = None,
) -> Skeleton:
    """The skeleton the analysis and the playback use: :func:`choose_skeleton` with the rig's
    accepted registration (``poses``, ``poses_label``, ``clocks``), never ground truth."""
    return choose_skeleton(recording, poses, poses_label, clocks)


def _floor(planes: npt.NDArray[Any]) -> tuple[tuple[float, float, float], float] | None:
    """Median floor plane of a camera: ``(up, offset)``; ``None`` if it has none."""
    p = np.asarray(planes, dtype=float)
    p = p[np.isfinite(p).all(axis=1) & (np.linalg.norm(p[:, :3], axis=1) > 0.5)] if p.size else p
    if not p.size:
        return None
    a, b, c, d = np.median(p, axis=0)
    n = float(np.linalg.norm([a, b, c]))
    return (float(a / n), float(b / n), float(c / n)), float(d / n)


def held_load_task(tasks: Sequence[Task]) -> Task | None:
    """The task whose load applies where no task is marked: the heaviest load handled while
    working (at most :data:`LIFT_MIN_KG`; heavier loads are lifts), or ``None``."""
    handled = [t for t in tasks if 0 < t.load_kg <= LIFT_MIN_KG]
    return max(handled, key=lambda t: t.load_kg, default=None)


def task_input(
    task: Task, *, start_s: float | None = None, end_s: float | None = None
) -> TaskInput:
    """The engine's data for frames of ``task`` (inside ``start_s``-``end_s`` where given, a
    marked window): its entered load and force, scored together as ``max(load_kg, force_n /
    g)`` (RULA force/load, REBA load/force, OWAS load;
    :attr:`ergonomics.inputs.TaskInput.scored_load_kg`), and the expert's coupling, load
    pattern, wrist bend, muscle use and the yes/no items of
    :data:`~web.stations.expert_inputs.TASK_FLAGS` where entered
    (a field left empty, or a box left unticked, is the engine's default and says so)."""
    values: dict[str, Any] = {"load_kg": task.load_kg, "force_n": task.force_n}
    for name in ("coupling", "load_pattern", "wrist_bend_deg", "muscle_use"):
        if getattr(task, name) is not None:
            values[name] = getattr(task, name)
    for name in TASK_FLAGS:  # web.stations.expert_inputs
        if getattr(task, name):
            values[name] = True
    window: dict[str, Any] = {"start_s": start_s, "end_s": end_s} if start_s is not None else {}
    return TaskInput(
        name=task.name,
        **window,
        **values,
        entered_fields=frozenset({"name", *window, *values}),
    )


def _lift_input(task: Task, instants: tuple[float, float] | None = None) -> LiftInput:
    """A lift of the task's load (NIOSH): its frequency, coupling and geometry (origin and
    destination) where entered; REBA's "unacceptable" coupling is NIOSH's "poor" (the worst
    NIOSH knows). ``instants``: the origin and destination marked in this recording, which
    come before the station's entered geometry (the hands are measured at them)."""
    values: dict[str, Any] = {"name": task.name, "weight_kg": task.load_kg}
    if task.frequency_per_h > 0:
        values["frequency_per_min"] = task.frequency_per_h / 60
    if task.coupling is not None:
        values["coupling"] = "poor" if task.coupling == "unacceptable" else task.coupling
    if instants is not None:
        values["origin_s"], values["destination_s"] = instants
    elif task.lift_a_deg is not None:  # the geometry entered at the station (all or none)
        for name in ("h_origin_cm", "v_origin_cm", "h_destination_cm", "v_destination_cm"):
            values[name] = getattr(task, f"lift_{name}")
        values["a_deg"] = task.lift_a_deg
    return LiftInput(**values, entered_fields=frozenset(values))


def _force_note(task: TaskInput) -> str | None:
    """A mapping note where the task's force, not its load, is scored."""
    if not task.force_decides:
        return None
    return (
        f"{task.name}: the force {task.force_n:g} N is scored as {task.scored_load_kg:.2f} kg "
        f"(force / {STANDARD_GRAVITY:g} m/s², more than its {task.load_kg:g} kg load): "
        f"RULA force/load, REBA load/force and OWAS load {FROM_FORCE}"
    )


def station_input(
    station: Station,
    worker: Worker,
    marks: Sequence[TaskMark] = (),
    lifts: Mapping[str, tuple[float, float]] | None = None,
) -> tuple[StationInput, list[str]]:
    """The engine's station data from the records, and notes on how it was mapped
    (``lifts``: the origin and destination instants marked in the recording, by task)."""
    notes: list[str] = []
    tasks = list(station.tasks)
    by_name = {t.name: t for t in tasks}
    windows = tuple(
        task_input(by_name[m.name], start_s=m.start_s, end_s=m.end_s)
        if m.name in by_name
        else TaskInput(
            name=m.name,
            start_s=m.start_s,
            end_s=m.end_s,
            entered_fields=frozenset({"name", "start_s", "end_s"}),
        )
        for m in marks
    )
    defaults, heaviest = TaskInput(), held_load_task(tasks)
    if not windows and heaviest is not None:
        defaults = task_input(heaviest)
        notes.append(
            f"no task marks: the load held while working ({heaviest.name}, "
            f"{heaviest.load_kg:g} kg) applies to the whole recording; heavier loads are lifts"
        )
    notes.extend(
        n for n in dict.fromkeys(_force_note(t) for t in (defaults, *windows)) if n is not None
    )
    marked = lifts or {}
    lift_inputs = tuple(
        _lift_input(t, marked.get(t.name)) for t in tasks if t.load_kg > LIFT_MIN_KG
    )
    scene_to_room = _scene_to_room(station.room_transform)
    targets = tuple(
        ReachTarget(
            name=str(p["name"]),
            position_m=tuple(
                float(v) for v in (scene_to_room @ [p["x_m"], p["y_m"], p["z_m"], 1.0])[:3]
            ),  # type: ignore[arg-type]
            entered_fields=frozenset({"name", "position_m"}),
        )
        for p in station.target_points
    )
    if targets and station.room_transform is not None:
        notes.append("target points mapped from the scene frame by the station's room transform")
    return (
        StationInput(
            name=station.name,
            cycle_time_s=station.cycle_time_s,
            gender="f" if worker.sex == "female" else "m",
            body_height_m=worker.stature_mm / 1000 if worker.stature_mm is not None else None,
            population=(worker.anthropometry or {}).get("population", DEFAULT_POPULATION),
            body=body_of(worker),
            defaults=defaults,
            tasks=windows,
            lifts=lift_inputs,
            targets=targets,
            entered_fields=frozenset({"name", "cycle_time_s", "gender", "body_height_m"}),
        ),
        notes,
    )


def _scene_to_room(room_transform: list[float] | None) -> npt.NDArray[np.float64]:
    if room_transform is None:
        return np.eye(4)
    return np.asarray(np.linalg.inv(np.asarray(room_transform, dtype=float).reshape(4, 4)))


def _bins(n: int, points: int) -> npt.NDArray[np.int64]:
    """Bin starts splitting ``n`` frames into at most ``points`` bins."""
    return np.unique(np.linspace(0, n, min(n, points) + 1).astype(np.int64)[:-1])


def _reduce(
    values: npt.NDArray[np.float64], starts: npt.NDArray[np.int64], peak: bool
) -> list[Any]:
    v = np.asarray(values, dtype=float)
    if v.ndim == 2:  # per side: the worse side (NaN where both are missing)
        v = np.fmax(np.abs(v[:, 0]), np.abs(v[:, 1]))
    if peak:
        with np.errstate(invalid="ignore"):
            out = np.fmax.reduceat(np.where(np.isnan(v), -np.inf, v), starts)
        out = np.where(np.isinf(out), np.nan, out)
    else:
        out = v[starts]
    return [None if not np.isfinite(x) else round(float(x), 2) for x in out]


def timeline(analysis: Analysis, recording: Recording) -> dict[str, Any]:
    """Angles, scores and each camera's tracked share over time, at most TIMELINE_POINTS each."""
    angles = analysis.angles
    starts = _bins(len(angles), TIMELINE_POINTS)
    t = angles.t_s[starts]
    out: dict[str, Any] = {
        "t_s": [round(float(x), 3) for x in t],
        "angles": {
            label: _reduce(np.asarray(getattr(angles, name)), starts, peak=False)
            for name, label in TIMELINE_ANGLES
        },
        "scores": {
            m: _reduce(analysis.frames.methods[m].score, starts, peak=True)
            for m in TIMELINE_SCORES
            if m in analysis.frames.methods
        },
        "tracking": tracked_share(recording),
    }
    return out


def tracked_share(recording: Recording) -> dict[str, dict[str, list[Any]]]:
    """Per camera: the share of joints tracked (not inferred) per body frame, over time."""
    start = min(
        (int(s.timestamp_ns.min()) for s in recording.streams.values() if s.n_frames), default=0
    )
    out: dict[str, dict[str, list[Any]]] = {}
    for sid, stream in recording.streams.items():
        if not stream.n_bodies:
            continue
        share = np.mean(stream.states == TrackingState.Tracked, axis=1)
        t = (stream.timestamp_ns[stream.body_frame] - start) / NS_PER_S
        starts = _bins(share.size, TIMELINE_POINTS)
        out[sid] = {
            "t_s": [round(float(x), 3) for x in t[starts]],
            "share": _reduce(share, starts, peak=False),
        }
    return out


def _positions(series: JointSeries, frame: int) -> list[list[float] | None]:
    pos = np.asarray(series.positions[frame], dtype=float)
    states = np.asarray(series.states[frame])
    return [
        None
        if states[j] == TrackingState.NotTracked or not np.isfinite(pos[j]).all()
        else [round(float(v), 4) for v in pos[j]]
        for j in range(pos.shape[0])
    ]


def key_frames(analysis: Analysis, series: JointSeries) -> list[dict[str, Any]]:
    """Skeletons at the key frames: the longest critical intervals, then each reach check."""
    out: list[dict[str, Any]] = []
    seen: set[int] = set()
    for c in sorted(analysis.critical, key=lambda c: -c.duration_s):
        if len(out) >= MAX_KEY_FRAMES - len(analysis.reach) or c.key_frame in seen:
            continue
        seen.add(c.key_frame)
        out.append(
            {
                "kind": "critical",
                "label": f"{c.method} {c.item}",
                "method": c.method,
                "item": c.item,
                "start_s": c.start_s,
                "end_s": c.end_s,
                "time_s": c.key_time_s,
                "frame": c.key_frame,
                "peak": c.peak,
                "limit": f"{c.limit:g} {c.limit_unit}",
                "positions": _positions(series, c.key_frame),
            }
        )
    for r in analysis.reach:
        out.append(
            {
                "kind": "reach",
                "label": f"reach {r.target}: {'reached' if r.reached else 'NOT reached'}",
                "time_s": r.time_s,
                "frame": r.frame,
                "target": list(r.position_m),
                "closest_m": r.closest_m,
                "positions": _positions(series, r.frame),
            }
        )
    return out


@dataclass(frozen=True)
class SessionResult:
    """What is stored for a session."""

    skeleton: Skeleton
    analysis: Analysis
    notes: list[str]
    timeline: dict[str, Any]
    key_frames: list[dict[str, Any]]

    def result_dict(self) -> dict[str, Any]:
        return self.analysis.to_dict(include_frames=False) | {
            "mapping_notes": self.notes,
            "fusion_issues": self.skeleton.issues[:50],
            "worksheets": worksheet_frames(self.analysis),
            "reach_times": reach_times(self.analysis, self.skeleton.series),
        }


def analyse_recording(
    recording: Recording,
    station: Station,
    worker: Worker,
    *,
    marks: Sequence[TaskMark] = (),
    lifts: Mapping[str, tuple[float, float]] | None = None,
    poses: Mapping[str, npt.ArrayLike] | None = None,
    poses_label: str = "",
    clocks: Mapping[str, ClockModel] | None = None,
) -> SessionResult:
    """Choose the skeleton, map the station, run every method (``ValidationError`` if it
    cannot be analysed, with the reason). ``poses`` and ``clocks`` (the rig's accepted
    registration, named by ``poses_label``) fuse a recording of several cameras. ``lifts``:
    ``{task: (origin_s, destination_s)}``, the lifts marked in the recording."""
    skeleton = worker_skeleton(recording, poses, poses_label, clocks)
    st, notes = station_input(station, worker, marks, lifts)
    analysis = analyze_series(
        skeleton.series, st, up=skeleton.up, floor_offset_m=skeleton.floor_offset_m,
        up_source=skeleton.up_source, up_from_floor=skeleton.up_from_floor,
    )  # fmt: skip
    return SessionResult(
        skeleton,
        analysis,
        notes,
        timeline(analysis, recording),
        key_frames(analysis, skeleton.series),
    )
