"""Where a sensor service's frames come from: a recording replayed live, the simulator live,
and (optional, Windows only) the Kinect v2 SDK.

A source is an object with ``info`` (:class:`~tracking.recording.SensorInfo`), ``clock()``
(now on the source's clock, ns) and an async ``run(push)`` that calls ``push(frame)`` for
every frame as it is captured, until cancelled.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np
import numpy.typing as npt

from tracking.body import SensorFrame
from tracking.conventions import KINECT2_PERIOD_NS, NS_PER_S
from tracking.errors import ValidationError
from tracking.recording import Recording, SensorInfo, SensorStream
from tracking.sync import ClockModel


class FrameSource(Protocol):
    info: SensorInfo

    def clock(self) -> int: ...

    async def run(self, push: Callable[[SensorFrame], object]) -> None: ...


def _stream_of(recording: Recording, sensor_id: str) -> SensorStream:
    if sensor_id not in recording.streams:
        raise ValidationError(
            f"the recording has no sensor {sensor_id!r}; it has {list(recording.streams)}"
        )
    stream = recording.streams[sensor_id]
    if stream.n_frames == 0:
        raise ValidationError(f"sensor {sensor_id!r} has no frames to serve")
    return stream


async def _play(
    stream: SensorStream,
    due_wall_ns: npt.NDArray[np.int64],
    stamp_ns: npt.NDArray[np.int64],
    frame_numbers: npt.NDArray[np.int64],
    push: Callable[[SensorFrame], object],
    start: int = 0,
) -> None:
    """Push frame ``i`` at wall time ``due_wall_ns[i]``, stamped ``stamp_ns[i]``."""
    for i in range(start, stream.n_frames):
        delay = (int(due_wall_ns[i]) - time.time_ns()) / NS_PER_S
        if delay > 0:
            await asyncio.sleep(delay)
        frame = stream.frame(i)
        push(
            SensorFrame(
                sensor_id=frame.sensor_id,
                frame_number=int(frame_numbers[i]),
                timestamp_ns=int(stamp_ns[i]),
                bodies=frame.bodies,
                floor_plane=frame.floor_plane,
            )
        )


class ReplaySource:
    """Plays one sensor of a recording in real time (``speed`` times real time), looping.

    Frames keep their recorded intervals (scaled by ``1 / speed``) and frame-number gaps;
    timestamps are the instants they are served at on this machine's clock (``time.time_ns``),
    so the service behaves like a live sensor, and frame numbers keep counting across loops.
    """

    def __init__(
        self, recording: Recording, sensor_id: str, *, speed: float = 1.0, loop: bool = True
    ) -> None:
        if not speed > 0:
            raise ValidationError(f"speed must be positive, got {speed}")
        self.stream = _stream_of(recording, sensor_id)
        self.info = recording.sensor(sensor_id)
        self.speed = speed
        self.loop = loop

    def clock(self) -> int:
        return time.time_ns()

    async def run(self, push: Callable[[SensorFrame], object]) -> None:
        ts = self.stream.timestamp_ns
        fn = self.stream.frame_number
        period = int(np.median(np.diff(ts))) if ts.size > 1 else NS_PER_S // 30
        span_ts = int(ts[-1] - ts[0]) + period
        span_fn = int(fn[-1] - fn[0]) + 1
        start = time.time_ns()
        lap = 0
        while True:
            speed = self.speed  # may change through the control endpoint between laps
            due = start + ((ts - ts[0]) / speed).astype(np.int64)
            await _play(self.stream, due, due, fn - fn[0] + lap * span_fn, push)
            if not self.loop:
                return
            start += int(span_ts / speed)
            lap += 1


class SimulatedSource:
    """One camera of a simulated scenario, served live and in step with every other camera.

    The scenario is simulated once (``seconds`` of it) and played in a loop whose phase is
    fixed to ``epoch_ns`` (default: the Unix epoch; the demo starts its scenario now), so
    services started at different moments, each simulating the same scenario with the same
    seed, show the same instant of the same motion. The source's clock is the machine's
    clock with the camera's simulated offset and drift (the ground truth's clock model),
    which the fusion service must estimate. A frame is served at the instant its timestamp
    names (the simulator's timestamps already lag the pose by the camera's acquisition
    latency, as the SDK's do).
    """

    def __init__(self, recording: Recording, sensor_id: str, *, epoch_ns: int = 0) -> None:
        truth = recording.truth
        if truth is None or sensor_id not in truth.sensors:
            raise ValidationError(f"sensor {sensor_id!r}: the recording has no simulated truth")
        self.stream = _stream_of(recording, sensor_id)
        self.info = recording.sensor(sensor_id)
        st = truth.sensors[sensor_id]
        self.model = ClockModel(st.clock_offset_ns, st.clock_drift_ppm)
        ref = self.model.to_reference(self.stream.timestamp_ns)
        # The loop spans the rig's whole simulated time on the reference clock, a whole number
        # of nominal periods, so every camera loops alike and a loop boundary looks like
        # ordinary frames to anyone checking timestamps against frame numbers.
        starts, ends = [], []
        for k, other in recording.streams.items():
            if other.n_frames and k in truth.sensors:
                tk = truth.sensors[k]
                r = ClockModel(tk.clock_offset_ns, tk.clock_drift_ppm).to_reference(
                    other.timestamp_ns[[0, -1]]
                )
                starts.append(int(r[0]))
                ends.append(int(r[1]))
        rig_ref0 = min(starts)
        self.frames_per_lap = int(np.ceil((max(ends) - rig_ref0) / KINECT2_PERIOD_NS)) + 1
        self.span_ns = self.frames_per_lap * KINECT2_PERIOD_NS
        self.phase_ns = (ref - rig_ref0).astype(np.int64)
        self.epoch_ns = int(epoch_ns)

    def _to_sensor(self, reference_ns: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
        # The simulated drift counts from the start of the loop, not from 1970, as in the
        # simulated recording: a camera that drifts 15 ppm is off by its offset plus 15 us per
        # second into the loop (about a millisecond at the end of a one-minute loop).
        anchor = self.epoch_ns + (reference_ns - self.epoch_ns) // self.span_ns * self.span_ns
        return self.model.to_sensor(reference_ns - anchor) + anchor

    def clock(self) -> int:
        return int(self._to_sensor(np.array([time.time_ns()]))[0])

    async def run(self, push: Callable[[SensorFrame], object]) -> None:
        now = time.time_ns()
        lap = (now - self.epoch_ns) // self.span_ns
        # The camera starts with the frame after now; from then on it misses none: a lap
        # this service begins late (a busy machine) serves its first frames late, as a
        # camera's driver hands over frames it captured while the computer was busy.
        first = int(np.searchsorted(self.epoch_ns + lap * self.span_ns + self.phase_ns, now))
        while True:
            capture = self.epoch_ns + lap * self.span_ns + self.phase_ns
            stamps = self._to_sensor(capture)
            # Frame numbers count nominal periods since the Unix epoch: never negative, the same
            # for every service of the rig, and steady across loop boundaries.
            numbers = np.rint(capture / KINECT2_PERIOD_NS).astype(np.int64)
            await _play(self.stream, capture, stamps, numbers, push, first)
            first, lap = 0, lap + 1
