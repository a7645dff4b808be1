"""Fuse a whole recording: the engine driven over a regular grid of fusion instants.

Every frame is pushed in reference-time order just before the first instant that needs it
(the frame after the instant must be in the buffer to interpolate), then the engine fuses.
The result is a :class:`~tracking.recording.Recording` with one sensor, ``fusion``, whose
bodies are the persons (``tracking_id`` = person id) in the world frame; the input's ground
truth is kept for evaluation, the input problems are listed in ``meta["fusion_issues"]``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tracking.conventions import KINECT2_PERIOD_NS
from tracking.errors import ValidationError
from tracking.fusion.align import repair_clock_jumps
from tracking.fusion.engine import FUSION_SENSOR_ID, FusedFrame, FusionConfig, FusionEngine
from tracking.fusion.issues import IssueLog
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
) -> tuple[Recording, IssueLog]:
    """Fuse ``recording`` offline: the fused recording and the input problems found."""
    missing = [sid for sid in recording.streams if sid not in cam_to_world]
    known = {sid: m for sid, m in cam_to_world.items() if sid in recording.streams}
    if not known:
        raise ValidationError(
            f"no registered sensor in the recording: it has {sorted(recording.streams)}, "
            f"the registration {sorted(cam_to_world)}"
        )
    engine = FusionEngine(known, clocks, config)
    for sid in missing:
        engine.issues.report("unknown_sensor", sid, 0, "no registration: left out of fusion")
    frames = list(fuse_frames(recording, known, clocks, config, period_ns=period_ns, engine=engine))
    return fused_recording(frames, recording, engine.issues), engine.issues
