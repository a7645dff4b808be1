"""Benchmark: how often the sheet says what the truth's sheet says (``ergotrack bench sheets``).

An ergonomics expert does not read per-frame scores; he reads, per task, the sheet: the action
level, the time share per score, the EAWS posture points, the critical postures with their
holding times and the reach verdicts. This benchmark computes that sheet for every task window
of the simulated sessions from three skeletons and compares it with the sheet of the truth:

* sessions (:data:`SESSIONS`): the workshop presets ``workshop-6`` (two workers) and
  ``workshop-demo`` (one worker), and the demo's three use cases
  (``tests/ergonomics/data/usecases.toml``: roof antenna, screwing, battery lift);
* task windows: every scripted work bout of every worker (any activity but walking, turning
  and idling) of at least :data:`MIN_TASK_S`, each with the entered data of its use case's
  station file where there is one (:data:`ACTIVITY_STATIONS`: load, coupling, reach target),
  else the defaults;
* skeletons: ``fused`` (the engine on the true registration, as ``ergotrack bench
  ergonomics``), ``best_single`` (per worker the camera closest to the truth, the baseline) and
  the truth itself, scored with **its own measured wrist** (the hand joints of the truth; the
  sources enter the wrist as the station says, neutral by default);
* seeds and error models: every evaluation seed (:data:`tracking.evaluation.EVALUATION_SEEDS`)
  under each of the simulator's error models (:data:`tracking.evaluation.ERROR_MODELS`); the
  figures at the top level are the default model's medians over seeds, ``by_error_model`` has
  each figure's spread (:func:`tracking.evaluation.spread`).

Figures per source (definitions; one task window = one sheet):

``action_level_agreement``
    Share of (task, method) pairs, methods RULA, REBA and OWAS, where the sheet's action level
    of the task equals the truth sheet's. A task's action level is the highest level held
    without a break for at least 4 s (:func:`ergonomics.summary.worst_sustained`, the level the
    sheet prints per task); a task without one on both sheets agrees.
``time_share_mae_pp``
    Per task, the mean absolute difference of the share of the task's time at each RULA grand
    score (REBA score), over the scores that occur on either sheet, in percentage points; the
    mean over tasks.
``eaws_posture_points_error``
    EAWS section 1 posture points of the task: ``absolute`` the mean absolute difference,
    ``relative`` the sum of the absolute differences over the sum of the truth's points.
``critical_recall``, ``critical_precision``, ``holding_time_error_s``
    The critical postures (:mod:`ergonomics.critical`: sustained and frequent intervals of
    every method) of a task match when method, item and kind agree and the intervals overlap
    by at least :data:`MIN_OVERLAP` (intersection over union); recall is the share of the
    truth's intervals matched, precision the share of the source's; the holding-time error is
    the mean absolute difference of the matched intervals' durations.
``reach_agreement``
    Share of the (task, target) reach verdicts (reached or not) equal to the truth's.
``frame_agreement``
    The per-frame action level agreement of RULA, REBA and OWAS over the task frames (what
    ``bench ergonomics`` reports), as a secondary row.

**Observed time only.** Both sheets of a task are computed over the instants in which some
sensor observes the worker (the truth's record of deliveries, :func:`observed_at`, with the
trunk: a body delivered without its core joints, :data:`ergonomics.angles.body.CORE_JOINTS`,
has no posture to assess): an
assessment sheet covers what the rig saw and states the rest as not assessed (the sheet's
``missing_share``), and a sheet over time no sensor saw is no assessment to compare. What this
leaves out is reported as its own figures: ``unobserved_share`` (share of the task time no
sensor observes, over all tasks) and ``unassessable_tasks`` (tasks observed less than
:data:`MIN_TASK_S`, left out of every figure). ``whole_time`` repeats every figure with the
truth's sheet over the whole task (what the rig never saw counted against the source), so the
cost of the sensor placement stays visible.

A source with no skeleton in a task has no sheet there: every figure counts it as
disagreement (levels differ, shares 100 pp off, no interval matched).
Oracle rows, to show where a ceiling lies: ``truth_entered_wrist`` is the truth skeleton with
the wrist entered as the sources have it (the sheet's distance from the truth that no tracking
can remove); ``truth_fused_gaps`` is the truth skeleton with the fused skeleton's gaps (each
joint missing where the fused one is: instants no sensor sees, joints not tracked), the ceiling
that coverage sets; ``fused_error_x0.5`` and ``fused_error_x0.25`` are the fused skeleton with its
joint position error against the truth scaled by 0.5 and 0.25 (same frames, same states): how
the sheet figures grow as the tracking error shrinks; ``fused_bias_only`` and
``fused_noise_only`` split that error per task window (:func:`split_error`): the truth plus
only the task's constant offset of each fused joint (its median error over the task's
observed frames: the slow, per-worker and per-view bias that no filtering in time removes), or
plus only the rest (jitter, glitches, the pose-dependent error): which of the two the sheet's
distance from the truth comes from. ``fused_worker_offset_removed`` is the fused skeleton less
the worker's own constant offset of each joint in the body frame (its median error over every
observed frame of the recording, :func:`remove_worker_offset`): the ceiling of any per-worker
calibration (a reference stance, the worker's stature and bone lengths), which can at best
learn one offset per worker and joint, where ``fused_bias_only`` keeps a separate one per task
(the part that moves with the view and the posture). The ``static`` part is the literature's
static test (:mod:`ergonomics.static_bench`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Final

import numpy as np

from ergonomics._arrays import FloatArray, frame_durations
from ergonomics.agreement import clean_series
from ergonomics.analysis import Analysis, analyze_series
from ergonomics.angles.body import CORE_JOINTS
from ergonomics.inputs import StationInput, TaskInput, load_station
from tracking.body import N_JOINTS, JointSeries
from tracking.errors import ValidationError
from tracking.evaluation import DEFAULT_ERROR_MODEL, ERROR_MODELS, EVALUATION_SEEDS, spread

#: (preset or scenario file, seconds): the simulated sessions.
USECASES_SCENARIO: Final = str(
    Path(__file__).resolve().parents[1] / "tests" / "ergonomics" / "data" / "usecases.toml"
)
SESSIONS: Final[tuple[tuple[str, float], ...]] = (
    ("workshop-6", 60.0),
    ("workshop-demo", 72.0),
    (USECASES_SCENARIO, 33.0),
)
#: Scripted activities that are not work tasks.
NOT_TASKS: Final = frozenset({"walk", "turn", "idle"})
#: Shortest work bout that makes a task window (s).
MIN_TASK_S: Final = 3.0
#: The use case station file whose entered data a task takes, by activity.
ACTIVITY_STATIONS: Final = {
    "overhead_reach": "roof-antenna.toml",
    "screwing": "screwing.toml",
    "lifting": "battery-assembly.toml",
}
SHEET_METHODS: Final = ("rula", "reba", "owas", "eaws", "iso11226", "en1005_4")
LEVEL_METHODS: Final = ("rula", "reba", "owas")
SHARE_METHODS: Final = ("rula", "reba")
#: Least intersection over union for two critical intervals to be the same one.
MIN_OVERLAP: Final = 0.5
#: The sustained-level minimum of the sheet's task summary (s).
SUSTAIN_S: Final = 4.0
#: Oracle rows: the fused skeleton with its position error (against the truth) scaled by
#: these factors, to show how the sheet figures approach the truth as the error shrinks.
ERROR_SCALES: Final = (0.5, 0.25)
SOURCES: Final = (
    "fused",
    "best_single",
    "truth_entered_wrist",
    "truth_fused_gaps",
    *(f"fused_error_x{k:g}" for k in ERROR_SCALES),
    "fused_bias_only",
    "fused_noise_only",
    "fused_worker_offset_removed",
)
ORACLES: Final = SOURCES[2:]
#: Suffix of the tallies whose truth sheet covers the whole task, observed or not.
WHOLE_SUFFIX: Final = "@whole_time"
ALL_KEYS: Final = (*SOURCES, *(f"{src}{WHOLE_SUFFIX}" for src in SOURCES))
#: Targets (issue of the product owners; docs/ergonomics.md, *Sheet-level figures*).
TARGETS: Final = {
    "action_level_agreement": 0.95,
    "time_share_mae_pp": 5.0,
    "critical_recall": 0.95,
    "critical_precision": 0.9,
}


@dataclass(frozen=True)
class Sheet:
    """What the sheet of one task says (the parts this benchmark compares)."""

    levels: dict[str, float]
    shares: dict[str, dict[float, float]]
    eaws_points: float
    critical: list[tuple[str, str, str, float, float, float]]
    reach: dict[str, bool]
    frame_levels: dict[str, FloatArray]


@dataclass(frozen=True)
class TaskWindowSpec:
    """One task window of one worker: activity, start and end (s from the session start)."""

    session: str
    person: str
    activity: str
    start_s: float
    end_s: float


def task_windows(scenario: Any, seconds: float) -> list[TaskWindowSpec]:
    """Every scripted work bout of at least :data:`MIN_TASK_S` of every worker."""
    from tracking.sim.motions import compile_script

    out = []
    for w in scenario.workers:
        segs = compile_script(w.script, w.start, float(np.radians(w.facing_deg)), seconds)
        for seg in segs:
            t1 = min(seg.t1, seconds)
            if seg.activity in NOT_TASKS or t1 - seg.t0 < MIN_TASK_S:
                continue
            out.append(TaskWindowSpec(scenario.name, w.person_id, seg.activity, seg.t0, t1))
    return out


def _station_file(name: str) -> StationInput:
    with resources.as_file(resources.files("ergonomics") / "stations" / name) as path:
        return load_station(path)


def task_station(activity: str, *, wrist_measured: bool = False) -> StationInput:
    """The entered data of a task: its use case station's first task as the defaults (no
    window), the station's reach targets and cycle time; else the plain defaults."""
    name = ACTIVITY_STATIONS.get(activity)
    if name is None:
        base = StationInput(name=activity, cycle_time_s=60.0)
        task = TaskInput()
    else:
        base = _station_file(name)
        task = base.tasks[0] if base.tasks else base.defaults
        task = dataclasses.replace(task, name=activity, start_s=None, end_s=None)
        base = dataclasses.replace(base, tasks=(), postures=(), lifts=())
    if wrist_measured:
        task = dataclasses.replace(
            task,
            wrist_measured=True,
            wrist_bend_deg=None,
            entered_fields=task.entered_fields | {"wrist_measured"},
        )
    return dataclasses.replace(base, defaults=task)


def sheet_of(series: JointSeries, station: StationInput) -> Sheet | None:
    """The sheet of one task window (``None`` where the source has no skeleton to score)."""
    try:
        a = analyze_series(series, station, methods=SHEET_METHODS)
    except ValidationError:
        return None  # e.g. core joints never tracked in the window
    return _sheet(a)


def _sheet(a: Analysis) -> Sheet:
    t_s = a.angles.t_s
    dt = frame_durations(t_s)
    summary = a.summaries[0].methods
    levels = {}
    for m in LEVEL_METHODS:
        worst = summary[m].worst_sustained
        levels[m] = float("nan") if worst is None else float(worst.level)
    shares: dict[str, dict[float, float]] = {}
    for m in SHARE_METHODS:
        score = a.frames.methods[m].score
        known = np.isfinite(score)
        total = float(dt[known].sum())
        shares[m] = (
            {float(s): float(dt[score == s].sum()) / total for s in np.unique(score[known])}
            if total > 0
            else {}
        )
    eaws_points = float(a.eaws.postures.total) if a.eaws is not None else float("nan")
    critical = [
        (c.method, c.item, str(c.kind), c.start_s, c.end_s, c.duration_s) for c in a.critical
    ]
    reach = {r.target: bool(r.reached) for r in a.reach}
    frame_levels = {m: a.frames.methods[m].level for m in LEVEL_METHODS}
    return Sheet(levels, shares, eaws_points, critical, reach, frame_levels)


def _iou(a: tuple[float, float], b: tuple[float, float]) -> float:
    inter = max(0.0, min(a[1], b[1]) - max(a[0], b[0]))
    union = max(a[1], b[1]) - min(a[0], b[0])
    return inter / union if union > 0 else 0.0


def match_intervals(
    truth: Sequence[tuple[str, str, str, float, float, float]],
    source: Sequence[tuple[str, str, str, float, float, float]],
    min_overlap: float = MIN_OVERLAP,
) -> list[tuple[int, int]]:
    """Pairs ``(truth index, source index)`` of the same method, item and kind overlapping by
    at least ``min_overlap`` (IoU), greedily by overlap; each interval in one pair at most."""
    cands = []
    for i, t in enumerate(truth):
        for j, s in enumerate(source):
            if t[:3] == s[:3]:
                iou = _iou((t[3], t[4]), (s[3], s[4]))
                if iou >= min_overlap:
                    cands.append((iou, i, j))
    used_t: set[int] = set()
    used_s: set[int] = set()
    pairs = []
    for _, i, j in sorted(cands, reverse=True):
        if i not in used_t and j not in used_s:
            used_t.add(i)
            used_s.add(j)
            pairs.append((i, j))
    return pairs


@dataclass
class SheetTally:
    """Running sums of the sheet comparisons of one source (see the module doc)."""

    level_pairs: int = 0
    level_same: int = 0
    level_same_by_method: dict[str, int] = field(default_factory=dict)
    share_err: dict[str, list[float]] = field(default_factory=dict)
    eaws_abs: list[float] = field(default_factory=list)
    eaws_truth: list[float] = field(default_factory=list)
    crit_truth: int = 0
    crit_source: int = 0
    crit_matched: int = 0
    hold_err: list[float] = field(default_factory=list)
    reach_pairs: int = 0
    reach_same: int = 0
    frame_same: dict[str, int] = field(default_factory=dict)
    frame_total: dict[str, int] = field(default_factory=dict)
    tasks: int = 0
    task_s: float = 0.0
    unobserved_s: float = 0.0
    unassessable_tasks: int = 0

    def add(self, truth: Sheet, src: Sheet | None) -> None:
        """Compare one task's sheet with the truth's."""
        self.tasks += 1
        for m in LEVEL_METHODS:
            t = truth.levels[m]
            s = src.levels[m] if src is not None else -1.0
            same = (math.isnan(t) and math.isnan(s)) or t == s
            self.level_pairs += 1
            self.level_same += int(same)
            self.level_same_by_method[m] = self.level_same_by_method.get(m, 0) + int(same)
        for m in SHARE_METHODS:
            ts = truth.shares[m]
            ss = src.shares[m] if src is not None else {}
            keys = set(ts) | set(ss)
            err = (
                float(np.mean([abs(ts.get(k, 0.0) - ss.get(k, 0.0)) for k in keys])) * 100.0
                if keys and ss
                else 100.0
            )
            self.share_err.setdefault(m, []).append(err)
        if np.isfinite(truth.eaws_points):
            sp = src.eaws_points if src is not None else 0.0
            self.eaws_abs.append(abs(sp - truth.eaws_points))
            self.eaws_truth.append(truth.eaws_points)
        crit_s = src.critical if src is not None else []
        pairs = match_intervals(truth.critical, crit_s)
        self.crit_truth += len(truth.critical)
        self.crit_source += len(crit_s)
        self.crit_matched += len(pairs)
        self.hold_err += [abs(truth.critical[i][5] - crit_s[j][5]) for i, j in pairs]
        for target, reached in truth.reach.items():
            self.reach_pairs += 1
            self.reach_same += int(src is not None and src.reach.get(target) == reached)
        for m in LEVEL_METHODS:
            tl = truth.frame_levels[m]
            known = np.isfinite(tl)
            sl = src.frame_levels[m] if src is not None else np.full(tl.shape, np.nan)
            self.frame_same[m] = self.frame_same.get(m, 0) + int((sl[known] == tl[known]).sum())
            self.frame_total[m] = self.frame_total.get(m, 0) + int(known.sum())

    def figures(self) -> dict[str, Any]:
        """The figures of the module doc (NaN where undefined)."""
        nan = float("nan")

        def ratio(a: float, b: float) -> float:
            return a / b if b else nan

        return {
            "action_level_agreement": ratio(self.level_same, self.level_pairs),
            "action_level_agreement_by_method": {
                m: ratio(v, self.tasks) for m, v in self.level_same_by_method.items()
            },
            "time_share_mae_pp": {
                m: float(np.mean(v)) if v else nan for m, v in self.share_err.items()
            },
            "eaws_posture_points_error": {
                "absolute": float(np.mean(self.eaws_abs)) if self.eaws_abs else nan,
                "relative": ratio(float(np.sum(self.eaws_abs)), float(np.sum(self.eaws_truth))),
            },
            "critical_recall": ratio(self.crit_matched, self.crit_truth),
            "critical_precision": ratio(self.crit_matched, self.crit_source),
            "holding_time_error_s": float(np.mean(self.hold_err)) if self.hold_err else nan,
            "reach_agreement": ratio(self.reach_same, self.reach_pairs),
            "frame_agreement": {
                m: ratio(self.frame_same[m], self.frame_total[m]) for m in self.frame_same
            },
            "tasks": self.tasks,
            "critical_intervals_truth": self.crit_truth,
            "unobserved_share": ratio(self.unobserved_s, self.task_s),
            "unassessable_tasks": self.unassessable_tasks,
        }


def skeletons(scenario: Any, seconds: float, seed: int, *, single_sensor: str | None = None) -> Any:
    """Simulate ``scenario`` (its own error model), fuse it on the true registration and
    collect the truth, fused and best-single skeletons per worker on the fused instants, by the
    rules of ``bench ergonomics`` (:func:`ergonomics.bench.scenario_skeletons`);
    ``single_sensor`` names the one camera instead of the best one."""
    from ergonomics import bench
    from tracking.fusion.align import AlignConfig
    from tracking.fusion.bench import truth_registration
    from tracking.fusion.engine import FusionConfig
    from tracking.fusion.metrics import observed_at, truth_at
    from tracking.fusion.offline import fuse_recording
    from tracking.sim import simulate

    rec = simulate(scenario, seconds=seconds, seed=seed)
    assert rec.truth is not None
    c2w, clocks = truth_registration(rec)
    cfg = FusionConfig(align=AlignConfig(latency_ns=bench.FUSION_LATENCY_NS))
    fused, _ = fuse_recording(rec, c2w, clocks, cfg)
    ts = fused.streams[bench.FUSION_SENSOR_ID].timestamp_ns
    truth = truth_at(rec.truth.persons, ts)
    observed = observed_at(rec, ts)
    views = bench._camera_views(rec, ts)
    # Observed means a sensor delivered the worker's trunk: a body without its core joints
    # (a few limbs at the edge of a view) has no posture to assess.
    core = list(CORE_JOINTS)
    for person in observed:
        trunk_seen = np.zeros(ts.size, dtype=bool)
        for per in views.values():
            if person in per:
                trunk_seen |= np.isfinite(per[person][0][:, core]).all(axis=(1, 2))
        observed[person] = observed[person] & trunk_seen
    single = {}
    for person in truth:
        ranked = []
        for sid, per in views.items():
            if person in per and single_sensor in (None, sid):
                err, seen = bench._mpjpe_and_seen(per[person][0], truth[person], observed[person])
                ranked.append((seen < bench.MIN_SEEN, err, -seen, sid))
        if ranked:
            single[person] = views[min(ranked)[3]][person]
        else:
            empty = np.full((ts.size, N_JOINTS, 3), np.nan)
            single[person] = (empty, np.zeros((ts.size, N_JOINTS), dtype=np.uint8))
    return bench.SourceSkeletons(
        scenario.name,
        ts,
        truth,
        bench._fused_by_person(fused, ts, truth),
        single,
        observed,
        {},
        [],
    )


def session_sheets(
    session: str, seconds: float, seed: int, error_model: str
) -> dict[str, SheetTally]:
    """Simulate, fuse and compare the sheets of every task window of one session."""
    from tracking.sim import load

    scenario = dataclasses.replace(load(session, error_model=error_model), seconds=seconds)
    return compare_sheets(skeletons(scenario, seconds, seed), task_windows(scenario, seconds))


def compare_sheets(sk: Any, windows: Sequence[TaskWindowSpec]) -> dict[str, SheetTally]:
    """The sheets of every task window of one session's skeletons (:func:`skeletons`) against
    the truth's, one tally per source of :data:`ALL_KEYS`."""
    tallies = {key: SheetTally() for key in ALL_KEYS}
    ts = sk.timestamp_ns
    rel = ts / 1e9  # the script's times are on the reference clock, from 0
    calibrated = {
        person: remove_worker_offset(sk.truth[person], sk.fused[person][0], sk.observed[person])
        for person in sk.fused
    }
    for win in windows:
        person = win.person
        inside = (rel >= win.start_s) & (rel < win.end_s)
        if inside.sum() < 2:
            continue
        a, b = int(np.flatnonzero(inside)[0]), int(np.flatnonzero(inside)[-1]) + 1
        fused_pos, fused_states = sk.fused[person]
        raw = {
            "fused": (fused_pos, fused_states),
            "best_single": sk.single[person],
            "truth_entered_wrist": (sk.truth[person], None),
            # The truth where the fused skeleton has the joint, missing where it has not.
            "truth_fused_gaps": (
                np.where(np.isfinite(fused_pos), sk.truth[person], np.nan),
                fused_states,
            ),
        }
        for k in ERROR_SCALES:
            scaled = sk.truth[person] + k * (fused_pos - sk.truth[person])
            raw[f"fused_error_x{k:g}"] = (scaled, fused_states)
        seen = sk.observed[person]
        # Only frames a:b are scored; outside them the split rows keep the fused skeleton.
        for key, part in zip(
            ("fused_bias_only", "fused_noise_only"),
            split_error(sk.truth[person][a:b], fused_pos[a:b], seen[a:b]),
            strict=True,
        ):
            pos = np.array(fused_pos)
            pos[a:b] = part
            raw[key] = (pos, fused_states)
        raw["fused_worker_offset_removed"] = (calibrated[person], fused_states)
        dt = frame_durations(rel[a:b])
        task_s, unobserved_s = float(dt.sum()), float(dt[~seen[a:b]].sum())
        entered = task_station(win.activity)
        measured = task_station(win.activity, wrist_measured=True)
        for suffix, mask in (("", seen), (WHOLE_SUFFIX, None)):
            ref = sheet_of(_masked(ts, sk.truth[person], None, mask, a, b), measured)
            for src, (pos, states) in raw.items():
                tally = tallies[f"{src}{suffix}"]
                tally.task_s += task_s
                tally.unobserved_s += unobserved_s
                if ref is None or task_s - (unobserved_s if mask is not None else 0.0) < MIN_TASK_S:
                    tally.unassessable_tasks += 1
                    continue
                tally.add(ref, sheet_of(_masked(ts, pos, states, mask, a, b), entered))
    return tallies


def split_error(
    truth: FloatArray, source: FloatArray, observed: np.ndarray
) -> tuple[FloatArray, FloatArray]:
    """``(bias_only, noise_only)``, each ``(T, 25, 3)``: the truth plus one part of the source's
    joint position error ``source - truth`` over one task window.

    The bias is, per joint and axis, the median error over the frames where ``observed`` and
    the source has the joint (a constant for the task: the offset that lasts as long as the
    worker's posture and view do); the noise is the error minus it. Both are missing wherever
    the source is, so coverage stays the source's.
    """
    err = np.asarray(source, dtype=np.float64) - truth
    keep = observed[:, None, None] & np.isfinite(err)
    counted = np.where(keep, err, np.nan)
    has = keep.any(axis=0)
    bias = np.zeros(err.shape[1:])
    if has.any():
        bias[has] = np.nanmedian(counted[:, has], axis=0)
    missing = ~np.isfinite(source)
    bias_only = np.where(missing, np.nan, truth + bias)
    noise_only = np.where(missing, np.nan, truth + (err - bias))
    return np.asarray(bias_only), np.asarray(noise_only)


def remove_worker_offset(truth: FloatArray, source: FloatArray, observed: np.ndarray) -> FloatArray:
    """``(T, 25, 3)``: ``source`` less the worker's constant offset of each joint in the body
    frame, an oracle (it reads the truth) for the ceiling of a per-worker calibration.

    The body frame is the truth's pelvis frame (:func:`ergonomics.angles.frames.body_frames`:
    the hip line made horizontal, the vertical, forward), so an offset fixed to the body stays
    fixed as the worker turns. The offset is, per joint and axis of that frame, the median of
    ``source - truth`` over the frames where ``observed`` and the source has the joint, over the
    whole recording; a joint never observed keeps its error. Missing where ``source`` is.
    """
    from ergonomics.angles.frames import body_frames

    src = np.asarray(source, dtype=np.float64)
    frames = body_frames(np.asarray(truth, dtype=np.float64), np.array([0.0, 1.0, 0.0]))
    # (T, 3, 3), columns the body axes in world coordinates: body_to_world per frame.
    body_to_world = np.stack([frames.pelvis_right, frames.up, frames.pelvis_forward], axis=-1)
    err_body = np.einsum("tab,tja->tjb", body_to_world, src - truth)
    keep = observed[:, None, None] & np.isfinite(err_body)
    has = keep.any(axis=0)
    offset = np.zeros(err_body.shape[1:])
    if has.any():
        offset[has] = np.nanmedian(np.where(keep, err_body, np.nan)[:, has], axis=0)
    correction = np.einsum("tab,jb->tja", body_to_world, offset)
    return np.asarray(np.where(np.isfinite(src), src - np.nan_to_num(correction), np.nan))


def _masked(
    ts: np.ndarray,
    positions: np.ndarray,
    states: np.ndarray | None,
    observed: np.ndarray | None,
    a: int,
    b: int,
) -> JointSeries:
    """Frames ``a:b`` of a skeleton, every joint missing where ``observed`` is False."""
    pos = positions[a:b]
    if observed is not None:
        pos = np.where(observed[a:b, None, None], pos, np.nan)
    return clean_series(ts[a:b], pos, None if states is None else states[a:b])


def run(
    seeds: Sequence[int] = EVALUATION_SEEDS,
    error_models: Sequence[str] = ERROR_MODELS,
    sessions: Sequence[tuple[str, float]] = SESSIONS,
    *,
    static: Callable[[Sequence[int]], dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Every figure per error model and seed, their spread, and the static test."""
    per: dict[str, dict[str, list[dict[str, Any]]]] = {}
    for model in error_models:
        for seed in seeds:
            total = {key: SheetTally() for key in ALL_KEYS}
            for name, seconds in sessions:
                for key, tally in session_sheets(name, seconds, seed, model).items():
                    _merge(total[key], tally)
            for key in ALL_KEYS:
                per.setdefault(model, {}).setdefault(key, []).append(total[key].figures())
    by_model = {
        model: {src: _spread_figures(rows) for src, rows in srcs.items()}
        for model, srcs in per.items()
    }
    top_model = DEFAULT_ERROR_MODEL if DEFAULT_ERROR_MODEL in by_model else next(iter(by_model))
    out: dict[str, Any] = {
        src: _medians(by_model[top_model][src]) for src in ("fused", "best_single")
    }
    out["oracle"] = {src: _medians(by_model[top_model][src]) for src in ORACLES}
    out["whole_time"] = {
        src: _medians(by_model[top_model][f"{src}{WHOLE_SUFFIX}"])
        for src in ("fused", "best_single")
    }
    out["seeds"] = list(seeds)
    out["error_models"] = list(error_models)
    out["by_error_model"] = by_model
    out["sessions"] = [f"{Path(n).stem} {s:g} s" for n, s in sessions]
    out["targets"] = dict(TARGETS)
    if static is not None:
        out["static"] = static(seeds)
    return out


def _merge(into: SheetTally, other: SheetTally) -> None:
    for f in dataclasses.fields(SheetTally):
        a, b = getattr(into, f.name), getattr(other, f.name)
        if isinstance(a, (int, float)):
            setattr(into, f.name, a + b)
        elif isinstance(a, list):
            a.extend(b)
        else:
            for k, v in b.items():
                if isinstance(v, list):
                    a.setdefault(k, []).extend(v)
                else:
                    a[k] = a.get(k, 0) + v


def _spread_figures(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Each figure's :func:`~tracking.evaluation.spread` over the seeds (nested dicts kept)."""

    def walk(values: list[Any]) -> Any:
        if isinstance(values[0], Mapping):
            return {k: walk([v[k] for v in values]) for k in values[0]}
        return spread([float(v) for v in values])

    return {k: walk([r[k] for r in rows]) for k in rows[0]}


def _medians(spread_figures: Mapping[str, Any]) -> dict[str, Any]:
    def walk(node: Any) -> Any:
        if isinstance(node, Mapping) and "median" in node and "per_seed" in node:
            return node["median"]
        return {k: walk(v) for k, v in node.items()}

    return {k: walk(v) for k, v in spread_figures.items()}


def levels_table_rows(result: Mapping[str, Any]) -> list[tuple[str, ...]]:
    """(figure, fused, best single, oracles..., target) rows of the printed table."""

    def fmt(v: Any) -> str:
        return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3f}"

    rows = []
    for key, label in (
        ("action_level_agreement", "action level agreement per task"),
        (("time_share_mae_pp", "rula"), "time share per RULA score, MAE pp"),
        (("time_share_mae_pp", "reba"), "time share per REBA score, MAE pp"),
        (("eaws_posture_points_error", "absolute"), "EAWS posture points, abs. error"),
        (("eaws_posture_points_error", "relative"), "EAWS posture points, rel. error"),
        ("critical_recall", "critical postures recall (IoU >= 0.5)"),
        ("critical_precision", "critical postures precision"),
        ("holding_time_error_s", "holding time error, s"),
        ("reach_agreement", "reach verdicts agreement"),
        (("frame_agreement", "rula"), "frame-level RULA agreement (secondary)"),
        (("frame_agreement", "reba"), "frame-level REBA agreement (secondary)"),
        (("frame_agreement", "owas"), "frame-level OWAS agreement (secondary)"),
    ):

        def get(d: Mapping[str, Any], k: Any = key) -> Any:
            return d[k[0]][k[1]] if isinstance(k, tuple) else d[k]

        target = TARGETS.get(key if isinstance(key, str) else key[0])
        rows.append(
            (
                label,
                fmt(get(result["fused"])),
                fmt(get(result["best_single"])),
                *(fmt(get(result["oracle"][o])) for o in ORACLES),
                "" if target is None else f"{target:g}",
            )
        )
    return rows


def report(result: Mapping[str, Any], console: Any) -> None:
    """Print the sheet figures (default error model, median over seeds) and the static test."""
    from rich.table import Table

    for model in result["error_models"]:
        figures = {
            "fused": _medians(result["by_error_model"][model]["fused"]),
            "best_single": _medians(result["by_error_model"][model]["best_single"]),
            "oracle": {o: _medians(result["by_error_model"][model][o]) for o in ORACLES},
        }
        table = Table(
            title=f"sheets vs the truth's sheets over the observed time, {model}, "
            f"median over seeds "
            f"{', '.join(str(s) for s in result['seeds'])}"
        )
        oracle_cols = ("oracle: truth, entered wrist", *(f"oracle: {o}" for o in ORACLES[1:]))
        for col in ("figure", "fused", "best single", *oracle_cols, "target"):
            table.add_column(col, justify="left" if col == "figure" else "right")
        for row in levels_table_rows(figures):
            table.add_row(*row)
        console.print(table)
        fig = figures["fused"]
        whole = {
            k: _medians(result["by_error_model"][model][f"{k}{WHOLE_SUFFIX}"])
            for k in ("fused", "best_single")
        }
        console.print(
            f"{model}: sheets over the observed time; {fig['tasks']:g} tasks per seed, "
            f"{fig['unobserved_share']:.1%} of the task time observed by no sensor, "
            f"{fig['unassessable_tasks']:g} tasks observed < {MIN_TASK_S:g} s left out. "
            f"Over the whole task time: action level agreement fused "
            f"{whole['fused']['action_level_agreement']:.3f}, best single "
            f"{whole['best_single']['action_level_agreement']:.3f}; time share MAE RULA "
            f"{whole['fused']['time_share_mae_pp']['rula']:.1f} pp / "
            f"{whole['best_single']['time_share_mae_pp']['rula']:.1f} pp; critical recall "
            f"{whole['fused']['critical_recall']:.3f} / "
            f"{whole['best_single']['critical_recall']:.3f}"
        )
    static = result.get("static")
    if static:
        from ergonomics.static_bench import report as static_report

        static_report(static, console)
