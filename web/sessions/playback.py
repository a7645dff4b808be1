"""Playback of a session: the analysed skeleton's joints per frame, from the stored recording.

The skeleton is the one the analysis uses (:func:`web.analysis.engine.worker_skeleton`: fused
in the world frame, or one camera's track levelled onto its floor by
:func:`tracking.registration.floor.cam_to_floor`, so ``y`` is up and the floor is ``y = 0``
either way). Times are seconds from the skeleton's first frame, the time axis of the angle
and score plots. Choosing the skeleton reads the whole file and may fuse several cameras
(seconds), so the last :data:`CACHE_SIZE` are kept in memory per process, keyed by the file
and the camera poses used; segment measurements (``web.workers``) use the same skeleton.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from sqlmodel import Session

from ergonomics.angles.body import WORLD_UP
from tracking.body import BONES, TrackingState
from tracking.conventions import NS_PER_S
from tracking.errors import ErgotrackError
from tracking.recording import read_recording
from tracking.registration.floor import cam_to_floor
from web.analysis.engine import Skeleton, worker_skeleton
from web.errors import Conflict, Invalid
from web.rig import service as rig_service
from web.sessions.models import RecordingSession
from web.sessions.service import stored_path
from web.settings import Settings

#: Most frames one ``/frames`` answer carries (about 1 MB of JSON).
MAX_FRAMES = 5000
#: Skeletons kept in memory (per app process).
CACHE_SIZE = 4


@dataclass(frozen=True, eq=False)
class Playback:
    """The session's skeleton ready to play back.

    ``positions``: ``(T, 25, 3)`` float32 metres, ``y`` up, floor at 0 (world when fused);
    ``t_s``: ``(T,)`` seconds from the first frame; ``recording_offset_s``: when that first
    frame is, in seconds from the recording's start (the tracking plot's time axis).
    """

    skeleton: Skeleton
    positions: npt.NDArray[np.float32]
    t_s: npt.NDArray[np.float64]
    frame: str
    recording_offset_s: float


_cache: OrderedDict[tuple[str, str], Playback] = OrderedDict()
_lock = threading.Lock()


def playback_of(session: Session, settings: Settings, row: RecordingSession) -> Playback:
    """The skeleton of ``row`` (cached; 409 when the recording holds none to play back)."""
    sensor_ids = [s["sensor_id"] for s in row.summary.get("sensors", [])]
    poses, label = rig_service.poses_for(session, sensor_ids)
    key = (row.file_sha256, label)
    with _lock:
        if key in _cache:
            _cache.move_to_end(key)
            return _cache[key]
    recording = read_recording(stored_path(settings, row))
    try:
        skeleton = worker_skeleton(recording, poses, label)
    except ErgotrackError as exc:
        raise Conflict(f"session {row.id} has no skeleton to play back: {exc}") from None
    series = skeleton.series
    world = tuple(skeleton.up) == WORLD_UP and skeleton.floor_offset_m == 0.0
    cam_to_level = np.eye(4) if world else cam_to_floor(skeleton.up, skeleton.floor_offset_m)
    pos = np.asarray(series.positions, dtype=np.float64)
    # float32 as stored (sub-micrometre at 5 m): a long session is held in memory
    positions = (pos @ cam_to_level[:3, :3].T + cam_to_level[:3, 3]).astype(np.float32)
    start = min(int(s.timestamp_ns.min()) for s in recording.streams.values() if s.n_frames)
    t0 = int(series.timestamp_ns[0])
    playback = Playback(
        skeleton=skeleton,
        positions=positions,
        t_s=(np.asarray(series.timestamp_ns) - t0) / NS_PER_S,
        frame="world" if world else "camera space levelled onto the camera's floor (y up)",
        recording_offset_s=max(0.0, (t0 - start) / NS_PER_S),
    )
    with _lock:
        _cache[key] = playback
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return playback


def frames(
    playback: Playback, *, start_s: float = 0.0, stop_s: float | None = None, step: int = 1
) -> dict[str, Any]:
    """Every ``step``-th frame with ``start_s <= t_s <= stop_s`` (the end when ``None``):
    ``{"t_s", "timestamp_ns", "index", "joints": T x 25 x ([x, y, z] | null), "states"}``
    and what they are; 422 for a window outside the recording or too many frames."""
    t = playback.t_s
    duration = float(t[-1])
    stop = duration if stop_s is None else stop_s
    if start_s > duration:
        raise _bad(
            "start_s", f"start_s ({start_s:g} s) is after the skeleton's end ({duration:.3f} s)"
        )
    if stop <= start_s:
        raise _bad("stop_s", f"stop_s ({stop:g} s) must be after start_s ({start_s:g} s)")
    index = np.flatnonzero((t >= start_s) & (t <= stop))[::step]
    if index.size > MAX_FRAMES:
        need = -(-index.size * step // MAX_FRAMES)
        raise _bad(
            "step",
            f"{index.size} frames asked for, at most {MAX_FRAMES} per request: "
            f"use step >= {need} or a shorter window",
        )
    series = playback.skeleton.series
    states = np.asarray(series.states)[index]
    pos = playback.positions[index]
    missing = (states == TrackingState.NotTracked) | ~np.isfinite(pos).all(axis=-1)
    joints: list[list[Any]] = np.round(pos.astype(np.float64), 4).tolist()
    for f, j in zip(*np.nonzero(missing), strict=True):
        joints[f][j] = None
    return {
        "skeleton": playback.skeleton.description,
        "frame": playback.frame,
        "units": {
            "positions": "m",
            "t_s": "s from the skeleton's first frame",
            "timestamp_ns": "ns",
        },
        "duration_s": duration,
        "n_frames": int(t.size),
        "recording_offset_s": playback.recording_offset_s,
        "start_s": start_s,
        "stop_s": stop,
        "step": step,
        "bones": BONES.tolist(),
        "index": index.tolist(),
        "t_s": np.round(t[index], 4).tolist(),
        "timestamp_ns": np.asarray(series.timestamp_ns)[index].tolist(),
        "states": states.tolist(),
        "joints": joints,
    }


def _bad(loc: str, msg: str) -> Invalid:
    return Invalid(msg, errors=[{"loc": loc, "msg": msg}])
