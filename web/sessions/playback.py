"""Playback of a session: the analysed skeleton's joints per frame.

The skeleton is the one the analysis used (:func:`web.analysis.engine.worker_skeleton`: fused
in the world frame, or one camera's track levelled onto its floor by
:func:`tracking.registration.floor.cam_to_floor`, so ``y`` is up and the floor is ``y = 0``
either way). Times are seconds from the skeleton's first frame, the time axis of the angle
and score plots. The analysis stores it as a recording file
(:mod:`web.analysis.skeleton_file`), read here directly; for an analysis without one (stored
before, or failed to write) or whose file is missing or damaged, the reason is logged and the
skeleton is chosen again from the session's recording (reading the whole file, perhaps fusing
several cameras: seconds). The last :data:`CACHE_SIZE` are kept in memory per process
(:class:`web.kept.Kept`), keyed by the file they come from; segment measurements
(``web.workers``) use the same skeleton.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import sqlalchemy as sa
from sqlmodel import Session, col

from ergonomics.angles.body import WORLD_UP
from tracking.body import BONES, TrackingState
from tracking.conventions import NS_PER_S
from tracking.errors import ErgotrackError
from tracking.recording import read_recording
from tracking.registration.floor import cam_to_floor
from web.analysis import skeleton_file
from web.analysis.engine import AcceptedRegistration, Skeleton, worker_skeleton
from web.analysis.models import SessionAnalysis
from web.errors import Conflict, Invalid
from web.i18n.catalog import gettext as _
from web.kept import Kept
from web.rig import service as rig_service
from web.sessions.models import RecordingSession
from web.sessions.service import stored_path
from web.settings import Settings

log = logging.getLogger(__name__)

#: Most frames one ``/frames`` answer carries (about 1 MB of JSON).
MAX_FRAMES = 5000
#: Skeletons kept in memory (per app process).
CACHE_SIZE = 4


@dataclass(frozen=True, eq=False)
class Playback:
    """The session's skeleton ready to play back.

    ``positions``: ``(T, 25, 3)`` float32 metres, ``y`` up, floor at 0 (world when fused);
    ``t_s``: ``(T,)`` seconds from the first frame; ``recording_offset_s``: when that first
    frame is, in seconds from the recording's start (the tracking plot's time axis);
    ``source``: ``"stored"`` (the analysis' skeleton file) or ``"recording"`` (chosen again).
    """

    skeleton: Skeleton
    positions: npt.NDArray[np.float32]
    t_s: npt.NDArray[np.float64]
    frame: str
    recording_offset_s: float
    source: str


#: The process's playbacks, by the file they come from.
PLAYBACKS: Kept[Playback] = Kept(CACHE_SIZE)


def playback_of(session: Session, settings: Settings, row: RecordingSession) -> Playback:
    """The skeleton of ``row`` (cached; 409 when the recording holds none to play back)."""
    if row.erased_at is not None:
        raise Conflict(
            _("session %(id)s's recording was erased: nothing to play back") % {"id": row.id}
        )
    stored = session.execute(
        sa.select(col(SessionAnalysis.skeleton_file), col(SessionAnalysis.skeleton_sha256)).where(
            col(SessionAnalysis.session_id) == row.id
        )
    ).first()
    if stored is not None and stored[0]:
        name, sha = stored
        path = settings.recordings_dir / name
        try:
            return PLAYBACKS.get(("stored", sha), lambda: _from_stored(path, sha))
        except skeleton_file.StoredSkeletonError as exc:
            why = str(exc)
    else:
        why = "its analysis stored no skeleton file" if stored else "it has no analysis"
    log.warning("session %s: playback from the recording (slow): %s", row.id, why)
    sensor_ids = [s["sensor_id"] for s in row.summary.get("sensors", [])]
    accepted = rig_service.poses_for(session, sensor_ids)
    return PLAYBACKS.get(
        ("recording", row.file_sha256, accepted.label),
        lambda: _from_recording(settings, row, accepted),
    )


def _from_stored(path: Any, sha: str) -> Playback:
    skeleton, offset_s = skeleton_file.read_skeleton(path, sha)
    return _playback(skeleton, offset_s, "stored")


def _from_recording(
    settings: Settings, row: RecordingSession, accepted: AcceptedRegistration
) -> Playback:
    recording = read_recording(stored_path(settings, row))
    try:
        skeleton = worker_skeleton(recording, accepted.poses, accepted.label, accepted.clocks)
    except ErgotrackError as exc:
        raise Conflict(
            _("session %(id)s has no skeleton to play back: %(why)s") % {"id": row.id, "why": exc}
        ) from None
    offset_s = skeleton_file.recording_offset_s(recording, skeleton.series)
    return _playback(skeleton, offset_s, "recording")


def _playback(skeleton: Skeleton, offset_s: float, source: str) -> Playback:
    series = skeleton.series
    world = tuple(skeleton.up) == WORLD_UP and skeleton.floor_offset_m == 0.0
    cam_to_level = np.eye(4) if world else cam_to_floor(skeleton.up, skeleton.floor_offset_m)
    pos = np.asarray(series.positions, dtype=np.float64)
    # float32 as stored (sub-micrometre at 5 m): a long session is held in memory
    positions = (pos @ cam_to_level[:3, :3].T + cam_to_level[:3, 3]).astype(np.float32)
    t0 = int(series.timestamp_ns[0])
    return Playback(
        skeleton=skeleton,
        positions=positions,
        t_s=(np.asarray(series.timestamp_ns) - t0) / NS_PER_S,
        frame="world" if world else "camera space levelled onto the camera's floor (y up)",
        recording_offset_s=offset_s,
        source=source,
    )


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
        "source": playback.source,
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
