"""``ergotrack bench registration``: the paper's section 5 on the simulator, plus chains.

Two sensors at 0, 45, 90, 135 and 180 degrees about the vertical, one registration per angle
and seed, on the evaluation seeds (:data:`tracking.evaluation.EVALUATION_SEEDS`) and under both
error models of the simulator (:data:`tracking.evaluation.ERROR_MODELS`), 10 s of walking in
the overlap, on the ``default`` noise profile. The walk is the one users are told to do (preset
``registration-walk``: a figure of eight in the overlap, README and ``docs/registration.md``);
the former walk of preset ``two-sensors`` (a square spiral walked one way round, then a turn
and 2 s standing) is reported too, for ``ours`` and ``neck_icp``. For each angle and method:
median and maximum position error of the second sensor in the floor plane (mm) and maximum
pitch and yaw errors (degrees), against ground truth, with the master's true pose as the anchor
(the paper's figure 5: master at the origin, top view). Clocks: estimated from the walk as on a
rig without a shared time base (``clock=estimate``); the row ``ours_truth_clocks`` is the same
method on the simulation's ground-truth clocks (an ablation: no real rig has them).

The JSON (:func:`tracking.evaluation.evaluation_document`): the default error model's figures
at the top level, pooled over the seeds (the median and maximum over every seed's
registration), each with its ``_spread`` over seeds; ``seeds``, ``error_models`` and
``by_error_model`` beside them.

Methods: ``ours`` (every step on, :class:`RegistrationConfig` defaults), ``neck_icp`` (the
paper's base method) and the ablation rows ``ours_neck`` (the steps before the centre-axis
joints and the view bias: floor, rigid fit of neck correspondences, balance, time refinement,
plane), ``ours_neck+view_bias`` and ``ours_spine`` (centre-axis joints, no view bias).

Ceiling rows (``oracle_all_joints``, ``oracle_neck``, :func:`oracle_pose`; scorers only): the
least-squares rigid fit of the observed joints paired on the true clocks, left/right by the
true pose. They show what the data leave to any rigid registration: under ``view-field`` the
cameras' depth-scale errors move the sensor by about ``scale x distance``, which no rigid
transform of the observations can undo.

Coverage (per error model, ``coverage_of_interval``): the share of ``ours`` registrations whose
true rotation and camera-origin errors both lie inside the 95 % bounds the registration
reports (:func:`interval_check`), each run in ``intervals``, ``warned_runs`` those with a
warning.

Chains: ``workshop-6`` and ``ring-10`` with one worker walking the preset's first walk (the
presets hold several workers doing tasks; a registration walk has exactly one person);
absolute floor-plane position error per sensor for the direct pair to the master, the best
chain and the pose graph, over the sensors registered (``partial``: a sensor whose every pair
was refused, :mod:`~tracking.registration.offsets`, is left out and not counted as
registered), and the pairs refused.

:func:`bench_error_sources` decomposes the error by switching the simulator's error terms off
one at a time (noise-profile variants of ``default``, :data:`ERROR_SOURCES`).
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from tracking.errors import ErgotrackError
from tracking.evaluation import (
    ERROR_MODELS,
    EVALUATION_SEEDS,
    NOT_FIGURES,
    evaluation_document,
)
from tracking.recording import Recording
from tracking.registration.floor import pitch_deg, yaw_deg
from tracking.registration.pairing import ClockMode
from tracking.registration.pipeline import (
    PairRegistration,
    RegistrationConfig,
    register,
)
from tracking.registration.rigid import invert

FloatArray = npt.NDArray[np.float64]

ANGLES_DEG: Final = (0.0, 45.0, 90.0, 135.0, 180.0)
METHODS: Final = ("ours", "neck_icp")
ABLATION: Final = ("ours_neck", "ours_neck+view_bias", "ours_spine", "ours_truth_clocks")
#: The ceiling rows (scorer only, :func:`oracle_pose`): the least-squares rigid fit of the
#: observed joints on the true clocks, front/rear labelled by the true pose.
ORACLES: Final = ("oracle_all_joints", "oracle_neck")
WALK_PRESET: Final = "registration-walk"
OLD_WALK_PRESET: Final = "two-sensors"
CHAIN_SCENARIOS: Final = ("workshop-6", "ring-10")


def method_configs() -> dict[str, RegistrationConfig]:
    """The benchmark's methods and ablation rows (module docstring): every one on estimated
    clocks, ``ours_truth_clocks`` on the ground truth's."""
    base = RegistrationConfig(clock=ClockMode.estimate)
    return {
        "ours": base,
        "neck_icp": replace(base, method="neck_icp"),
        "ours_neck": replace(base, joints=("Neck",), view_bias=False),
        "ours_neck+view_bias": replace(base, joints=("Neck",), view_bias=True),
        "ours_spine": replace(base, view_bias=False),
        "ours_truth_clocks": replace(base, clock=ClockMode.truth),
    }


def _variant(name: str, **changes: Any) -> Any:
    from tracking.sim.noise import DEFAULT

    return replace(DEFAULT, name=name, **changes)


def error_sources() -> dict[str, Any]:
    """``{label: NoiseProfile}``: ``default``, ``default`` with one group of error terms off,
    ``bias only`` (``ideal`` plus the systematic bias) and ``ideal``."""
    from tracking.sim.noise import GROUPS, IDEAL

    zero = {g: 0.0 for g in GROUPS}
    d = _variant("default")
    return {
        "default": d,
        "no white/motion noise": _variant("no-white", white_mm=zero, motion_mm_per_mps=zero),
        "no smooth error": _variant("no-smooth", smooth_mm=zero),
        "no systematic bias": _variant("no-bias", bias_front_mm=zero, bias_side_mm=zero),
        "no outliers/Inferred": _variant(
            "no-outliers",
            glitch_rate=zero,
            spurious_share=zero,
            inferred_smooth_mm=0.0,
            inferred_white_mm=0.0,
        ),
        "no floor-plane error": _variant(
            "no-floor",
            floor_bias_deg=0.0,
            floor_bias_mm=0.0,
            floor_noise_deg=0.0,
            floor_noise_mm=0.0,
        ),
        "no NTP residual/jitter": _variant("no-ntp", ntp_residual_ms=0.0, frame_jitter_ms=0.0),
        "no latency spread": _variant("no-latency-spread", latency_spread_ms=0.0),
        "no dropped frames/losses": _variant("no-drops", drop_rate=0.0, losses_per_min=0.0),
        "bias only": replace(
            IDEAL, name="bias-only", bias_front_mm=d.bias_front_mm, bias_side_mm=d.bias_side_mm
        ),
        "ideal": IDEAL,
    }


#: Labels of :func:`error_sources`.
ERROR_SOURCES: Final = tuple(
    (
        "default", "no white/motion noise", "no smooth error", "no systematic bias",
        "no outliers/Inferred", "no floor-plane error", "no NTP residual/jitter",
        "no latency spread", "no dropped frames/losses", "bias only", "ideal",
    )
)  # fmt: skip


def pose_errors(
    est_cam_to_master: FloatArray, true_master: FloatArray, true_cam: FloatArray
) -> tuple[float, float, float]:
    """``(position error in the floor plane mm, |pitch error| deg, |yaw error| deg)`` of a
    sensor whose estimated pose relative to the master is ``est_cam_to_master`` (world: the
    simulator's, ``+y`` up)."""
    est = true_master @ est_cam_to_master
    d = est[:3, 3] - true_cam[:3, 3]
    pitch = abs(pitch_deg(est[:3, :3]) - pitch_deg(true_cam[:3, :3]))
    yaw = abs((yaw_deg(est[:3, :3]) - yaw_deg(true_cam[:3, :3]) + 180.0) % 360.0 - 180.0)
    return float(np.hypot(d[0], d[2]) * 1000.0), pitch, yaw


def _walk_only(name: str, seconds: float, seed: int, error_model: str | None = None) -> Recording:
    from tracking.sim import scenario as sim_scenario
    from tracking.sim import simulate

    sc = sim_scenario.load(name, error_model=error_model)
    w = sc.workers[0]
    walk = tuple(s for s in w.script if s.activity == "walk")[:1]
    sc = replace(sc, workers=(replace(w, script=walk),))
    return simulate(sc, seconds=seconds, seed=seed)


def oracle_pose(recording: Recording, a: str, b: str, joints: str = "all") -> FloatArray | None:
    """The best rigid pose of b in a's camera space that the observations themselves allow
    (a scorer, never an estimator): samples paired on the simulation's true clocks, every joint
    Tracked in both views (``joints="all"``) or the Neck alone (``"neck"``), b's left/right
    labels exchanged where the true pose says b sees the person from behind, one least-squares
    rigid fit (Kabsch). Its error against the true pose is what the data leave to any rigid
    registration: the view-dependent joint errors and the cameras' depth-scale errors that no
    rigid transform can absorb. ``None`` with fewer than three correspondences."""
    from tracking.body import Joint
    from tracking.registration.alljoint import joint_correspondences
    from tracking.registration.capture import capture
    from tracking.registration.pairing import align_clocks, pair
    from tracking.registration.rigid import fit

    truth = recording.truth
    assert truth is not None
    tracks = align_clocks(capture(recording), recording, ClockMode.truth)
    pairs = pair(tracks[a], tracks[b])
    true_b_to_a = invert(truth.sensors[a].cam_to_world) @ truth.sensors[b].cam_to_world
    eye = np.eye(4)
    corr = joint_correspondences(pairs, eye, eye, true_b_to_a)
    keep = np.ones(len(corr.src), dtype=bool) if joints == "all" else corr.joint == Joint.Neck
    if keep.sum() < 3:
        return None
    return fit(corr.src[keep], corr.dst[keep])


def interval_check(
    est_b_to_a: FloatArray, true_b_to_a: FloatArray, reg_pair: PairRegistration
) -> dict[str, Any]:
    """The true rotation error (deg) and camera-origin error (mm) of a registered pair against
    its reported 95 % bounds, and ``inside``: both within them (a registration without bounds
    counts as outside); the same for where the person stood (``at_person_*``, the median
    neck in b's view), reported beside it."""
    from tracking.registration.rigid import apply

    r = est_b_to_a[:3, :3].T @ true_b_to_a[:3, :3]
    rot = float(np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))
    origin = float(np.linalg.norm(est_b_to_a[:3, 3] - true_b_to_a[:3, 3])) * 1000.0
    person_b = np.median(reg_pair.pairs.neck_b, axis=0)[None]
    person = float(np.linalg.norm(apply(est_b_to_a, person_b) - apply(true_b_to_a, person_b)))
    q = reg_pair.quality.extra
    rot_ci, pos_ci = q.get("rotation_ci95_deg"), q.get("translation_ci95_mm")
    person_ci = q.get("at_person_ci95_mm")
    inside = rot_ci is not None and pos_ci is not None and rot <= rot_ci and origin <= pos_ci
    return {
        "rotation_error_deg": round(rot, 3),
        "rotation_ci95_deg": rot_ci,
        "origin_error_mm": round(origin, 1),
        "translation_ci95_mm": pos_ci,
        "at_person_error_mm": round(person * 1000.0, 1),
        "at_person_ci95_mm": person_ci,
        "inside": bool(inside),
        "inside_at_person": person_ci is not None and person * 1000.0 <= person_ci,
        "warnings": list(reg_pair.quality.warnings),
    }


#: One registration's errors: (floor-plane position mm, |pitch| deg, |yaw| deg); None: failed.
RunErrors = tuple[float, float, float] | None


def pair_runs(
    preset: str,
    angle: float,
    seeds: tuple[int, ...],
    configs: dict[str, RegistrationConfig],
    noise: Any = None,
    timings: list[float] | None = None,
    error_model: str | None = None,
    seconds: float = 10.0,
    oracles: bool = False,
    intervals: list[dict[str, Any]] | None = None,
) -> dict[str, dict[int, RunErrors]]:
    """Per method of ``configs`` and per seed: the errors of one registration of ``preset`` at
    ``angle`` (deg), ``seconds`` long, with ``noise`` (a profile name or
    :class:`~tracking.sim.noise.NoiseProfile`; the preset's own when ``None``) and
    ``error_model`` (the profile's when ``None``). The seconds of every ``ours`` registration
    are appended to ``timings``. With ``oracles`` the rows :data:`ORACLES` too. Every ``ours``
    registration's reported 95 % bounds against its true errors are appended to ``intervals``
    (:func:`interval_check`)."""
    from tracking.sim import scenario as sim_scenario
    from tracking.sim import simulate

    out: dict[str, dict[int, RunErrors]] = {m: {} for m in configs}
    for m in ORACLES if oracles else ():
        out[m] = {}
    over: dict[str, Any] = {"angle_deg": angle, "error_model": error_model}
    if noise is not None:
        over["noise"] = noise
    sc = sim_scenario.load(preset, **over)
    for seed in seeds:
        rec = simulate(sc, seconds=seconds, seed=seed)
        truth = rec.truth
        assert truth is not None
        a, b = (s.sensor_id for s in rec.sensors)
        for m, cfg in configs.items():
            t0 = time.perf_counter()
            try:
                reg = register(rec, cfg)
            except ErgotrackError:  # a failed run counts; it must not stop the bench
                out[m][seed] = None
                continue
            if m == "ours" and timings is not None:
                timings.append(time.perf_counter() - t0)
            w = reg.extrinsics.sensors[a].cam_to_world
            est = invert(w) @ reg.extrinsics.sensors[b].cam_to_world
            first = reg.pairs[0] if reg.pairs else None
            if m == "ours" and intervals is not None and isinstance(first, PairRegistration):
                true_b_to_a = invert(truth.sensors[a].cam_to_world) @ truth.sensors[b].cam_to_world
                intervals.append(
                    {"angle_deg": angle, "seed": seed, **interval_check(est, true_b_to_a, first)}
                )
            out[m][seed] = pose_errors(
                est, truth.sensors[a].cam_to_world, truth.sensors[b].cam_to_world
            )
        for m in ORACLES if oracles else ():
            pose = oracle_pose(rec, a, b, "all" if m == "oracle_all_joints" else "neck")
            out[m][seed] = (
                None
                if pose is None
                else pose_errors(pose, truth.sensors[a].cam_to_world, truth.sensors[b].cam_to_world)
            )
    return out


def summarise(runs: dict[int, RunErrors], seeds: tuple[int, ...]) -> dict[str, Any]:
    """The figures of one method over ``seeds``: median and maximum position error (mm),
    maximum pitch and yaw errors (deg), failures."""
    e = np.array([runs[s] for s in seeds if runs.get(s) is not None]).reshape(-1, 3)
    return {
        "pos_err_mm_median": float(np.median(e[:, 0])) if len(e) else None,
        "pos_err_mm_max": float(e[:, 0].max()) if len(e) else None,
        "pitch_err_deg_max": float(e[:, 1].max()) if len(e) else None,
        "yaw_err_deg_max": float(e[:, 2].max()) if len(e) else None,
        "failed": sum(1 for s in seeds if runs.get(s) is None),
    }


def pair_errors(
    preset: str,
    angle: float,
    runs: int,
    configs: dict[str, RegistrationConfig],
    noise: Any = None,
    timings: list[float] | None = None,
) -> dict[str, dict[str, Any]]:
    """:func:`summarise` of ``runs`` registrations on development seeds ``0..runs-1`` (for
    diagnostics such as :func:`bench_error_sources`; the benchmark reports evaluation seeds)."""
    seeds = tuple(range(runs))
    raw = pair_runs(preset, angle, seeds, configs, noise, timings)
    return {m: summarise(raw[m], seeds) for m in configs}


def bench_error_sources(
    runs: int = 10, angles: tuple[float, ...] = ANGLES_DEG, preset: str = WALK_PRESET
) -> list[dict[str, Any]]:
    """The registration error with each simulator error term switched off in turn
    (:func:`error_sources`), for ``ours`` (defaults), ``ours_neck`` and ``neck_icp``: one row
    per source and angle (median and maximum floor-plane position error, mm). Printed as a
    table and returned."""
    from rich.table import Table

    from tracking.cli._console import console

    all_cfg = method_configs()
    cfgs = {m: all_cfg[m] for m in ("ours", "ours_neck", "neck_icp")}
    rows: list[dict[str, Any]] = []
    for label, prof in error_sources().items():
        for angle in angles:
            r = pair_errors(preset, angle, runs, cfgs, noise=prof)
            rows.append({"source": label, "angle_deg": angle, **r})
    table = Table(
        title=f"registration error by source ({preset}, {runs} runs)", title_justify="left"
    )
    table.add_column("simulator")
    table.add_column("angle", justify="right")
    for m in cfgs:
        table.add_column(f"{m} med / max mm", justify="right")
    for row in rows:
        table.add_row(
            row["source"],
            f"{row['angle_deg']:.0f}",
            *[
                f"{_fmt(row[m]['pos_err_mm_median'])} / {_fmt(row[m]['pos_err_mm_max'])}"
                for m in cfgs
            ],
        )
    console.print(table)
    return rows


def _chain_runs(name: str, seeds: tuple[int, ...], error_model: str) -> dict[int, dict[str, Any]]:
    """Per seed: the floor-plane position errors (mm) of every non-master sensor by the direct
    pair, the best chain and the pose graph, the winner by consistency, the sensors."""
    out: dict[int, dict[str, Any]] = {}
    for seed in seeds:
        rec = _walk_only(name, 30.0, seed, error_model)
        truth = rec.truth
        assert truth is not None
        per: dict[str, list[float]] = {"direct": [], "best_chain": [], "pose_graph": []}
        try:
            reg = register(rec, RegistrationConfig(clock=ClockMode.estimate, partial=True))
        except ErgotrackError:
            out[seed] = {**per, "winner": None, "sensors": len(rec.sensors) - 1, "refused": 0}
            continue
        master = reg.extrinsics.master
        tm = truth.sensors[master].cam_to_world
        direct = {
            (r.sensor_b if r.sensor_a == master else r.sensor_a): (
                r.b_to_a if r.sensor_a == master else invert(r.b_to_a)
            )
            for r in reg.pairs
            if isinstance(r, PairRegistration) and master in (r.sensor_a, r.sensor_b)
        }
        for sid in reg.extrinsics.sensors:
            if sid == master:
                continue
            tc = truth.sensors[sid].cam_to_world
            if sid in direct:
                per["direct"].append(pose_errors(direct[sid], tm, tc)[0])
            per["best_chain"].append(pose_errors(reg.chains[sid].cam_to_master, tm, tc)[0])
            if reg.pose_graph is not None:
                per["pose_graph"].append(pose_errors(reg.pose_graph[sid], tm, tc)[0])
        out[seed] = {
            **per, "winner": reg.winner, "sensors": len(rec.sensors) - 1,
            "refused": len(reg.refused),
        }  # fmt: skip
    return out


def _chain_rows(
    raw: dict[str, dict[int, dict[str, Any]]], seeds: tuple[int, ...]
) -> list[dict[str, Any]]:
    rows = []
    for name, per_seed in raw.items():
        winners = [per_seed[s]["winner"] for s in seeds if per_seed[s]["winner"] is not None]
        n_other = max((per_seed[s]["sensors"] for s in seeds), default=0)
        for method in ("direct", "best_chain", "pose_graph"):
            values = [v for s in seeds for v in per_seed[s][method]]
            rows.append(
                {
                    "scenario": name,
                    "method": method,
                    "runs": len(seeds),
                    "sensors": n_other,
                    "registered": len(values),
                    "refused_pairs": sum(per_seed[s]["refused"] for s in seeds),
                    "pos_err_mm_median": float(np.median(values)) if values else None,
                    "pos_err_mm_max": float(np.max(values)) if values else None,
                    "winner_by_consistency": max(set(winners), key=winners.count)
                    if winners
                    else None,
                }
            )
    return rows


def _model_document(
    seeds: tuple[int, ...],
    angles: tuple[float, ...],
    raw_walk: dict[float, dict[str, dict[int, RunErrors]]],
    raw_old: dict[float, dict[str, dict[int, RunErrors]]],
    raw_chains: dict[str, dict[int, dict[str, Any]]],
    seconds: float,
    timings: list[float],
) -> dict[str, Any]:
    """One error model's document over ``seeds`` (all of them: pooled; one: that seed's)."""
    by_angle = [
        {"angle_deg": a, "runs": len(seeds), "preset": WALK_PRESET,
         **{m: summarise(r, seeds) for m, r in raw_walk[a].items()}}
        for a in angles
    ]  # fmt: skip
    old_walk = [
        {"angle_deg": a, "runs": len(seeds), "preset": OLD_WALK_PRESET,
         **{m: summarise(r, seeds) for m, r in raw_old[a].items()}}
        for a in angles if a in raw_old
    ]  # fmt: skip
    return {
        "benchmark": "registration",
        "date": datetime.now(UTC).date().isoformat(),
        "noise_profile": "default",
        "clock": "estimate",
        "seconds": seconds,
        "walk": WALK_PRESET,
        "by_angle": by_angle,
        "old_walk": old_walk,
        "chains": _chain_rows(raw_chains, seeds),
        "seconds_per_pair_median": float(np.median(timings)) if timings else None,
    }


def bench_registration(
    seeds: tuple[int, ...] = EVALUATION_SEEDS,
    json_path: Path | None = None,
    *,
    error_models: tuple[str, ...] = ERROR_MODELS,
    angles: tuple[float, ...] = ANGLES_DEG,
    methods: tuple[str, ...] | None = None,
    old_walk: bool = True,
    chain_scenarios: tuple[str, ...] = CHAIN_SCENARIOS,
    seconds: float = 10.0,
    oracles: bool = True,
) -> dict[str, Any]:
    """Run the benchmark (module docstring), print its tables and return (and optionally
    write) the JSON document. ``methods`` restricts the rows (default: all), ``old_walk`` and
    ``chain_scenarios`` the extra parts (a small run for the smoke test), ``oracles`` the
    ceiling rows :data:`ORACLES`. Per error model, ``coverage_of_interval``: the share of
    ``ours`` registrations whose true rotation and camera-origin errors both lie inside the
    reported 95 % bounds, with each run's figures in ``intervals``."""
    from rich.table import Table

    from tracking.cli._console import console

    seeds = tuple(int(s) for s in seeds)
    if not seeds:
        raise ValueError("seeds: at least one")
    all_cfg = method_configs()
    names = tuple(methods) if methods is not None else tuple(all_cfg)
    unknown = [m for m in names if m not in all_cfg]
    if unknown:
        raise ValueError(f"methods: unknown {unknown}; known: {list(all_cfg)}")
    configs = {m: all_cfg[m] for m in names}
    old_cfg: dict[str, RegistrationConfig] = {m: configs[m] for m in METHODS if m in configs}
    pooled: dict[str, dict[str, Any]] = {}
    per_seed: dict[str, list[dict[str, Any]]] = {}
    checks: dict[str, list[dict[str, Any]]] = {}
    for model in error_models:
        timings: list[float] = []
        checks[model] = []
        raw_walk = {
            a: pair_runs(WALK_PRESET, a, seeds, configs, None, timings, model, seconds,
                         oracles=oracles, intervals=checks[model])
            for a in angles
        }  # fmt: skip
        raw_old = (
            {a: pair_runs(OLD_WALK_PRESET, a, seeds, old_cfg, None, None, model, seconds)
             for a in angles}
            if old_walk and old_cfg else {}
        )  # fmt: skip
        raw_chains = {name: _chain_runs(name, seeds, model) for name in chain_scenarios}
        pooled[model] = _model_document(
            seeds, angles, raw_walk, raw_old, raw_chains, seconds, timings
        )
        per_seed[model] = [
            _model_document((s,), angles, raw_walk, raw_old, raw_chains, seconds, timings)
            for s in seeds
        ]
    # The timing is one figure of the whole run, not one per seed.
    doc = evaluation_document(
        pooled, per_seed, seeds, skip=NOT_FIGURES | {"seconds_per_pair_median"}
    )
    coverage: dict[str, float | None] = {}
    for model, runs in checks.items():
        share = round(sum(r["inside"] for r in runs) / len(runs), 3) if runs else None
        coverage[model] = share
        doc["by_error_model"][model]["coverage_of_interval"] = share
        doc["by_error_model"][model]["intervals"] = runs
        doc["by_error_model"][model]["warned_runs"] = sum(1 for r in runs if r["warnings"])
        doc["by_error_model"][model]["coverage_at_person"] = (
            round(sum(r["inside_at_person"] for r in runs) / len(runs), 3) if runs else None
        )
    doc["coverage_of_interval"] = coverage
    rows_of = (*names, *ORACLES) if oracles else names
    for model in error_models:
        d = doc["by_error_model"][model]
        console.print(
            f"error model {model}: true error inside the reported 95 % interval in "
            f"{coverage[model]} of the {len(checks[model])} registrations of ours (where the "
            f"person stood: {d['coverage_at_person']}); {d['warned_runs']} with a warning"
        )
        for rows, preset, ms in (
            (d["by_angle"], WALK_PRESET, rows_of),
            (d["old_walk"], OLD_WALK_PRESET, tuple(old_cfg)),
        ):
            if not rows:
                continue
            table = Table(
                title=f"registration, two sensors, {preset}, error model {model}, seeds "
                f"{', '.join(map(str, seeds))} (median \\[min-max over seeds])",
                title_justify="left",
            )
            for col in ("method", "angle", "pos med mm", "pos max mm", "pitch max deg",
                        "yaw max deg", "failed"):  # fmt: skip
                table.add_column(col, justify="left" if col == "method" else "right")
            for m in ms:
                for row in rows:
                    r = row[m]
                    table.add_row(
                        m,
                        f"{row['angle_deg']:.0f}",
                        _with_spread(r, "pos_err_mm_median"),
                        _fmt(r["pos_err_mm_max"]),
                        _fmt(r["pitch_err_deg_max"], 2),
                        _fmt(r["yaw_err_deg_max"], 2),
                        str(r["failed"]),
                    )
            console.print(table)
        if d["chains"]:
            ct = Table(
                title=f"chains ({len(seeds)} seeds, one worker walking, error model {model})",
                title_justify="left",
            )
            for col in ("scenario", "method", "registered", "refused pairs", "pos med mm",
                        "pos max mm", "winner"):  # fmt: skip
                ct.add_column(col)
            for c in d["chains"]:
                ct.add_row(
                    c["scenario"],
                    c["method"],
                    f"{c['registered']}/{c['sensors'] * len(seeds)}",
                    str(c["refused_pairs"]),
                    _fmt(c["pos_err_mm_median"]),
                    _fmt(c["pos_err_mm_max"]),
                    str(c["winner_by_consistency"]),
                )
            console.print(ct)
    if doc["seconds_per_pair_median"] is not None:
        console.print(
            f"seconds per pairwise registration (median): {doc['seconds_per_pair_median']:.3f}"
        )
    if json_path is not None:
        Path(json_path).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return doc


def _with_spread(row: dict[str, Any], key: str) -> str:
    s = row.get(f"{key}_spread") or {}
    lo, hi = s.get("min"), s.get("max")
    ok = all(isinstance(v, float) and np.isfinite(v) for v in (lo, hi))
    return _fmt(row[key]) + (f" [{lo:.1f}-{hi:.1f}]" if ok else "")


def _fmt(v: float | None, digits: int = 1) -> str:
    return "-" if v is None else f"{v:.{digits}f}"
