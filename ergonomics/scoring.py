"""Per-frame scores of every method, vectorised: one pass of table lookups over ``T`` frames.

Expert inputs become per-frame arrays first (:func:`frame_inputs`: each frame takes the values
of the task window it lies in, else the station defaults); then each method scores both sides
and keeps the worse side per frame.

The angles are first replaced by their running median over
:attr:`~ergonomics.angles.thresholds.Thresholds.posture_window_s` (1 s,
:mod:`ergonomics.angles.smoothing`): the methods score held postures, and every source goes
through the same filter here.

Items Kinect v2 cannot measure reliably fall back to entered values, and say so in the
provenance (as the methods note advises: "gate each scored item on joint tracking confidence,
and fall back to expert input when tracking is lost"): the neck twist needs joint orientations
(entered default "not twisted" where they are missing); wrist twist and deviation are always
entered; the wrist bend is entered (default neutral, :data:`WRIST_DEFAULT_DEG`) unless the task
asks for it measured (:attr:`ergonomics.inputs.TaskInput.wrist_measured`), and then it is
measured only where the hand joints are all Tracked; the legs, where the knees or ankles that decide
them are not tracked (occluded by the car body, say), take the entered default of standing on
both straight legs (:data:`LEGS_DEFAULT_UNBALANCED`, :data:`OWAS_LEGS_DEFAULT`). The parts
``wrist_entered`` and ``legs_entered`` say per frame where a default was used. Core items
(trunk, neck flexion, upper arm, elbow) propagate ``NaN``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ergonomics._arrays import (
    FloatArray,
    constant_run_duration_s,
    either,
    flag,
    increases,
    rolling_rate_per_min,
)
from ergonomics.angles.body import BodyAngles
from ergonomics.angles.flags import PostureFlags, posture_flags
from ergonomics.angles.smoothing import smooth_angles
from ergonomics.angles.thresholds import Thresholds
from ergonomics.inputs import FROM_FORCE, StationInput, TaskInput
from ergonomics.methods import eaws, en1005_4, iso11226, owas, reba, rula
from ergonomics.methods.zones import ZONE_NAMES, ZoneSeries
from ergonomics.tasks import marked_tasks
from tracking.errors import ValidationError

#: Methods scored per frame (NIOSH screens lifts, see :mod:`ergonomics.screening`).
FRAME_METHODS: Final = ("rula", "reba", "owas", "eaws", "iso11226", "en1005_4")
ALL_METHODS: Final = (*FRAME_METHODS, "niosh")
#: Wrist bend (deg) scored where it is neither entered nor measurable: neutral (RULA wrist 1,
#: REBA wrist 1), the entered default of :class:`ergonomics.inputs.TaskInput`.
WRIST_DEFAULT_DEG: Final = 0.0
#: Where the RULA and REBA wrist bend comes from (the provenance of their wrist item).
WRIST_PROVENANCE: Final = (
    "entered wrist bend (default neutral); measured (low confidence) only where the task sets "
    "wrist_measured and Elbow, Wrist, Hand and HandTip are Tracked (per frame in wrist_entered)"
)
#: Legs scored where the joints that decide them (knees, ankles) are not tracked, for example
#: behind the car body: standing on both legs, balanced (RULA legs 1, REBA unilateral 0), knees
#: straight (REBA knee 0°), OWAS legs 2 "standing on both straight legs" (7 where the pelvis
#: speed says walking). The methods note's rule: fall back to expert input when tracking is lost.
LEGS_DEFAULT_UNBALANCED: Final = 0.0
LEGS_DEFAULT_KNEE_DEG: Final = 0.0
OWAS_LEGS_DEFAULT: Final = 2.0


def check_methods(methods: Sequence[str] | None) -> tuple[str, ...]:
    """The requested methods, validated; ``None`` or ``["all"]`` means all of them."""
    if methods is None or list(methods) == ["all"]:
        return ALL_METHODS
    names = tuple(m.strip().lower().replace("-", "_") for m in methods if m.strip())
    unknown = [m for m in names if m not in ALL_METHODS]
    if unknown or not names:
        raise ValidationError(
            f"methods: unknown method(s) {', '.join(repr(m) for m in unknown) or '(none given)'}; "
            f"known: {', '.join(ALL_METHODS)}"
        )
    return names


@dataclass(frozen=True, eq=False)
class FrameInputs:
    """Entered values per frame, ``(T,)`` float (booleans as 0/1, ``muscle_use`` NaN = derive).

    ``load_kg`` is the mass handled (EAWS); ``scored_load_kg`` the load RULA, REBA and OWAS
    score, ``max(load_kg, force_n / g)`` (:attr:`ergonomics.inputs.TaskInput.scored_load_kg`).
    """

    load_kg: FloatArray
    scored_load_kg: FloatArray
    sustained_load: FloatArray
    shock: FloatArray
    coupling: FloatArray
    arm_supported: FloatArray
    trunk_supported: FloatArray
    seated: FloatArray
    back_support: FloatArray
    wrist_twist: FloatArray
    wrist_deviated: FloatArray
    wrist_bend_deg: FloatArray
    wrist_measured: FloatArray
    muscle_use: FloatArray
    rapid_changes: FloatArray


def _task_values(task: TaskInput) -> dict[str, float]:
    return {
        "load_kg": task.load_kg,
        "scored_load_kg": task.scored_load_kg,
        "sustained_load": float(task.load_pattern in ("static", "repeated")),
        "shock": float(task.shock),
        "coupling": reba.coupling_score(task.coupling),
        "arm_supported": float(task.arm_supported),
        "trunk_supported": float(task.trunk_supported),
        "seated": float(task.seated),
        "back_support": float(task.back_support),
        "wrist_twist": float(task.wrist_twist_end_of_range),
        "wrist_deviated": float(task.wrist_deviated),
        "wrist_bend_deg": np.nan if task.wrist_bend_deg is None else float(task.wrist_bend_deg),
        "wrist_measured": float(task.wrist_measured),
        "muscle_use": np.nan if task.muscle_use is None else float(task.muscle_use),
        "rapid_changes": float(task.rapid_changes),
    }


def frame_inputs(station: StationInput, t_s: FloatArray) -> FrameInputs:
    """Per-frame arrays of the entered values (later tasks win where windows overlap)."""
    values = {k: np.full(t_s.shape, v) for k, v in _task_values(station.defaults).items()}
    for window, task in zip(marked_tasks(station, t_s), station.tasks, strict=True):
        inside = window.mask(t_s)
        for k, v in _task_values(task).items():
            values[k][inside] = v
    return FrameInputs(**values)


@dataclass(frozen=True, eq=False)
class MethodFrames:
    """One method over ``T`` frames.

    ``score`` is the method's main per-frame result (RULA grand score, REBA score, OWAS action
    category, ISO/EN worst zone), ``level`` its action level/category, ``parts`` the subscores
    of the worse side, ``provenance`` where each part came from.
    """

    method: str
    score: FloatArray
    level: FloatArray
    level_names: Mapping[int, str]
    parts: Mapping[str, FloatArray]
    provenance: Mapping[str, str]
    critical_level: float
    hold_s: float


@dataclass(frozen=True, eq=False)
class FrameScores:
    """All per-frame results of one series."""

    angles: BodyAngles
    flags: PostureFlags
    inputs: FrameInputs
    methods: Mapping[str, MethodFrames]
    zones: Mapping[str, list[ZoneSeries]] = field(default_factory=dict)
    eaws_line: FloatArray | None = None
    thresholds: Thresholds = field(default_factory=Thresholds)


def _worse_side(scores: FloatArray) -> np.ndarray:
    """``(T,)`` index of the side with the higher score (NaN counts lowest)."""
    return np.asarray(np.argmax(np.nan_to_num(scores, nan=-np.inf), axis=1))


def _pick(per_side: Sequence[FloatArray], side: np.ndarray) -> FloatArray:
    """Per frame, the value of side ``side`` (``(T,)`` indices into ``per_side``)."""
    if len(per_side) == 2:  # a plain select: several times cheaper than gathering a stack
        return np.asarray(np.where(side == 1, per_side[1], per_side[0]))
    return np.asarray(np.choose(side, per_side))


def _worse_side_parts(sides: Sequence[Any], key: str) -> tuple[FloatArray, dict[str, FloatArray]]:
    """Per frame, ``key`` and every other field of the side whose ``key`` is higher.

    ``sides`` are the left and right score dataclasses of one method; the parts dict also
    holds ``side`` (0 left, 1 right) and leaves out ``key`` and the action level.
    """
    side = _worse_side(np.stack([getattr(r, key) for r in sides], axis=1))
    names = [f.name for f in dataclasses.fields(sides[0]) if f.name not in (key, "action_level")]
    parts = {n: _pick([getattr(r, n) for r in sides], side) for n in names}
    parts["side"] = side.astype(np.float64)
    return _pick([getattr(r, key) for r in sides], side), parts


def _upper_arm(a: BodyAngles, f: PostureFlags, inp: FrameInputs, s: int) -> FloatArray:
    """RULA/REBA upper-arm score of side ``s`` (the two methods share the item)."""
    return rula.upper_arm_score(
        a.upper_arm_flexion_deg[:, s],
        raised=f.shoulder_raised[:, s],
        abducted=f.arm_abducted[:, s],
        supported=inp.arm_supported,
    )


def _wrist_measured(a: BodyAngles, inp: FrameInputs) -> npt.NDArray[np.bool_]:
    """``(T, 2)`` where the wrist bend is scored as measured: the task asks for it, nothing is
    entered, and the hand joints are all Tracked (:func:`ergonomics.angles.wrist.wrist_bend`)."""
    asked = (inp.wrist_measured == 1.0) & np.isnan(inp.wrist_bend_deg)
    return np.asarray(asked[:, None] & ~np.isnan(a.wrist_bend_deg))


def _wrist_bend(a: BodyAngles, inp: FrameInputs, s: int) -> FloatArray:
    """Wrist bend of side ``s`` (deg): measured where :func:`_wrist_measured`, else the entered
    value, else the entered default :data:`WRIST_DEFAULT_DEG`."""
    entered = np.where(np.isnan(inp.wrist_bend_deg), WRIST_DEFAULT_DEG, inp.wrist_bend_deg)
    return np.where(_wrist_measured(a, inp)[:, s], a.wrist_bend_deg[:, s], entered)


def _measured_or_entered(measured: FloatArray, fallback: float = 0.0) -> FloatArray:
    return np.where(np.isnan(measured), fallback, measured)


def _wrist_entered(a: BodyAngles, inp: FrameInputs, side: np.ndarray) -> FloatArray:
    """``(T,)`` 1.0 where the scored side's wrist bend is entered (given, or the default),
    0.0 where it is measured."""
    both = _wrist_measured(a, inp)
    measured = np.where(side == 1, both[:, 1], both[:, 0])
    return np.asarray((~measured).astype(np.float64))


def _muscle_use(
    posture: FloatArray, t_s: FloatArray, override: FloatArray, static_s: float
) -> FloatArray:
    hold = constant_run_duration_s(posture, t_s)
    rep = rolling_rate_per_min(increases(posture), t_s)
    derived = rula.muscle_use_score(hold, rep, static_threshold_s=static_s)
    return np.where(np.isnan(override), np.where(np.isnan(posture), np.nan, derived), override)


def _force_load(inp: FrameInputs) -> FloatArray:
    inter = rula.force_load_score(inp.scored_load_kg, "intermittent")
    sust = rula.force_load_score(inp.scored_load_kg, "repeated")
    return np.where(inp.shock == 1.0, 3.0, np.where(inp.sustained_load == 1.0, sust, inter))


def _neck_tolerance_note(tol_deg: float) -> str:
    """The neck provenance's note on the extension tolerance option (empty when not used)."""
    if tol_deg <= 0:
        return ""
    return (
        f"; option: neck extension up to {tol_deg:g}° scored as neutral (noise tolerance, "
        "not the paper)"
    )


def score_rula(
    a: BodyAngles,
    f: PostureFlags,
    inp: FrameInputs,
    static_s: float,
    *,
    neck_extension_tol_deg: float = 0.0,
) -> MethodFrames:
    """RULA per frame, the worse arm per frame."""
    neck_twist = _measured_or_entered(f.neck_twisted)
    neck = rula.neck_score(
        a.neck_flexion_deg,
        twisted=neck_twist,
        side_bent=f.neck_side_bent,
        extension_tol_deg=neck_extension_tol_deg,
    )
    trunk = rula.trunk_score(
        a.trunk_flexion_deg, twisted=f.trunk_twisted, side_bent=f.trunk_side_bent
    )
    unbalanced = either(f.unilateral, f.kneeling)
    legs_entered = np.isnan(unbalanced) & (inp.seated != 1.0)
    legs = np.where(
        inp.seated == 1.0,
        1.0,
        rula.legs_score(_measured_or_entered(unbalanced, LEGS_DEFAULT_UNBALANCED)),
    )
    force = _force_load(inp)
    sides = []
    for s in (0, 1):
        ua = _upper_arm(a, f, inp, s)
        la = rula.lower_arm_score(
            a.elbow_flexion_deg[:, s],
            across_or_out=either(f.across_midline[:, s], f.out_to_side[:, s]),
        )
        wr = rula.wrist_score(_wrist_bend(a, inp, s), deviated=inp.wrist_deviated)
        wt = 1.0 + inp.wrist_twist
        posture_a = rula.table_a(ua, la, wr, wt)
        mu = _muscle_use(posture_a, a.t_s, inp.muscle_use, static_s)
        sides.append(
            rula.rula(
                upper_arm=ua,
                lower_arm=la,
                wrist=wr,
                wrist_twist=wt,
                neck=neck,
                trunk=trunk,
                legs=legs,
                muscle_use=mu,
                force_load=force,
            )
        )
    grand, parts = _worse_side_parts(sides, "grand")
    parts["wrist_entered"] = _wrist_entered(a, inp, parts["side"].astype(np.int64))
    parts["legs_entered"] = legs_entered.astype(np.float64)
    prov = {
        "upper_arm": "measured angles + derived raised/abducted flags + entered support",
        "lower_arm": "measured elbow angle + derived midline/side flag",
        "wrist": f"{WRIST_PROVENANCE} + entered deviation",
        "wrist_twist": "entered (Kinect v2 cannot see wrist twist)",
        "neck": "measured flexion/side bend; twist measured from orientations, else entered 0"
        + _neck_tolerance_note(neck_extension_tol_deg),
        "trunk": "measured",
        "legs": (
            "derived from ankle heights and knees; entered seated; entered default "
            "(balanced) where they are not tracked (per frame in legs_entered)"
        ),
        "muscle_use": "derived (held > static threshold or >= 4/min) unless entered",
        "force_load": "entered load and pattern",
    }
    return MethodFrames(
        "rula",
        grand,
        rula.action_level(grand),
        rula.ACTION_LEVEL_TEXT,
        parts,
        prov,
        critical_level=3.0,
        hold_s=static_s,
    )


def score_reba(
    a: BodyAngles,
    f: PostureFlags,
    inp: FrameInputs,
    static_s: float,
    *,
    neck_extension_tol_deg: float = 0.0,
) -> MethodFrames:
    """REBA per frame, the worse arm per frame."""
    trunk = reba.trunk_score(
        a.trunk_flexion_deg, twisted_or_side=either(f.trunk_twisted, f.trunk_side_bent)
    )
    neck_twist = _measured_or_entered(f.neck_twisted)
    neck = reba.neck_score(
        a.neck_flexion_deg,
        twisted_or_side=either(neck_twist, f.neck_side_bent),
        extension_tol_deg=neck_extension_tol_deg,
    )
    knee = np.fmax(a.knee_flexion_deg[:, 0], a.knee_flexion_deg[:, 1])
    knee = np.where(np.isnan(a.knee_flexion_deg).any(axis=1), np.nan, knee)
    unstable = np.where(f.walking == 1.0, 0.0, either(f.unilateral, f.kneeling))
    legs_entered = (np.isnan(knee) | np.isnan(unstable)) & (inp.seated != 1.0)
    legs = reba.legs_score(
        np.where(legs_entered, LEGS_DEFAULT_KNEE_DEG, knee),
        unilateral_or_unstable=np.where(legs_entered, LEGS_DEFAULT_UNBALANCED, unstable),
        seated=inp.seated,
    )
    load = reba.load_score(inp.scored_load_kg) + inp.shock
    sides = []
    for s in (0, 1):
        ua = _upper_arm(a, f, inp, s)  # REBA uses the RULA bands
        la = reba.lower_arm_score(a.elbow_flexion_deg[:, s])
        wr = reba.wrist_score(
            _wrist_bend(a, inp, s), deviated_or_twisted=either(inp.wrist_deviated, inp.wrist_twist)
        )
        tb = reba.table_b(ua, la, wr)
        hold = constant_run_duration_s(reba.table_a(trunk, neck, legs) * 100 + tb, a.t_s)
        rep = rolling_rate_per_min(increases(tb), a.t_s)
        act = reba.activity_score(hold, rep, inp.rapid_changes)
        act = np.where(np.isnan(inp.muscle_use), act, inp.muscle_use + inp.rapid_changes)
        sides.append(
            reba.reba(
                trunk=trunk,
                neck=neck,
                legs=legs,
                upper_arm=ua,
                lower_arm=la,
                wrist=wr,
                load=load,
                coupling=inp.coupling,
                activity=act,
            )
        )
    score, parts = _worse_side_parts(sides, "score")
    parts["wrist_entered"] = _wrist_entered(a, inp, parts["side"].astype(np.int64))
    parts["legs_entered"] = legs_entered.astype(np.float64)
    level_names = {k: f"{reba.RISK[k + 1]}" for k in range(5)}
    prov = {
        "trunk": "measured",
        "neck": "measured; twist from orientations, else entered 0"
        + _neck_tolerance_note(neck_extension_tol_deg),
        "legs": (
            "measured knees + derived support; entered default (both legs, knees straight) "
            "where they are not tracked (per frame in legs_entered)"
        ),
        "upper_arm": "measured + derived flags",
        "lower_arm": "measured",
        "wrist": f"{WRIST_PROVENANCE} + entered twist/deviation",
        "load": "entered",
        "coupling": "entered",
        "activity": "derived (static > 1 min, > 4/min) + entered rapid changes",
    }
    return MethodFrames(
        "reba",
        score,
        reba.action_level(score),
        level_names,
        parts,
        prov,
        critical_level=3.0,
        hold_s=static_s,
    )


def score_owas(a: BodyAngles, f: PostureFlags, inp: FrameInputs, th: Thresholds) -> MethodFrames:
    """OWAS posture code and action category per frame."""
    bent = flag(a.trunk_inclination_deg > th.owas_back_bent_deg, a.trunk_inclination_deg)
    tw, lat = np.abs(a.trunk_twist_deg), np.abs(a.trunk_lateral_bend_deg)
    twisted = either(flag(tw > th.owas_back_twist_deg, tw), flag(lat > th.owas_back_twist_deg, lat))
    back = owas.back_code(bent, twisted)
    arms = owas.arms_code(f.wrist_above_shoulder[:, 0], f.wrist_above_shoulder[:, 1])
    both_bent = flag((f.knee_bent == 1.0).all(axis=1), *f.knee_bent.T)
    legs = owas.legs_code(
        seated=inp.seated,
        walking=f.walking,
        kneeling=f.kneeling,
        unilateral=f.unilateral,
        support_knee_bent=f.support_knee_bent,
        both_knees_bent=both_bent,
    )
    # Legs not tracked: walking where the pelvis speed says so, else the entered default.
    legs_entered = np.isnan(legs)
    legs = np.where(legs_entered, np.where(f.walking == 1.0, 7.0, OWAS_LEGS_DEFAULT), legs)
    load = owas.load_code(inp.scored_load_kg)
    ac = owas.action_category(back, arms, legs, load)
    parts = {
        "back": back,
        "arms": arms,
        "legs": legs,
        "load": load,
        "legs_entered": legs_entered.astype(np.float64),
    }
    prov = {
        "back": "derived from measured trunk angles",
        "arms": "derived from wrist heights",
        "legs": (
            "derived from knees, ankles, speed; entered seated; entered default (standing on "
            "both straight legs, walking by the pelvis speed) where the legs are not tracked "
            "(per frame in legs_entered)"
        ),
        "load": "entered",
    }
    return MethodFrames(
        "owas", ac, ac, owas.ACTION_TEXT, parts, prov, critical_level=3.0, hold_s=4.0
    )


def _zone_frames(method: str, zones: list[ZoneSeries]) -> MethodFrames:
    worst = np.full(zones[0].zone.shape, np.nan)
    for z in zones:
        worst = np.fmax(worst, z.zone)
    parts = {z.body_part: z.zone for z in zones}
    prov = {z.body_part: "derived from measured angles and times" for z in zones}
    return MethodFrames(
        method, worst, worst, ZONE_NAMES, parts, prov, critical_level=2.0, hold_s=4.0
    )


def eaws_lines(a: BodyAngles, f: PostureFlags, inp: FrameInputs) -> FloatArray:
    """EAWS section 1 posture line per frame."""
    return eaws.posture_line(
        trunk_flexion_deg=a.trunk_flexion_deg,
        elbows_high=either(f.elbow_above_shoulder[:, 0], f.elbow_above_shoulder[:, 1]),
        hands_above_head=either(f.wrist_above_head[:, 0], f.wrist_above_head[:, 1]),
        kneeling_or_crouching=either(f.kneeling, f.squatting),
        walking=f.walking,
        seated=inp.seated,
        back_support=inp.back_support,
    )


def score_frames(
    a: BodyAngles,
    station: StationInput | None = None,
    methods: Sequence[str] | None = None,
    thresholds: Thresholds | None = None,
) -> FrameScores:
    """Every requested per-frame method over the frames of ``a``."""
    station = station or StationInput()
    th = thresholds or Thresholds()
    names = check_methods(methods) if methods is None or list(methods) else ()
    a = smooth_angles(a, th.posture_window_s)
    f = posture_flags(a, th)
    inp = frame_inputs(station, a.t_s)
    out: dict[str, MethodFrames] = {}
    zones: dict[str, list[ZoneSeries]] = {}
    if "rula" in names:
        out["rula"] = score_rula(
            a, f, inp, station.static_threshold_s, neck_extension_tol_deg=th.neck_extension_tol_deg
        )
    if "reba" in names:
        out["reba"] = score_reba(
            a, f, inp, station.static_threshold_s, neck_extension_tol_deg=th.neck_extension_tol_deg
        )
    if "owas" in names:
        out["owas"] = score_owas(a, f, inp, th)
    if "iso11226" in names:
        supported = bool(np.all(inp.trunk_supported == 1.0))
        arm = bool(np.all(inp.arm_supported == 1.0))
        zones["iso11226"] = iso11226.assess(a, f, trunk_supported=supported, arm_supported=arm)
        out["iso11226"] = _zone_frames("iso11226", zones["iso11226"])
    if "en1005_4" in names:
        zones["en1005_4"] = en1005_4.assess(a)
        out["en1005_4"] = _zone_frames("en1005_4", zones["en1005_4"])
    line = eaws_lines(a, f, inp) if "eaws" in names else None
    return FrameScores(a, f, inp, _with_force_provenance(out, station), zones, line, th)


#: The load items of the methods that score ``scored_load_kg``.
_LOAD_ITEMS = {"rula": "force_load", "reba": "load", "owas": "load"}


def _with_force_provenance(
    methods: dict[str, MethodFrames], station: StationInput
) -> dict[str, MethodFrames]:
    """Where an entered force outweighs a task's load, the load items say so: they are then
    derived from the entered force (``force_n / g``), not the entered load."""
    forced = [t.name for t in (station.defaults, *station.tasks) if t.force_decides]
    if not forced:
        return methods
    out = dict(methods)
    for name, item in _LOAD_ITEMS.items():
        if name in out:
            m = out[name]
            text = f"{m.provenance[item]}; {FROM_FORCE} (N / g) in: {', '.join(forced)}"
            out[name] = dataclasses.replace(m, provenance={**m.provenance, item: text})
    return out
