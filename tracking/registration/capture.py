"""Capture: per sensor, the Neck trajectory of the one person walking, and the floor.

The paper (4.2) registers from the neck joint only: it is front/rear invariant, independent of
the body's orientation and jitters little. A sample is used when the Neck is Tracked (Inferred
necks are guesses). The checks here turn bad registration input into a
:class:`~tracking.registration.errors.RegistrationError` with what to do about it:

* no person in a sensor's view, or too few samples;
* two people during the walk (several bodies with a Tracked neck in too many frames; a few such
  frames, e.g. a passer-by, are dropped);
* a clock jump (timestamps that go backwards, or a gap in time that the frame counter does not
  show).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking.body import Joint, JointSeries, TrackingState
from tracking.conventions import KINECT2_PERIOD_NS, NS_PER_S
from tracking.recording import Recording, SensorStream
from tracking.registration.errors import RegistrationError
from tracking.registration.floor import FloorEstimate, estimate_floor

FloatArray = npt.NDArray[np.float64]

#: Share of person frames with two or more Tracked necks above which the walk had two people.
MAX_CROWDED_SHARE: Final = 0.05
#: A timestamp step that differs from what the frame counter says by more than this is a jump.
CLOCK_JUMP_NS: Final = 250_000_000


@dataclass(frozen=True, eq=False)
class NeckTrack:
    """One sensor's registration input.

    ``series`` holds every joint of the person's samples whose Neck is Tracked (camera space,
    sensor clock, strictly increasing timestamps); ``neck`` is its ``(T, 3)`` float64 Neck
    column (m). ``floor`` is the sensor's median floor (``None`` without estimates).
    ``crowded_frames`` counts frames dropped because they held several people.
    """

    sensor_id: str
    series: JointSeries
    floor: FloorEstimate | None
    crowded_frames: int = 0

    @property
    def timestamp_ns(self) -> npt.NDArray[np.int64]:
        return self.series.timestamp_ns

    @property
    def neck(self) -> FloatArray:
        return np.asarray(self.series.positions[:, Joint.Neck], dtype=np.float64)

    def __len__(self) -> int:
        return len(self.series)


def check_clock(stream: SensorStream) -> None:
    """:class:`RegistrationError` when the sensor's timestamps go backwards or jump."""
    ts = stream.timestamp_ns
    if len(ts) < 2:
        return
    dt = np.diff(ts)
    back = np.flatnonzero(dt <= 0)
    if back.size:
        i = int(back[0])
        raise RegistrationError(
            f"the clock jumps back by {-dt[i] / 1e6:.1f} ms at frame {stream.frame_number[i + 1]}"
            " (timestamps must increase); check the sensor PC's time synchronisation and "
            "register again",
            sensor=stream.sensor_id,
            code="clock_back",
            params={"ms": round(float(-dt[i]) / 1e6, 1), "frame": int(stream.frame_number[i + 1])},
        )
    expected = np.diff(stream.frame_number) * KINECT2_PERIOD_NS
    jump = np.flatnonzero(np.abs(dt - expected) > CLOCK_JUMP_NS)
    if jump.size:
        i = int(jump[0])
        raise RegistrationError(
            f"the clock jumps by {(dt[i] - expected[i]) / 1e6:+.0f} ms at frame "
            f"{stream.frame_number[i + 1]} (the frame counter advanced "
            f"{int(np.diff(stream.frame_number)[i])}); check the sensor PC's time "
            "synchronisation and register again",
            sensor=stream.sensor_id,
            code="clock_jump",
            params={
                "ms": round(float(dt[i] - expected[i]) / 1e6),
                "frame": int(stream.frame_number[i + 1]),
            },
        )


def capture_neck(
    stream: SensorStream, *, start_ns: int | None = None, stop_ns: int | None = None
) -> NeckTrack:
    """The Neck trajectory of the single person in ``stream`` (optionally only frames with
    ``start_ns <= timestamp < stop_ns``, sensor clock). See the module docstring for checks."""
    check_clock(stream)
    ts_frame = stream.timestamp_ns
    frame_ok = np.ones(stream.n_frames, dtype=bool)
    if start_ns is not None:
        frame_ok &= ts_frame >= start_ns
    if stop_ns is not None:
        frame_ok &= ts_frame < stop_ns
    floor = estimate_floor(stream.floor_plane[frame_ok])
    body_ok = frame_ok[stream.body_frame] & (stream.states[:, Joint.Neck] == TrackingState.Tracked)
    per_frame = np.bincount(stream.body_frame[body_ok], minlength=stream.n_frames)
    person_frames = int(np.count_nonzero(per_frame))
    crowded = int(np.count_nonzero(per_frame > 1))
    if person_frames and crowded > MAX_CROWDED_SHARE * person_frames:
        raise RegistrationError(
            f"{crowded} of {person_frames} frames show two or more people; registration needs "
            "exactly one person walking (ask everyone else to leave the tracking area)",
            sensor=stream.sensor_id,
            code="crowded",
            params={"crowded": crowded, "frames": person_frames},
        )
    single = body_ok & (per_frame[stream.body_frame] == 1)
    sel = np.flatnonzero(single)
    series = JointSeries(
        timestamp_ns=ts_frame[stream.body_frame[sel]],
        positions=stream.positions[sel],
        states=stream.states[sel],
        orientations=stream.orientations[sel],
    )
    return NeckTrack(stream.sensor_id, series, floor, crowded)


def capture(
    recording: Recording,
    *,
    start_s: float | None = None,
    stop_s: float | None = None,
) -> dict[str, NeckTrack]:
    """:func:`capture_neck` of every sensor of ``recording``; ``start_s`` / ``stop_s`` cut a
    window in seconds after each sensor's first frame. Raises :class:`RegistrationError` for
    fewer than two sensors or no person in any view."""
    if len(recording.sensors) < 2:
        raise RegistrationError(
            f"the recording has {len(recording.sensors)} sensor(s); registration relates at "
            "least two sensors",
            code="too_few_sensors",
            params={"n": len(recording.sensors)},
        )
    tracks: dict[str, NeckTrack] = {}
    for info in recording.sensors:
        stream = recording.streams[info.sensor_id]
        t0 = int(stream.timestamp_ns[0]) if stream.n_frames else 0
        tracks[info.sensor_id] = capture_neck(
            stream,
            start_ns=None if start_s is None else t0 + int(start_s * NS_PER_S),
            stop_ns=None if stop_s is None else t0 + int(stop_s * NS_PER_S),
        )
    if all(len(t) == 0 for t in tracks.values()):
        raise RegistrationError(
            "no sensor saw a person with a tracked neck; one person must walk through the "
            "overlapping views",
            code="nobody_seen",
        )
    return tracks
