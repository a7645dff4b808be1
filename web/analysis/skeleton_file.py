"""The analysed skeleton stored as a recording file, so playback needs no second fusion.

When an analysis runs it already holds the worker's skeleton (fused in the world frame, or one
camera's track); choosing it again from the session's recording reads the whole file and may
fuse several cameras (seconds). So the analysis writes it as an ``.etrec`` recording
(``tracking.recording``, the project's own format, see ``docs/recording-format.md``): one
stream :data:`STREAM` holding one body per frame (``frame_number`` = the frame's index in the
analysed series, the key frames' ``frame``), with the frame it is in (``up``,
``floor_offset_m``), its description and ``recording_offset_s`` in ``meta``. The file lies in
``<recordings dir>/analysed/session-<id>.etrec``; the analysis row names it and its SHA-256,
so a file that is missing, damaged or not the one the row was stored with is noticed
(:class:`StoredSkeletonError`) and the caller falls back to the recording.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from tracking.body import JointSeries
from tracking.conventions import NS_PER_S
from tracking.errors import ErgotrackError
from tracking.recording import (
    Recording,
    SensorInfo,
    SensorStream,
    read_recording,
    write_recording,
)
from web.analysis.engine import Skeleton

#: The one stream of a stored skeleton.
STREAM = "skeleton"
#: ``meta["kind"]`` of a stored skeleton (a recording of anything else is refused).
KIND = "ergotrack analysed skeleton"
#: Folder under the recordings directory.
FOLDER = "analysed"


class StoredSkeletonError(Exception):
    """The stored skeleton cannot be used (the message says why)."""


def relative_path(session_id: int) -> str:
    """Where session ``session_id``'s skeleton is stored, relative to the recordings folder."""
    return f"{FOLDER}/session-{session_id}.etrec"


def recording_offset_s(recording: Recording, series: JointSeries) -> float:
    """When ``series``' first frame is, in seconds from the recording's first frame."""
    start = min(
        (int(s.timestamp_ns.min()) for s in recording.streams.values() if s.n_frames),
        default=int(series.timestamp_ns[0]) if len(series) else 0,
    )
    return max(0.0, (int(series.timestamp_ns[0]) - start) / NS_PER_S) if len(series) else 0.0


def as_recording(skeleton: Skeleton, offset_s: float) -> Recording:
    """``skeleton`` as a recording of one stream, one body per frame."""
    s = skeleton.series
    t = len(s)
    info = SensorInfo(STREAM, model=KIND, fov_deg=(179.0, 179.0), range_m=(0.0, 100.0))
    stream = SensorStream(
        sensor_id=STREAM,
        frame_number=np.arange(t, dtype=np.int64),
        timestamp_ns=s.timestamp_ns,
        floor_plane=np.full((t, 4), np.nan),
        body_frame=np.arange(t, dtype=np.int64),
        tracking_id=np.zeros(t, dtype=np.uint64),
        positions=np.asarray(s.positions, dtype=np.float32),
        states=s.states,
        orientations=np.asarray(s.orientations, dtype=np.float32),
        hand_states=np.zeros((t, 2), dtype=np.uint8),
    )
    meta: dict[str, Any] = {
        "kind": KIND,
        "up": [float(v) for v in skeleton.up],
        "floor_offset_m": float(skeleton.floor_offset_m),
        "description": skeleton.description,
        "recording_offset_s": float(offset_s),
    }
    return Recording(sensors=(info,), streams={STREAM: stream}, meta=meta)


def write_temporary(folder: Path, skeleton: Skeleton, offset_s: float) -> tuple[Path, str]:
    """Write ``skeleton`` to a new temporary file in ``folder`` (made if missing): its path
    and SHA-256 (the caller moves it into place with :func:`os.replace`, or removes it)."""
    folder.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=".skeleton-", suffix=".etrec", dir=folder)
    os.close(fd)
    path = Path(name)
    try:
        write_recording(path, as_recording(skeleton, offset_s))
        return path, _sha256(path)
    except BaseException:
        path.unlink(missing_ok=True)
        raise


def read_skeleton(path: Path, sha256: str) -> tuple[Skeleton, float]:
    """The skeleton stored at ``path`` and its ``recording_offset_s``;
    :class:`StoredSkeletonError` if the file is missing, is not the one stored (``sha256``),
    is damaged or holds something else."""
    if not path.is_file():
        raise StoredSkeletonError(f"{path} is missing")
    try:
        actual = _sha256(path)
    except OSError as exc:
        raise StoredSkeletonError(f"{path} cannot be read ({exc.strerror})") from None
    if actual != sha256:
        raise StoredSkeletonError(
            f"{path} is not the file the analysis stored (SHA-256 {actual[:12]}…, "
            f"expected {sha256[:12]}…)"
        )
    try:
        recording = read_recording(path)
    except ErgotrackError as exc:
        raise StoredSkeletonError(f"{path}: {exc}") from None
    meta = recording.meta
    stream = recording.streams.get(STREAM)
    if meta.get("kind") != KIND or stream is None:
        raise StoredSkeletonError(f"{path} holds no analysed skeleton")
    if stream.n_bodies != stream.n_frames or not stream.n_frames:
        raise StoredSkeletonError(f"{path}: expected one body in each of its frames")
    try:
        up = tuple(float(v) for v in meta["up"])
        floor_offset_m = float(meta["floor_offset_m"])
        offset_s = float(meta["recording_offset_s"])
        description = str(meta["description"])
    except (KeyError, TypeError, ValueError) as exc:
        raise StoredSkeletonError(f"{path}: meta lacks or garbles {exc}") from None
    if len(up) != 3:
        raise StoredSkeletonError(f"{path}: meta 'up' is not a 3-vector")
    series = JointSeries(
        timestamp_ns=stream.timestamp_ns,
        positions=stream.positions,
        states=stream.states,
        orientations=stream.orientations,
    )
    return Skeleton(series, up, floor_offset_m, description), offset_s


def _sha256(path: Path) -> str:
    with path.open("rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()
