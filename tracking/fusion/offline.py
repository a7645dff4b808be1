"""Fuse a whole recording over a regular grid of fusion instants.

Two paths give the same kind of result, a :class:`~tracking.recording.Recording` with one
sensor, ``fusion``, whose bodies are the persons (``tracking_id`` = person id) in the world
frame; the input's ground truth is kept for evaluation, the input problems are listed in
``meta["fusion_issues"]``:

* **offline** (the default of :func:`fuse_recording`): the batch path
  (:mod:`~tracking.fusion.batch`) combines every instant's views as arrays, the
  fixed-interval smoother (:mod:`~tracking.fusion.smoother`) uses past and future, and the
  kinematic body (:mod:`~tracking.fusion.kinematic`) holds each person to one set of bone
  lengths, which ``meta["bone_lengths_m"]`` lists per person id; a joint hidden for up to
  0.5 s is bridged along that body from its neighbour (:mod:`~tracking.fusion.bridge`, state
  Inferred). Each joint's ``confidence``
  carries its standard deviation ``sigma``: ``confidence = 1 / (1 + (sigma / 30 mm)^2)``
  (:func:`sigma_from_confidence` reads it back).
* **causal** (``causal=True``, :func:`fuse_frames`): the live engine driven tick by tick;
  every frame is pushed in reference-time order just before the first instant that needs it
  (the frame after the instant must be in the buffer to interpolate), then the engine fuses.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking.body import TrackingState
from tracking.conventions import KINECT2_PERIOD_NS, NS_PER_S
from tracking.errors import ValidationError
from tracking.fusion.align import repair_clock_jumps
from tracking.fusion.bridge import BridgeConfig, bridge
from tracking.fusion.engine import FUSION_SENSOR_ID, FusedFrame, FusionConfig, FusionEngine
from tracking.fusion.issues import IssueLog
from tracking.fusion.kinematic import BONE_NAMES, BodyConfig, estimate_bones, fit_body
from tracking.fusion.smoother import SmootherConfig, measurement_variance, smooth
from tracking.recording import Recording, SensorInfo, SensorStream
from tracking.sync import ClockModel


@dataclass(frozen=True)
class _Frames:
    """All frames of all sensors in push order."""

    t_ref: npt.NDArray[np.int64]
    sensor: npt.NDArray[np.int64]
    index: npt.NDArray[np.int64]


def _push_order(streams: list[SensorStream], clocks: list[ClockModel], latency_ns: int) -> _Frames:
    t, s, i = [], [], []
    for k, (stream, clock) in enumerate(zip(streams, clocks, strict=True)):
        fixed, _ = repair_clock_jumps(stream.timestamp_ns, stream.frame_number)
        t.append(clock.to_reference(fixed) - latency_ns)
        s.append(np.full(stream.n_frames, k, dtype=np.int64))
        i.append(np.arange(stream.n_frames, dtype=np.int64))
    t_all = np.concatenate(t) if t else np.zeros(0, dtype=np.int64)
    order = np.argsort(t_all, kind="stable")
    return _Frames(t_all[order], np.concatenate(s)[order], np.concatenate(i)[order])


def fuse_frames(
    recording: Recording,
    cam_to_world: Mapping[str, npt.ArrayLike],
    clocks: Mapping[str, ClockModel] | None = None,
    config: FusionConfig | None = None,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    engine: FusionEngine | None = None,
) -> Iterator[FusedFrame]:
    """Fused frames of ``recording`` every ``period_ns`` over its time span (reference clock).

    Sensors of the recording without a pose in ``cam_to_world`` are left out (and reported
    by the engine once); ``engine`` may be passed to read its :attr:`~FusionEngine.issues`.
    """
    engine = engine or FusionEngine(cam_to_world, clocks, config)
    cfg = engine.config
    streams = [recording.streams[sid] for sid in recording.streams]
    clk = [(clocks or {}).get(s.sensor_id, ClockModel()) for s in streams]
    frames = _push_order(streams, clk, cfg.align.latency_ns)
    if frames.t_ref.size == 0:
        return
    bounds = [np.searchsorted(s.body_frame, np.arange(s.n_frames + 1)) for s in streams]
    lookahead = cfg.align.max_gap_ns
    t0 = int(frames.t_ref[0])
    n_ticks = int((int(frames.t_ref[-1]) - t0) // period_ns) + 1
    k = 0
    n = frames.t_ref.shape[0]
    # Plain Python lists for the per-frame bookkeeping (numpy scalars cost a call each).
    t_ref, sensor, index = frames.t_ref.tolist(), frames.sensor.tolist(), frames.index.tolist()
    bound = [b.tolist() for b in bounds]
    frame_number = [s.frame_number.tolist() for s in streams]
    timestamp = [s.timestamp_ns.tolist() for s in streams]
    for tick in range(n_ticks):
        t = t0 + tick * period_ns
        while k < n and t_ref[k] <= t + lookahead:
            s = sensor[k]
            st = streams[s]
            f = index[k]
            lo, hi = bound[s][f], bound[s][f + 1]
            engine.push_arrays(
                st.sensor_id,
                frame_number[s][f],
                timestamp[s][f],
                st.tracking_id[lo:hi],
                st.positions[lo:hi],
                st.states[lo:hi],
                st.orientations[lo:hi],
                None if st.confidence is None else st.confidence[lo:hi],
            )
            k += 1
        yield engine.fuse(t)


def fused_recording(
    frames: list[FusedFrame], source: Recording, issues: IssueLog | None = None
) -> Recording:
    """A recording with the one sensor ``fusion`` holding ``frames``, the ground truth of
    ``source`` and, in ``meta``, where it came from and what was wrong with its input."""
    stream = SensorStream.from_frames(FUSION_SENSOR_ID, [f.to_sensor_frame() for f in frames])
    return Recording(
        sensors=(SensorInfo(FUSION_SENSOR_ID, model="ergotrack fusion"),),
        streams={FUSION_SENSOR_ID: stream},
        truth=source.truth,
        meta={
            "source": "fusion",
            "fused_sensors": list(frames[0].sensor_ids) if frames else [],
            "input_meta": dict(source.meta),
            "frame": "world (registered); tracking_id = person id",
            "fusion_issues": [] if issues is None else issues.to_list(),
        },
    )


def fuse_recording(
    recording: Recording,
    cam_to_world: Mapping[str, npt.ArrayLike],
    clocks: Mapping[str, ClockModel] | None = None,
    config: FusionConfig | None = None,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    causal: bool = False,
    smoother: SmootherConfig | None = None,
    body: BodyConfig | None = None,
) -> tuple[Recording, IssueLog]:
    """Fuse ``recording``: the fused recording and the input problems found. Offline
    (smoother and kinematic body) unless ``causal`` (the live engine tick by tick); see the
    module docstring."""
    missing = [sid for sid in recording.streams if sid not in cam_to_world]
    known = {sid: m for sid, m in cam_to_world.items() if sid in recording.streams}
    if not known:
        raise ValidationError(
            f"no registered sensor in the recording: it has {sorted(recording.streams)}, "
            f"the registration {sorted(cam_to_world)}"
        )
    if not causal:
        issues = IssueLog()
        for sid in missing:
            issues.report("unknown_sensor", sid, 0, "no registration: left out of fusion")
        result = fuse_offline(
            recording, known, clocks, config, period_ns=period_ns, issues=issues,
            smoother=smoother, body=body,
        )  # fmt: skip
        return offline_recording(result, recording, issues), issues
    engine = FusionEngine(known, clocks, config)
    for sid in missing:
        engine.issues.report("unknown_sensor", sid, 0, "no registration: left out of fusion")
    frames = list(fuse_frames(recording, known, clocks, config, period_ns=period_ns, engine=engine))
    return fused_recording(frames, recording, engine.issues), engine.issues


#: The standard deviation at which a fused joint's confidence is one half (m).
SIGMA_HALF_M: Final = 0.03


def confidence_from_sigma(sigma: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``1 / (1 + (sigma / 30 mm)^2)``; NaN (no estimate) gives 0."""
    s = np.asarray(sigma, dtype=np.float64)
    return np.asarray(np.where(np.isfinite(s), 1.0 / (1.0 + (s / SIGMA_HALF_M) ** 2), 0.0))


def sigma_from_confidence(confidence: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The standard deviation (m) an offline-fused joint's ``confidence`` stands for (inverse
    of :func:`confidence_from_sigma`; 0 gives inf)."""
    c = np.asarray(confidence, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(np.where(c > 0, SIGMA_HALF_M * np.sqrt(1.0 / c - 1.0), np.inf))


@dataclass(frozen=True)
class OfflineFusion:
    """The offline result as arrays: ``t_ns`` (T,), ``person_id`` (P,), ``present`` (T, P),
    ``positions`` (T, P, 25, 3) m (NaN: no estimate), ``sigma`` (T, P, 25) their standard
    deviation (m; NaN where unknown: methods other than ``ours``), ``states`` (T, P, 25),
    ``orientations`` (T, P, 25, 4), ``bones`` (P, 24) each person's bone lengths (m),
    ``measured`` (T, P, 25, 3) the combined views before smoothing, ``sensor_ids``,
    ``bridged`` (T, P, 25) the joints placed along the kinematic body across a gap
    (:mod:`~tracking.fusion.bridge`; their state is Inferred), and ``views`` (S, T, P, 25, 3)
    when kept."""

    t_ns: npt.NDArray[np.int64]
    person_id: npt.NDArray[np.int64]
    present: npt.NDArray[np.bool_]
    positions: npt.NDArray[np.float64]
    sigma: npt.NDArray[np.float64]
    states: npt.NDArray[np.uint8]
    orientations: npt.NDArray[np.float64]
    bones: npt.NDArray[np.float64]
    measured: npt.NDArray[np.float64]
    sensor_ids: tuple[str, ...]
    bridged: npt.NDArray[np.bool_]
    views: npt.NDArray[np.float64] | None = None


def fuse_offline(
    recording: Recording,
    cam_to_world: Mapping[str, npt.ArrayLike],
    clocks: Mapping[str, ClockModel] | None = None,
    config: FusionConfig | None = None,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    issues: IssueLog | None = None,
    smoother: SmootherConfig | None = None,
    body: BodyConfig | None = None,
    keep_views: bool = False,
    bridging: BridgeConfig | None = BridgeConfig(),
) -> OfflineFusion:
    """The offline path as arrays (module docstring). ``config.filter = None`` or a method
    other than ``ours`` gives the combined views unsmoothed, as the live engine does.
    ``bridging``: how the joints the smoother has no estimate of are placed along the
    kinematic body across short gaps (:mod:`~tracking.fusion.bridge`; ``None``: not)."""
    from tracking.fusion.batch import measure

    cfg = config or FusionConfig()
    m = measure(
        recording, cam_to_world, clocks, cfg, period_ns=period_ns, issues=issues,
        keep_views=keep_views,
    )  # fmt: skip
    p_n = m.person_id.shape[0]
    present = m.present
    tracked = m.states == int(TrackingState.Tracked)
    bridged = np.zeros(m.weight.shape, dtype=bool)
    if cfg.method == "ours" and cfg.filter is not None:
        sc = smoother or SmootherConfig(filter=cfg.filter)
        r = measurement_variance(m.weight, sc)
        sm = smooth(m.positions, r, period_ns / NS_PER_S, sc)
        good = tracked & (m.weight >= (body or BodyConfig()).min_weight)
        good &= np.nan_to_num(sm.sigma, nan=np.inf) <= (body or BodyConfig()).max_sigma_m
        bones = estimate_bones(sm.positions, good, body)
        positions, sigma = sm.positions, sm.sigma
        if bridging is not None:
            br = bridge(positions, present, bones, period_ns / NS_PER_S, bridging)
            positions, sigma = br.positions, np.where(br.bridged, br.sigma, sigma)
            bridged = br.bridged
        # The fit after bridging: a bridged joint's other bones (a knee bridged from its hip,
        # the ankle seen) are held too, the less certain joint moving the more.
        positions = fit_body(positions, sigma, bones, body)
    else:
        positions = m.positions
        sigma = np.full(m.weight.shape, np.nan)
        bones = np.full((p_n, len(BONE_NAMES)), np.nan)
    positions = np.where(present[..., None, None], positions, np.nan)
    have = np.isfinite(positions).all(axis=-1)
    states = np.where(
        have, np.where(tracked, TrackingState.Tracked, TrackingState.Inferred), 0
    ).astype(np.uint8)
    return OfflineFusion(
        t_ns=m.t_ns,
        person_id=m.person_id,
        present=present & have.any(axis=-1),
        positions=positions,
        sigma=np.where(have, sigma, np.nan),
        states=states,
        orientations=m.orientations,
        bones=bones,
        measured=m.positions,
        sensor_ids=m.sensor_ids,
        bridged=bridged & have,
        views=m.views,
    )


def offline_recording(
    result: OfflineFusion, source: Recording, issues: IssueLog | None = None
) -> Recording:
    """The fused recording of an offline result (module docstring)."""
    t_n = result.t_ns.shape[0]
    tt, pp = np.nonzero(result.present)
    conf = np.where(
        np.isfinite(result.sigma[tt, pp]),
        confidence_from_sigma(result.sigma[tt, pp]),
        np.isfinite(result.positions[tt, pp]).all(axis=-1) * 0.5,
    )
    stream = SensorStream(
        sensor_id=FUSION_SENSOR_ID,
        frame_number=np.arange(t_n, dtype=np.int64),
        timestamp_ns=result.t_ns,
        floor_plane=np.full((t_n, 4), np.nan),
        body_frame=tt.astype(np.int64),
        tracking_id=result.person_id[pp].astype(np.uint64),
        positions=result.positions[tt, pp].astype(np.float32),
        states=result.states[tt, pp],
        orientations=np.nan_to_num(result.orientations[tt, pp], nan=0.0).astype(np.float32),
        hand_states=np.zeros((tt.shape[0], 2), dtype=np.uint8),
        confidence=conf.astype(np.float32),
    )
    bones = {
        str(int(pid)): {
            name: (None if not np.isfinite(v) else round(float(v), 5))
            for name, v in zip(BONE_NAMES, result.bones[i], strict=True)
        }
        for i, pid in enumerate(result.person_id.tolist())
    }
    return Recording(
        sensors=(SensorInfo(FUSION_SENSOR_ID, model="ergotrack fusion"),),
        streams={FUSION_SENSOR_ID: stream},
        truth=source.truth,
        meta={
            "source": "fusion",
            "fusion_path": "offline (smoother, kinematic body, short gaps bridged)",
            "fused_sensors": list(result.sensor_ids),
            "input_meta": dict(source.meta),
            "frame": "world (registered); tracking_id = person id",
            "bone_lengths_m": bones,
            "joint_confidence": "1 / (1 + (sigma / 30 mm)^2), sigma the joint's standard "
            "deviation (m, per coordinate)",
            "fusion_issues": [] if issues is None else issues.to_list(),
        },
    )
