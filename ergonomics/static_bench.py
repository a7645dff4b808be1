"""The literature's static test: RULA and REBA of held postures, one camera and fused.

Manghisi et al. 2017 (K2RULA) report the agreement of the RULA grand score of static postures,
held in front of one Kinect v2, with an optical motion-capture reference (0.97) and Cohen's
kappa. This benchmark repeats that protocol on the simulator:

* postures (:func:`static_postures`): the simulator's reference work postures (reach up, bent
  screwing, low lift, carry, kneel, squat) and a spread across every band edge that RULA and
  REBA draw on a measured angle (upper arm 20/45/90°, elbow 60/100°, neck 0/10/20°, trunk
  5/20/60°, knee 30/60°), each :data:`EDGE_OFFSET_DEG` below and above the edge (halfway to
  the neighbouring edge where that is nearer; a posture halfway between two edges once) **in the
  angle the pipeline measures on the truth skeleton** (:func:`measured_angle`; the simulator's
  articulation angles bend several joints, so the measured neck, trunk and knee angles differ
  from them by up to 15°, and a posture placed by its articulation angle can sit on the edge);
  the head of every edge posture but the neck's own is placed at :data:`NECK_HELD_DEG` measured,
  mid-band, and the trunk postures' upper arms at 10° to the trunk, so that only the part the
  posture is about straddles an edge;
* each posture is held :data:`HOLD_S` s (the simulator's ``hold`` activity: reached from
  standing in 1 s, held without motion, left in 1 s) by one worker on the demo rig (six Kinects,
  car body), standing clear of the car and facing one sensor (:data:`FACING_SENSOR`);
* per posture the RULA grand score and the REBA score are the most frequent per-frame score over
  the held seconds (past the 1 s running median's reach of the transitions), from the truth
  skeleton (reference), the fused skeleton and the sensor faced (``one_camera``); agreement is
  the share of postures with the same score, kappa Cohen's over the postures; pooled over the
  postures of each seed, spread over seeds (:func:`tracking.evaluation.spread`).

The wrist is held neutral and entered neutral, as K2RULA's protocol cannot see it either.
Muscle use (RULA) and activity (REBA) are entered as none (:data:`STATION`): a posture held 5 s
is neither static for over a minute nor repeated, and deriving them would count the changes
from one held posture to the next (about 8 a minute in this script) as repetitions.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, Final

import numpy as np

from ergonomics.agreement import clean_series, cohen_kappa, source_scores
from tracking.evaluation import DEFAULT_ERROR_MODEL, ERROR_MODELS, EVALUATION_SEEDS, spread

#: Seconds each posture is held, and the frames scored inside it.
HOLD_S: Final = 5.0
ENTER_S: Final = 1.0
#: Skip this much of the held time at each end (the 1 s running median reaches 0.5 s).
MARGIN_S: Final = 0.75
EDGE_OFFSET_DEG: Final = 8.0
#: The measured neck flexion of every edge posture but the neck's own (mid RULA's 0-10° band).
NECK_HELD_DEG: Final = 5.0
#: Where the worker stands (x, z), clear of the car body, and the sensor faced (about 2.1 m).
STAND_XZ: Final = (0.2, -1.3)
FACING_SENSOR: Final = "kinect-1"
SCENARIO: Final = "usecases"
STUDY_AGREEMENT: Final = 0.97


def _station() -> Any:
    from ergonomics.inputs import StationInput, TaskInput

    task = TaskInput(muscle_use=False, entered_fields=frozenset({"muscle_use"}))
    return StationInput(name="static postures", defaults=task)


_STAND = {"shoulder_abduction_l": 4.0, "shoulder_abduction_r": 4.0}
_STAND.update({"elbow_flexion_l": 8.0, "elbow_flexion_r": 8.0})


def _both(name: str, value: float) -> dict[str, float]:
    return {f"{name}_l": value, f"{name}_r": value}


def _delta(pose: Mapping[str, float]) -> dict[str, float]:
    """A pose as the ``hold`` step's offsets from standing."""
    keys = set(pose) | set(_STAND)
    return {k: float(pose.get(k, 0.0)) - _STAND.get(k, 0.0) for k in sorted(keys)}


#: The measured angle that places each edge posture (:class:`~ergonomics.angles.body.BodyAngles`).
PART_ANGLE: Final = {
    "upper arm": "upper_arm_flexion_deg",
    "elbow": "elbow_flexion_deg",
    "neck": "neck_flexion_deg",
    "trunk": "trunk_flexion_deg",
    "knee": "knee_flexion_deg",
}


def measured_angle(pose: Mapping[str, float], part: str) -> float:
    """The angle of ``part`` (:data:`PART_ANGLE`, degrees; the left side for sided ones) that
    :func:`~ergonomics.angles.body.compute_angles` measures on the simulator's skeleton held in
    ``pose`` (articulation angles, degrees), as the truth skeleton has it."""
    from ergonomics.angles.body import compute_angles
    from tracking.body import JointSeries
    from tracking.sim.anthropometry import Anthropometry
    from tracking.sim.motions import pose_angles
    from tracking.sim.skeleton import assemble, local_rotations, pose_bones

    body = Anthropometry()
    bones = pose_bones(body.bone_vectors, local_rotations(pose_angles(pose)))
    rel = assemble(np.zeros(3), bones)
    rel = rel - np.array([0.0, rel[:, 1].min() - 0.05, 0.0])  # on the floor
    series = JointSeries.from_positions(np.array([0, 33_333_333]), np.stack([rel, rel]))
    value = np.asarray(getattr(compute_angles(series), PART_ANGLE[part]), dtype=np.float64)
    return float(value.reshape(2, -1)[0, 0])


def _place(part: str, target: float, make: Any) -> dict[str, float]:
    """The pose ``make(articulation)`` whose measured ``part`` angle is ``target`` (secant on
    the articulation angle, which the measured angle follows monotonically)."""
    x0, x1 = target, target + 5.0
    f0, f1 = measured_angle(make(x0), part) - target, measured_angle(make(x1), part) - target
    for _ in range(20):
        if abs(f1) < 0.05 or f1 == f0:
            break
        x0, x1 = x1, x1 - f1 * (x1 - x0) / (f1 - f0)
        f0, f1 = f1, measured_angle(make(x1), part) - target
    pose: dict[str, float] = make(x1)
    return pose


def static_postures(offset_deg: float = EDGE_OFFSET_DEG) -> dict[str, dict[str, float]]:
    """Name → held pose (articulation angles relative to standing, degrees)."""
    from tracking.sim import motions

    out: dict[str, dict[str, float]] = {}
    for name in ("REACH_UP", "BENT_SCREWING", "LIFT_LOW", "CARRY", "KNEEL", "SQUAT"):
        out[f"reference {name.lower()}"] = _delta(getattr(motions, name))
    base = {**_STAND, "trunk_flexion": 0.0}
    #: part → the band edges RULA and REBA draw on its measured angle (degrees).
    edges: dict[str, tuple[float, ...]] = {
        "upper arm": (20.0, 45.0, 90.0),
        "elbow": (60.0, 100.0),
        "neck": (0.0, 10.0, 20.0),
        "trunk": (5.0, 20.0, 60.0),
        "knee": (30.0, 60.0),
    }
    placed: set[tuple[str, float]] = set()
    for part, part_edges in edges.items():
        for i, edge in enumerate(part_edges):
            for sign, side in ((-1.0, "below"), (1.0, "above")):
                # Never closer to the neighbouring edge than to this one: halfway at most.
                j = i + int(sign)
                room = abs(part_edges[j] - edge) / 2.0 if 0 <= j < len(part_edges) else offset_deg
                target = edge + sign * min(offset_deg, room)
                if (part, target) in placed:
                    continue  # the posture halfway between two edges, placed once
                placed.add((part, target))

                def make(angle: float, part: str = part) -> Any:
                    pose = dict(base)
                    if part == "upper arm":
                        pose.update(_both("shoulder_flexion", angle))
                        pose.update(_both("elbow_flexion", 80.0))
                    elif part == "elbow":
                        pose.update(_both("shoulder_flexion", 30.0))
                        pose.update(_both("elbow_flexion", angle))
                    elif part == "neck":
                        pose["neck_flexion"] = angle
                    elif part == "trunk":
                        pose["trunk_flexion"] = angle
                        pose.update(_both("elbow_flexion", 80.0))
                    else:  # knee: a half squat, the thigh swung forward by half the knee angle
                        pose.update(_both("knee_flexion", angle))
                        pose.update(_both("hip_flexion", angle / 2.0))
                        pose.update(_both("ankle_flexion", angle / 2.0))
                    return pose

                pose = _place(part, target, make)
                if part == "trunk":
                    # Bent forward, hanging arms measure up to 19° extension to the trunk, on
                    # RULA's 20° edge: hold them 10° forward of the trunk line instead (mid
                    # band; the measured flexion is signed by the arm's direction and so
                    # passes 0° only through the abduction, not smoothly).
                    bent = pose

                    def arms(angle: float, bent: dict[str, float] = bent) -> Any:
                        return {**bent, **_both("shoulder_flexion", angle)}

                    pose = _place("upper arm", 10.0, arms)
                if part != "neck":
                    # The head mid-band too (RULA 0-10°, inside REBA's 0-20°): bent forward, a
                    # neutral head measures about 21° to the trunk, on REBA's neck edge.
                    trunk_pose = pose

                    def head(angle: float, trunk_pose: dict[str, float] = trunk_pose) -> Any:
                        return {**trunk_pose, "neck_flexion": angle}

                    pose = _place("neck", NECK_HELD_DEG, head)
                out[f"{part} {edge:g}° {side} ({target:g}°)"] = _delta(pose)
    return out


def _facing_deg(scenario: Any) -> float:
    cam = next(c for c in scenario.cameras if c.sensor_id == FACING_SENSOR)
    return math.degrees(math.atan2(cam.position[0] - STAND_XZ[0], cam.position[2] - STAND_XZ[1]))


def held_scenario(postures: Mapping[str, Mapping[str, float]], error_model: str) -> Any:
    """The demo rig with one worker holding every posture in turn, facing one sensor."""
    from ergonomics.sheets_bench import USECASES_SCENARIO
    from tracking.sim import load
    from tracking.sim.motions import Step

    scenario = load(USECASES_SCENARIO, error_model=error_model)
    worker = scenario.workers[0]
    facing = _facing_deg(scenario)
    dur = ENTER_S + HOLD_S + ENTER_S
    script = tuple(
        Step("hold", duration_s=dur, facing_deg=facing, pose=dict(p)) for p in postures.values()
    )
    worker = dataclasses.replace(worker, start=STAND_XZ, facing_deg=facing, script=script)
    seconds = dur * len(postures)
    return dataclasses.replace(scenario, name="static-postures", workers=(worker,), seconds=seconds)


def _held_scores(
    scores: Mapping[str, Any], t_s: np.ndarray, n: int, dur: float
) -> dict[str, list[float]]:
    """Per method the most frequent score over the held part of each of the ``n`` postures
    (NaN where the source has none there)."""
    out: dict[str, list[float]] = {}
    for method, mf in scores.items():
        vals = []
        for k in range(n):
            t0 = k * dur + ENTER_S + MARGIN_S
            t1 = k * dur + ENTER_S + HOLD_S - MARGIN_S
            sel = (t_s >= t0) & (t_s < t1)
            s = mf.score[sel]
            s = s[np.isfinite(s)]
            if s.size == 0:
                vals.append(float("nan"))
                continue
            u, c = np.unique(s, return_counts=True)
            vals.append(float(u[np.argmax(c)]))
        out[method] = vals
    return out


def run_seed(seed: int, error_model: str, offset_deg: float = EDGE_OFFSET_DEG) -> dict[str, Any]:
    """Scores per posture of one seed: ``{source: {method: [score per posture]}}``."""
    from ergonomics.sheets_bench import skeletons

    postures = static_postures(offset_deg)
    scenario = held_scenario(postures, error_model)
    sk = skeletons(scenario, scenario.seconds, seed, single_sensor=FACING_SENSOR)
    ts = sk.timestamp_ns
    t_s = ts / 1e9
    dur = ENTER_S + HOLD_S + ENTER_S
    person = scenario.workers[0].person_id
    series = {
        "truth": clean_series(ts, sk.truth[person]),
        "fused": clean_series(ts, *sk.fused[person]),
        "one_camera": clean_series(ts, *sk.single[person]),
    }
    out: dict[str, Any] = {
        src: _held_scores(
            source_scores(s, _station(), methods=("rula", "reba")), t_s, len(postures), dur
        )
        for src, s in series.items()
    }
    out["postures"] = list(postures)
    return out


def _agreement(truth: Sequence[float], other: Sequence[float]) -> tuple[float, float]:
    t = np.asarray(truth, dtype=np.float64)
    o = np.asarray(other, dtype=np.float64)
    keep = np.isfinite(t)
    t, o = t[keep], np.where(np.isfinite(o[keep]), o[keep], -1.0)
    if t.size == 0:
        return float("nan"), float("nan")
    return float(np.mean(t == o)), cohen_kappa(t, o)


def run(
    seeds: Sequence[int] = EVALUATION_SEEDS, error_models: Sequence[str] = ERROR_MODELS
) -> dict[str, Any]:
    """The static test on every seed and error model; the default model's medians on top."""
    by_model: dict[str, Any] = {}
    per_posture: dict[str, Any] = {}
    for model in error_models:
        rows: dict[str, dict[str, list[float]]] = {}
        for seed in seeds:
            res = run_seed(seed, model)
            per_posture.setdefault(model, {})[str(seed)] = res
            for src in ("fused", "one_camera"):
                for method, agr_key, kap_key in (
                    ("rula", "rula_grand_agreement", "rula_kappa"),
                    ("reba", "reba_agreement", "reba_kappa"),
                ):
                    agr, kap = _agreement(res["truth"][method], res[src][method])
                    rows.setdefault(src, {}).setdefault(agr_key, []).append(agr)
                    rows[src].setdefault(kap_key, []).append(kap)
        by_model[model] = {
            src: {k: spread(v) for k, v in figs.items()} for src, figs in rows.items()
        }
    top = DEFAULT_ERROR_MODEL if DEFAULT_ERROR_MODEL in by_model else next(iter(by_model))
    fused = {k: v["median"] for k, v in by_model[top]["fused"].items()}
    return {
        **fused,
        "one_camera": {k: v["median"] for k, v in by_model[top]["one_camera"].items()},
        "postures": len(static_postures()),
        "hold_s": HOLD_S,
        "edge_offset_deg": EDGE_OFFSET_DEG,
        "facing_sensor": FACING_SENSOR,
        "seeds": list(seeds),
        "error_models": list(error_models),
        "by_error_model": by_model,
        "per_posture": per_posture,
        "study_agreement": STUDY_AGREEMENT,
    }


def report(static: Mapping[str, Any], console: Any) -> None:
    """Print the static test per error model (median and range over seeds)."""
    from rich.table import Table

    for model, srcs in static["by_error_model"].items():
        table = Table(
            title=f"static test, {model}: {static['postures']} postures held "
            f"{static['hold_s']:g} s, facing {static['facing_sensor']}; K2RULA "
            f"{static['study_agreement']}"
        )
        for col in ("source", "RULA grand agr.", "RULA kappa", "REBA agr.", "REBA kappa"):
            table.add_column(col, justify="left" if col == "source" else "right")
        for src, figs in srcs.items():

            def cell(key: str, figs: Mapping[str, Any] = figs) -> str:
                s = figs[key]
                return f"{s['median']:.3f} ({s['min']:.3f}-{s['max']:.3f})"

            table.add_row(
                src,
                cell("rula_grand_agreement"),
                cell("rula_kappa"),
                cell("reba_agreement"),
                cell("reba_kappa"),
            )
        console.print(table)
