"""``ergotrack bench fusion``: the fusion methods against ground truth on the simulator.

Runs
    ``workshop-6`` (six Kinects on the edges of 6 x 6 m, the car body in the middle), 60 s,
    every evaluation seed (:data:`tracking.evaluation.EVALUATION_SEEDS`) and both error models
    of the simulator (:data:`tracking.evaluation.ERROR_MODELS`): ``one_worker`` (the preset's
    first worker: walking all around the car, the roof reach, screwing, the battery lift,
    kneeling) and ``two_workers`` (the preset as is). The top level of the JSON holds the
    default error model's figures, each the median over the seeds; ``by_error_model`` holds
    every figure of every model as :func:`~tracking.evaluation.spread` (median, min, max,
    per seed). ``--seeds``/``--seconds`` other than the defaults are development runs
    (development seeds only).

Registration
    All methods on the same registration: the ground truth's ``cam_to_world`` and clocks
    (offset, drift; the NTP residual of a few ms stays), and one common acquisition latency
    of 70 ms (the Kinect's nominal value; the sensors' own latencies differ by a few ms and
    are not given to fusion).

Methods
    ``best_single`` (oracle: per instant the one sensor's view closest to the truth),
    ``best_fixed`` (the one camera with the lowest error over the run among those that see
    the person in at least a quarter of the observed instants: what a single-Kinect user
    gets), and the engine's methods of :mod:`~tracking.fusion.baselines`. The oracles pick
    from the views of the ``ours_causal`` run (aligned, un-mirrored, associated). ``ours``
    is the offline default (:func:`~tracking.fusion.offline.fuse_offline`: batch path,
    smoother, kinematic body, bridging), ``ours_causal`` the live engine's filter tick by tick.
    ``ours`` bridges the joints the smoother has no estimate of across gaps up to 0.5 s
    (:mod:`~tracking.fusion.bridge`); what bridging gives and could give, on the same gaps:
    ``ours_unbridged`` (``ours`` without it), ``ours_long_bridge`` (gaps up to 3 s, held 1 s
    from one side), ``oracle_bridge_truth`` (every gap bridged the same way but from the truth
    at its ends, along the true bones: the best bridging from time and the body can do) and
    ``oracle_fill_truth`` (the joints in those gaps at their truth: the ceiling of any method
    that keeps the smoothed skeleton where it has one).

Timing
    ``us_per_tick_median``: median wall time of one tick (pushing the frames that arrived plus
    fusing) for the six-sensor one-worker run, and for ten sensors x six persons (the
    synthetic ring of :mod:`~tracking.fusion.synthetic`: no simulator preset has six
    workers); numpy on one core. ``offline_seconds_per_hour``: CPU seconds of this process to
    fuse an hour of recording offline (the least of three runs), six sensors x one and x two
    persons (first seed, default error model), beside the same for the live engine driven tick
    by tick (one run).

Bones
    ``bone_sd_mm``: per person and bone the standard deviation of the fused bone length over
    the frames that have both joints; the largest over bones and persons (``max``) and their
    median, for ``ours`` and ``ours_causal``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import time
import warnings
from datetime import date
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from tracking.fusion.align import AlignConfig
from tracking.fusion.engine import FusedFrame, FusionConfig, FusionEngine
from tracking.fusion.metrics import Scores, Track, match, observed_at, score, seen_at, truth_at
from tracking.fusion.offline import OfflineFusion, fuse_frames
from tracking.recording import Recording
from tracking.sync import ClockModel

FloatArray = npt.NDArray[np.float64]

ENGINE_METHODS: Final = ("best_skeleton", "joint_counting", "average", "paper", "ours")
ALL_METHODS: Final = (
    "best_single",
    "best_fixed",
    "best_skeleton",
    "joint_counting",
    "average",
    "paper",
    "ours_causal",
    "ours",
    "ours_unbridged",
    "ours_long_bridge",
    "oracle_bridge_truth",
    "oracle_fill_truth",
)
LATENCY_NS: Final = 70_000_000
#: Rows that are ``ours`` with one step changed: not rivals in the targets.
ABLATIONS: Final = ("ours_unbridged", "ours_long_bridge")
#: ``ours_long_bridge``: the longest gap bridged from both sides and hold from one (s).
LONG_BRIDGE_S: Final = (3.0, 1.0)
SECONDS: Final = 60.0
#: Runs of the offline path whose least CPU time is its cost.
OFFLINE_REPEATS: Final = 3


def truth_registration(rec: Recording) -> tuple[dict[str, FloatArray], dict[str, ClockModel]]:
    """``cam_to_world`` and clocks of the recording's ground truth."""
    assert rec.truth is not None
    c2w = {s: t.cam_to_world for s, t in rec.truth.sensors.items()}
    clocks = {
        s: ClockModel(t.clock_offset_ns, t.clock_drift_ppm) for s, t in rec.truth.sensors.items()
    }
    return c2w, clocks


def _track(frames: list[FusedFrame]) -> Track:
    return [{p.person_id: p.positions for p in f.persons} for f in frames]


def _oracles(
    frames: list[FusedFrame],
    truth: dict[str, FloatArray],
    observed: dict[str, Any],
    in_view: dict[str, Any] | None = None,
) -> dict[str, Scores]:
    """``best_single`` and ``best_fixed`` from the views kept in ``frames``."""
    track = _track(frames)
    matches = match(track, truth)
    n_s = len(frames[0].sensor_ids) if frames else 0
    single: Track = []
    fixed: list[Track] = [[] for _ in range(n_s)]
    for t, (f, m) in enumerate(zip(frames, matches, strict=True)):
        by_id = {p.person_id: p for p in f.persons}
        best: dict[int, FloatArray] = {}
        per_sensor: list[dict[int, FloatArray]] = [{} for _ in range(n_s)]
        for name, pid in m.items():
            views = by_id[pid].views
            assert views is not None
            have = np.isfinite(views).all(axis=-1).any(axis=-1)
            if not have.any():
                continue
            e = np.linalg.norm(views - truth[name][t], axis=-1)
            ok = np.isfinite(e)
            with np.errstate(invalid="ignore", divide="ignore"):
                err = np.where(ok, e, 0.0).sum(axis=-1) / ok.sum(axis=-1)
            err = np.where(have, err, np.inf)
            best[pid] = views[int(np.argmin(err))]
            for k in np.flatnonzero(have).tolist():
                per_sensor[k][pid] = views[k]
        single.append(best)
        for s in range(n_s):
            fixed[s].append(per_sensor[s])
    out = {"best_single": score(single, truth, observed, seen=in_view)}
    candidates = []
    for k in range(n_s):
        sc = score(fixed[k], truth, observed, seen=in_view)
        seen = sum(len(x) for x in fixed[k]) / max(sum(len(x) for x in single), 1)
        if seen >= 0.25 and np.isfinite(sc.mpjpe_mm):
            candidates.append((sc.mpjpe_mm, k, sc))
    if candidates:
        out["best_fixed"] = min(candidates)[2]
    return out


def _bone_sd_mm(track: Track) -> dict[str, float]:
    """Largest and median (over persons and bones) standard deviation of bone lengths (mm)."""
    from tracking.fusion.filter import bone_lengths

    by_person: dict[int, list[FloatArray]] = {}
    for frame in track:
        for pid, p in frame.items():
            by_person.setdefault(pid, []).append(p)
    sds: list[float] = []
    for ps in by_person.values():
        if len(ps) < 2:
            continue
        length = bone_lengths(np.asarray(ps))
        ok = np.isfinite(length)
        for b in range(length.shape[1]):
            if ok[:, b].sum() >= 2:
                sds.append(float(np.std(length[ok[:, b], b]) * 1000))
    if not sds:
        return {"max": float("nan"), "median": float("nan")}
    return {"max": max(sds), "median": float(np.median(sds))}


def evaluate(
    rec: Recording,
    latency_ns: int = LATENCY_NS,
    seconds: float | None = None,
    methods: tuple[str, ...] = ENGINE_METHODS,
) -> tuple[dict[str, Scores], dict[str, Any]]:
    """Every method's scores on ``rec`` (ground-truth registration), and the bone-length
    spread and CPU seconds per recorded hour of ``ours`` (offline) and ``ours_causal``.
    ``methods``: the live engine's methods to run (``ours`` among them for the oracles)."""
    from tracking.fusion.offline import fuse_offline

    assert rec.truth is not None
    c2w, clocks = truth_registration(rec)
    align = AlignConfig(latency_ns=latency_ns)
    results: dict[str, Scores] = {}
    extra: dict[str, Any] = {"bone_sd_mm": {}, "cpu_seconds_per_hour": {}}
    for method in methods:
        cfg = FusionConfig(method=method, align=align, keep_views=method == "ours")
        c0 = time.process_time()
        frames = list(fuse_frames(rec, c2w, clocks, cfg))
        cpu = time.process_time() - c0
        ts = np.array([f.timestamp_ns for f in frames], dtype=np.int64)
        truth = truth_at(rec.truth.persons, ts)
        observed = observed_at(rec, ts)
        seen = seen_at(rec, ts)
        name = "ours_causal" if method == "ours" else method
        track = _track(frames)
        results[name] = score(track, truth, observed, seen=seen)
        if method == "ours":
            results.update(_oracles(frames, truth, observed, seen))
            extra["bone_sd_mm"]["ours_causal"] = _bone_sd_mm(track)
            if seconds:
                extra["cpu_seconds_per_hour"]["tick_by_tick"] = cpu / seconds * 3600
    # The offline cost is the least of OFFLINE_REPEATS runs (as timeit takes it: what is
    # above it is other processes' interference, not the method's cost).
    cpus = []
    for _ in range(OFFLINE_REPEATS if seconds else 1):
        c0 = time.process_time()
        off = fuse_offline(rec, c2w, clocks, FusionConfig(align=align))
        cpus.append(time.process_time() - c0)
    if seconds:
        extra["cpu_seconds_per_hour"]["offline"] = min(cpus) / seconds * 3600
    track = [
        {int(off.person_id[p]): off.positions[t, p] for p in np.flatnonzero(off.present[t])}
        for t in range(off.t_ns.shape[0])
    ]
    results["ours"] = score(
        track,
        truth_at(rec.truth.persons, off.t_ns),
        observed_at(rec, off.t_ns),
        seen=seen_at(rec, off.t_ns),
    )
    extra["bone_sd_mm"]["ours"] = _bone_sd_mm(track)
    results.update(_bridging(off, rec))
    return {m: results[m] for m in ALL_METHODS if m in results}, extra


def _bridging(off: OfflineFusion, rec: Recording) -> dict[str, Scores]:
    """What bridging the joints the smoother has no estimate of gives and could give (module
    docstring): ``ours_unbridged``, ``ours_long_bridge``, ``oracle_bridge_truth`` and
    ``oracle_fill_truth``."""
    from tracking.fusion.bridge import BridgeConfig, bridge
    from tracking.fusion.filter import bone_lengths

    assert rec.truth is not None
    truth = truth_at(rec.truth.persons, off.t_ns)
    observed, seen = observed_at(rec, off.t_ns), seen_at(rec, off.t_ns)
    t_n = off.present.shape[0]

    def track_of(positions: FloatArray) -> Track:
        return [
            {int(off.person_id[p]): positions[t, p] for p in np.flatnonzero(off.present[t])}
            for t in range(t_n)
        ]

    def scored(positions: FloatArray) -> Scores:
        return score(track_of(positions), truth, observed, seen=seen)

    dt_s = float(off.t_ns[1] - off.t_ns[0]) / 1e9 if t_n > 1 else 1 / 30
    # The smoothed, fitted skeleton before bridging: its gaps are what the rows bridge.
    smoothed = np.where(off.bridged[..., None], np.nan, off.positions)
    # The truth of the true person each fused person is matched to, instant by instant.
    true = np.full(off.positions.shape, np.nan)
    row = {int(pid): k for k, pid in enumerate(off.person_id.tolist())}
    for t, m in enumerate(match(track_of(smoothed), truth)):
        for name, pid in m.items():
            true[t, row[pid]] = truth[name][t]
    have = np.asarray(np.isfinite(smoothed).all(axis=-1))
    hidden = np.asarray(off.present[..., None] & ~have & np.isfinite(true).all(axis=-1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a person never matched
        per_instant = bone_lengths(true.reshape(-1, *true.shape[2:])).reshape(t_n, len(row), -1)
        true_bones = np.nanmedian(per_instant, axis=0)  # (P, 24)
    ends = bridge(
        np.where(have[..., None], true, np.nan), off.present, true_bones, dt_s,
        BridgeConfig(max_gap_s=np.inf, max_hold_s=np.inf),
    ).positions  # fmt: skip
    longer = BridgeConfig(max_gap_s=LONG_BRIDGE_S[0], max_hold_s=LONG_BRIDGE_S[1])
    long_bridge = bridge(smoothed, off.present, off.bones, dt_s, longer).positions
    return {
        "ours_unbridged": scored(smoothed),
        "ours_long_bridge": scored(long_bridge),
        "oracle_bridge_truth": scored(np.where(have[..., None], smoothed, ends)),
        "oracle_fill_truth": scored(np.where(hidden[..., None], true, smoothed)),
    }


def tick_times_us(
    rec: Recording, latency_ns: int = LATENCY_NS, limit: int = 600
) -> tuple[FloatArray, FloatArray]:
    """Wall time and CPU time of this process (us) of each of the first ``limit`` ticks with
    a person: pushing the frames due plus fusing. On a shared machine the wall time includes
    waiting for the CPU; the CPU time is what one core spends."""
    c2w, clocks = truth_registration(rec)
    engine = FusionEngine(c2w, clocks, FusionConfig(align=AlignConfig(latency_ns=latency_ns)))
    wall: list[float] = []
    cpu: list[float] = []
    gen = fuse_frames(rec, c2w, clocks, engine=engine)
    while len(wall) < limit:
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            frame = next(gen)
        except StopIteration:
            break
        dt, dc = time.perf_counter() - t0, time.process_time() - c0
        if frame.persons:
            wall.append(dt * 1e6)
            cpu.append(dc * 1e6)
    return np.asarray(wall), np.asarray(cpu)


#: The real two-view recording of ``shared/data`` (Azure Kinect, set 01).
REAL_TWO_VIEW: Final = (
    Path(__file__).resolve().parents[2].parent
    / "shared"
    / "data"
    / ("azure-kinect-two-view/1E2DB6/azure")
)


def real_two_view(folder: Path = REAL_TWO_VIEW) -> dict[str, Any]:
    """Fuse the real two-view Azure Kinect recording (registered by :mod:`tracking.registration`)
    and compare the fused skeleton with each single view, world frame, over instants where
    both views and the fusion have the body: per view the median distance to the fused joint
    (mm), the share of frames with left and right exchanged against the fused skeleton, the
    jitter (mm), the joints present per frame; and the median distance between the
    two views."""
    from tracking.body import MIRROR
    from tracking.registration.pipeline import register
    from tracking.sources import read_azure_csv

    rec = read_azure_csv(
        [folder / "01_master/positions_3d.csv", folder / "01_sub/positions_3d.csv"]
    )
    c2w = register(rec).extrinsics.cam_to_world()
    frames = list(fuse_frames(rec, c2w, config=FusionConfig(keep_views=True)))
    ids = list(c2w)
    fused, views = [], []
    for f in frames:
        if len(f.persons) == 1 and f.persons[0].views is not None:
            v = f.persons[0].views
            if np.isfinite(v).all(axis=-1).any(axis=-1).all():
                fused.append(f.persons[0].positions)
                views.append(v)
    fz, vw = np.array(fused), np.array(views)  # (T, 25, 3), (T, S, 25, 3)
    lateral = np.flatnonzero(MIRROR != np.arange(len(MIRROR)))

    def jitter(x: FloatArray) -> float:
        d = np.linalg.norm(x[2:] - 2 * x[1:-1] + x[:-2], axis=-1)
        return float(np.nanmean(d) * 1000)

    out: dict[str, Any] = {"frames": int(fz.shape[0]), "sensors": ids, "views": {}}
    for k, sid in enumerate(ids):
        d = np.linalg.norm(vw[:, k] - fz, axis=-1)
        dm = np.linalg.norm(vw[:, k][:, MIRROR] - fz, axis=-1)
        swapped = np.nanmean(dm[:, lateral], axis=1) < np.nanmean(d[:, lateral], axis=1)
        out["views"][sid] = {
            "median_to_fused_mm": float(np.nanmedian(d) * 1000),
            "lr_swapped_share": float(swapped.mean()),
            "jitter_mm": jitter(vw[:, k]),
            "joints_present": float(np.isfinite(vw[:, k]).all(axis=-1).sum(axis=-1).mean()),
        }
    out["fused"] = {
        "jitter_mm": jitter(fz),
        "joints_present": float(np.isfinite(fz).all(axis=-1).sum(axis=-1).mean()),
    }
    out["median_between_views_mm"] = float(
        np.nanmedian(np.linalg.norm(vw[:, 0] - vw[:, 1], axis=-1)) * 1000
    )
    return out


def _targets(
    one: dict[str, Any], two: dict[str, Any], timing: dict[str, float], bones: dict[str, Any]
) -> dict[str, bool]:
    """The targets on the default error model's medians over seeds (``one``/``two``: method ->
    field -> value)."""
    ours = one["ours"]
    others = [
        s["mpjpe_mm"]
        for m, s in one.items()
        if m not in ("ours", "best_single", "best_fixed", *ABLATIONS)
        and not m.startswith("oracle_")
    ]
    return {
        "ours_lowest_mpjpe_of_non_oracle": ours["mpjpe_mm"] < min(others),
        "ours_at_most_0.7_best_fixed": "best_fixed" in one
        and ours["mpjpe_mm"] <= 0.7 * one["best_fixed"]["mpjpe_mm"],
        "ours_below_best_fixed": "best_fixed" in one
        and ours["mpjpe_mm"] < one["best_fixed"]["mpjpe_mm"],
        "paper_beats_average": one["paper"]["mpjpe_mm"] < one["average"]["mpjpe_mm"],
        "ours_coverage_body_at_least_0.95": ours["coverage_body"] >= 0.95,
        "ours_coverage_body_seen_at_least_0.95": ours["coverage_body_seen"] >= 0.95,
        "bone_sd_under_5mm": bones["one"]["max"] < 5.0 and bones["two"]["max"] < 5.0,
        "no_lr_swaps": ours["lr_swaps"] == 0 and two["ours"]["lr_swaps"] == 0,
        "no_id_switches_two_workers": two["ours"]["id_switches"] == 0,
        "offline_under_60s_per_hour": timing["offline_6x1"] < 60 and timing["offline_6x2"] < 60,
        "tick_6x1_under_1ms": timing["6x1"] < 1000,
        "tick_10x6_under_5ms": timing["10x6"] < 5000,
    }


def _spread_scores(runs: list[dict[str, Scores]]) -> dict[str, dict[str, Any]]:
    """method -> field -> spread over the seeds' ``runs``."""
    from tracking.evaluation import spread

    out: dict[str, dict[str, Any]] = {}
    for m in ALL_METHODS:
        per = [r[m].to_dict() for r in runs if m in r]
        if not per:
            continue
        out[m] = {f: spread([p[f] for p in per]) for f in per[0]}
    return out


def _medians(spreads: dict[str, dict[str, Any]]) -> dict[str, dict[str, float]]:
    return {m: {f: v["median"] for f, v in fields.items()} for m, fields in spreads.items()}


def bench_fusion(
    json_path: Path | None = None,
    *,
    seconds: float = SECONDS,
    seeds: tuple[int, ...] | None = None,
    error_models: tuple[str, ...] | None = None,
) -> dict[str, Any]:
    """Run the benchmark (module docstring), print its tables and return (and optionally
    write) the JSON document. ``seeds`` (default: the evaluation seeds) other than the
    evaluation seeds must be development seeds, for quick runs while working, as must any
    ``seconds`` other than the default; ``error_models`` default to all."""
    from rich.table import Table

    from tracking.cli._console import console
    from tracking.evaluation import (
        DEFAULT_ERROR_MODEL,
        ERROR_MODELS,
        EVALUATION_SEEDS,
        check_seeds,
        spread,
    )
    from tracking.fusion.synthetic import scene
    from tracking.sim.scenario import load
    from tracking.sim.simulate import simulate

    evaluation = seeds is None or tuple(seeds) == EVALUATION_SEEDS
    run_seeds = check_seeds(EVALUATION_SEEDS if seeds is None else seeds, evaluation=evaluation)
    if evaluation and seconds != SECONDS:
        raise ValueError(
            f"seconds: the evaluation runs {SECONDS:g} s; shorter runs take development seeds"
        )
    models = tuple(error_models or ERROR_MODELS)
    for m in models:
        if m not in ERROR_MODELS:
            raise ValueError(f"error model: unknown {m!r}; known: {', '.join(ERROR_MODELS)}")
    t_start = time.perf_counter()
    by_model: dict[str, Any] = {}
    cpu_hour: dict[str, float] = {}
    first_one: Recording | None = None
    for model in models:
        base = load("workshop-6", error_model=model)
        runs_one: list[dict[str, Scores]] = []
        runs_two: list[dict[str, Scores]] = []
        bones_one: dict[str, list[float]] = {"ours": [], "ours_causal": []}
        bones_two: dict[str, list[float]] = {"ours": [], "ours_causal": []}
        for k, seed in enumerate(run_seeds):
            one_rec = simulate(
                dataclasses.replace(base, workers=base.workers[:1]), seconds=seconds, seed=seed
            )
            two_rec = simulate(base, seconds=seconds, seed=seed)
            timed = model == DEFAULT_ERROR_MODEL and k == 0
            one, extra_one = evaluate(one_rec, seconds=seconds if timed else None)
            two, extra_two = evaluate(two_rec, seconds=seconds if timed else None)
            if timed:
                first_one = one_rec
                cpu_hour = {
                    "offline_6x1": extra_one["cpu_seconds_per_hour"]["offline"],
                    "offline_6x2": extra_two["cpu_seconds_per_hour"]["offline"],
                    "tick_by_tick_6x1": extra_one["cpu_seconds_per_hour"]["tick_by_tick"],
                    "tick_by_tick_6x2": extra_two["cpu_seconds_per_hour"]["tick_by_tick"],
                }
            runs_one.append(one)
            runs_two.append(two)
            for m in bones_one:
                bones_one[m].append(extra_one["bone_sd_mm"][m]["max"])
                bones_two[m].append(extra_two["bone_sd_mm"][m]["max"])
        by_model[model] = {
            "methods": _spread_scores(runs_one),
            "two_workers": _spread_scores(runs_two),
            "bone_sd_mm_max": {
                "one_worker": {m: spread(v) for m, v in bones_one.items()},
                "two_workers": {m: spread(v) for m, v in bones_two.items()},
            },
        }
    top_model = DEFAULT_ERROR_MODEL if DEFAULT_ERROR_MODEL in by_model else models[0]
    top = by_model[top_model]
    one_med = _medians(top["methods"])
    two_med = _medians(top["two_workers"])
    bones_med = {
        "one": {"max": top["bone_sd_mm_max"]["one_worker"]["ours"]["median"]},
        "two": {"max": top["bone_sd_mm_max"]["two_workers"]["ours"]["median"]},
    }
    timing: dict[str, float] = {}
    if first_one is not None:
        wall_6, cpu_6 = tick_times_us(first_one)
        wall_10, cpu_10 = tick_times_us(scene(5.0, n_sensors=10, n_persons=6, seed=run_seeds[0]), 0)
        timing = {
            "6x1": float(np.median(cpu_6)),
            "10x6": float(np.median(cpu_10)),
            "6x1_wall": float(np.median(wall_6)),
            "10x6_wall": float(np.median(wall_10)),
            **cpu_hour,
        }
    else:
        timing = dict.fromkeys(
            ("6x1", "10x6", "6x1_wall", "10x6_wall", "offline_6x1", "offline_6x2"), float("nan")
        )
        timing |= {"tick_by_tick_6x1": float("nan"), "tick_by_tick_6x2": float("nan")}
    load_avg = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    targets = _targets(one_med, two_med, timing, bones_med)
    real = real_two_view() if REAL_TWO_VIEW.exists() else None
    doc: dict[str, Any] = {
        "benchmark": "fusion",
        "date": date.today().isoformat(),
        "command": "ergotrack bench fusion",
        "setup": {
            "preset": "workshop-6",
            "seconds": seconds,
            "seeds": list(run_seeds),
            "evaluation_seeds": evaluation,
            "registration": "ground truth cam_to_world and clocks (all methods the same)",
            "latency_ms": LATENCY_NS / 1e6,
            "coverage": "share of observed (person, instant) pairs with all 25 joints < 100 mm",
            "coverage_body": "the same over the 21 body joints (no hand tips, no thumbs)",
            "coverage_body_seen": "coverage_body over the observed pairs where every body "
            "joint has a position in some sensor's body of the person (the instants where "
            "a view holds what is scored)",
            "top_level": f"error model {top_model}, each figure the median over the seeds",
        },
        "seeds": list(run_seeds),
        "error_models": list(models),
        "methods": one_med,
        "two_workers": two_med,
        "by_error_model": by_model,
        "bone_sd_mm_max": {"one_worker": bones_med["one"]["max"],
                           "two_workers": bones_med["two"]["max"]},
        "offline_seconds_per_hour": {
            "6_sensors_1_person": timing["offline_6x1"],
            "6_sensors_2_persons": timing["offline_6x2"],
            "tick_by_tick": {
                "6_sensors_1_person": timing["tick_by_tick_6x1"],
                "6_sensors_2_persons": timing["tick_by_tick_6x2"],
            },
            "measure": "CPU seconds of this process per hour of recording (one core), "
            f"seed {run_seeds[0]}, {DEFAULT_ERROR_MODEL}",
        },
        "timing": {
            "us_per_tick_median": {
                "6_sensors_1_person": timing["6x1"],
                "10_sensors_6_persons": timing["10x6"],
            },
            "measure": "CPU time of the process per tick (one core); wall time beside it",
            "us_per_tick_median_wall": {
                "6_sensors_1_person": timing["6x1_wall"],
                "10_sensors_6_persons": timing["10x6_wall"],
            },
            "load_average_1min": load_avg,
            "cpu_count": os.cpu_count(),
            "machine": (
                f"{platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}"
            ),
        },
        "targets": targets,
        "real_two_view": real,
        "wall_s": round(time.perf_counter() - t_start, 1),
    }  # fmt: skip
    cols = ("mpjpe_mm", "mpjpe_mm_p95", "jitter_mm", "coverage", "coverage_body",
            "coverage_body_seen", "lr_swaps", "id_switches")  # fmt: skip
    for model, res in by_model.items():
        for title, key in (("one worker", "methods"), ("two workers", "two_workers")):
            table = Table(
                title=f"fusion, workshop-6, {model}, {title} ({seconds:g} s, median \\[min-max] "
                f"over seeds {', '.join(map(str, run_seeds))})",
                title_justify="left",
            )
            table.add_column("method", justify="left")
            for col in cols:
                table.add_column(col, justify="right")
            for m, fields in res[key].items():
                row = []
                for col in cols:
                    v = fields[col]
                    fmt = ".3f" if col.startswith("coverage") else (
                        ".0f" if col in ("lr_swaps", "id_switches") else ".1f")  # fmt: skip
                    row.append(f"{v['median']:{fmt}} \\[{v['min']:{fmt}}-{v['max']:{fmt}}]")
                table.add_row(m, *row)
            console.print(table)
        b = res["bone_sd_mm_max"]
        console.print(
            f"{model}: largest bone-length SD within a person (mm, median over seeds): one "
            f"worker ours {b['one_worker']['ours']['median']:.1f}, causal "
            f"{b['one_worker']['ours_causal']['median']:.1f}; two workers ours "
            f"{b['two_workers']['ours']['median']:.1f}, causal "
            f"{b['two_workers']['ours_causal']['median']:.1f}"
        )
    console.print(
        f"CPU seconds per hour of recording: offline 6 x 1 {timing['offline_6x1']:.0f}, "
        f"6 x 2 {timing['offline_6x2']:.0f}; tick by tick 6 x 1 "
        f"{timing['tick_by_tick_6x1']:.0f}, 6 x 2 {timing['tick_by_tick_6x2']:.0f}"
    )
    console.print(
        f"us per tick (median CPU time, wall in brackets): 6 sensors x 1 person "
        f"{timing['6x1']:.0f} ({timing['6x1_wall']:.0f}), 10 sensors x 6 persons "
        f"{timing['10x6']:.0f} ({timing['10x6_wall']:.0f}); load average {load_avg:.1f} "
        f"on {os.cpu_count()} cores"
    )
    if real is not None:
        table = Table(
            title=f"real two-view recording (Azure Kinect, {real['frames']} frames): each view "
            "against the fused skeleton",
            title_justify="left",
        )
        for col in ("view", "median to fused mm", "L/R swapped", "jitter mm", "joints present"):
            table.add_column(col, justify="left" if col == "view" else "right")
        for sid, v in real["views"].items():
            table.add_row(
                sid,
                f"{v['median_to_fused_mm']:.1f}",
                f"{v['lr_swapped_share']:.3f}",
                f"{v['jitter_mm']:.1f}",
                f"{v['joints_present']:.1f}",
            )
        table.add_row(
            "fused",
            "-",
            "-",
            f"{real['fused']['jitter_mm']:.1f}",
            f"{real['fused']['joints_present']:.1f}",
        )
        console.print(table)
        console.print(
            f"median distance between the two views: {real['median_between_views_mm']:.1f} mm"
        )
    for name, ok in targets.items():
        console.print(f"target {name}: {'met' if ok else '[red]NOT met[/]'}")
    if json_path is not None:
        json_path.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return doc
