"""Recording from the live view: fused frames collected server-side while recording.

One recording at a time per app (:class:`LiveRecorder` in ``app.state.live``). A thread reads
every fused frame from the fusion service (``GET /frames?since=N&wait=S``) from start to stop;
task marks are timed on the fusion clock (the newest frame's timestamp). On stop the frames
become a fused recording (one ``fusion`` stream in the world frame), which is stored like an
imported file as a ``live`` session and analysed (``web.sessions.service.import_live``).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any

from tracking.body import SensorFrame
from tracking.conventions import NS_PER_S
from tracking.recording import Recording, SensorInfo, SensorStream
from web.errors import AppError, Conflict
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.i18n.notes import Note, msg, render
from web.rig.link import FusionLink

#: How long one read of the fusion service waits for new frames.
POLL_WAIT_S = 0.5
#: Most frames kept in one live recording (about 2 hours at 30 Hz).
MAX_FRAMES = 216_000


@dataclass
class OpenMark:
    name: str
    start_ns: int


@dataclass
class LiveRecording:
    """A recording in progress."""

    station_id: int
    worker_id: int
    notes: str
    user_id: int | None
    link: FusionLink
    started_at: datetime = field(default_factory=lambda: datetime.now(UTC))
    frames: list[SensorFrame] = field(default_factory=list)
    marks: list[tuple[str, int, int]] = field(default_factory=list)
    open_mark: OpenMark | None = None
    #: What keeps frames from coming, as a structured note (``web.i18n.notes``): each
    #: viewer reads it in their language (this thread has none).
    problem: Note = ""
    stop: threading.Event = field(default_factory=threading.Event)
    thread: threading.Thread | None = None
    #: Frames up to this number were fused before the start (not recorded).
    since: int = -1
    #: Frames with at least one person so far.
    with_person: int = 0
    lock: threading.Lock = field(default_factory=threading.Lock)

    def run(self) -> None:
        since = self.since
        while not self.stop.is_set():
            try:
                frames = self.link.frames_since(since, POLL_WAIT_S)
                self.problem = ""
            except AppError as exc:
                self.problem = getattr(exc, "note", None) or exc.message
                self.stop.wait(POLL_WAIT_S)
                continue
            with self.lock:
                for f in frames:
                    if f.frame_number > since and len(self.frames) < MAX_FRAMES:
                        self.frames.append(f)
                        self.with_person += bool(f.bodies)
                    since = max(since, f.frame_number)
                if len(self.frames) >= MAX_FRAMES:
                    self.problem = msg(
                        N_("frame limit (%(n)s) reached: stop to store the recording"),
                        n=str(MAX_FRAMES),
                    )

    def now_ns(self) -> int:
        """The fusion clock now: the newest frame's timestamp (wall clock before the first)."""
        with self.lock:
            return self.frames[-1].timestamp_ns if self.frames else time.time_ns()

    def start_ns(self) -> int | None:
        """The recording starts with the first fused frame that has a person."""
        with self.lock:
            return next((f.timestamp_ns for f in self.frames if f.bodies), None)

    def view(self) -> dict[str, Any]:
        with self.lock:
            n, bodies = len(self.frames), self.with_person
            span = (self.frames[-1].timestamp_ns - self.frames[0].timestamp_ns) if n else 0
        marks = [
            {
                "name": name,
                "start_s": (a - self._t0()) / NS_PER_S,
                "end_s": (b - self._t0()) / NS_PER_S,
            }
            for name, a, b in self.marks
        ]
        return {
            "state": "recording",
            "station_id": self.station_id,
            "worker_id": self.worker_id,
            "started_at": self.started_at.isoformat(),
            "frames": n,
            "frames_with_person": bodies,
            "elapsed_s": round(span / NS_PER_S, 2),
            "marks": marks,
            "open_task": self.open_mark.name if self.open_mark else None,
            "problem": render(self.problem) if self.problem else "",
        }

    def _t0(self) -> int:
        return self.start_ns() or (self.frames[0].timestamp_ns if self.frames else 0)

    def mark_start(self, name: str) -> None:
        now = self.now_ns()
        if self.open_mark is not None:
            self._close(now)
        self.open_mark = OpenMark(name, now)

    def mark_end(self) -> None:
        if self.open_mark is None:
            raise Conflict(_("no task is open: start one first"))
        self._close(self.now_ns())

    def _close(self, now: int) -> None:
        assert self.open_mark is not None
        if now > self.open_mark.start_ns:
            self.marks.append((self.open_mark.name, self.open_mark.start_ns, now))
        self.open_mark = None

    def finish(self) -> tuple[Recording | None, list[dict[str, Any]]]:
        """Stop collecting; the fused recording from the first frame with a person (``None``
        when no person was seen) and the task marks in seconds from its start."""
        self.stop.set()
        if self.thread is not None:
            self.thread.join(timeout=POLL_WAIT_S + 5)
        if self.open_mark is not None:
            self._close(self.now_ns())
        t0 = self.start_ns()
        if t0 is None:
            return None, []
        with self.lock:
            frames = [f for f in self.frames if f.timestamp_ns >= t0]
        end = frames[-1].timestamp_ns
        marks = []
        for name, a, b in self.marks:
            start_s, end_s = max(a - t0, 0) / NS_PER_S, (min(b, end) - t0) / NS_PER_S
            if end_s > start_s:
                marks.append({"name": name, "start_s": round(start_s, 3), "end_s": round(end_s, 3)})
        info = SensorInfo(
            "fusion", model="ergotrack fusion service", fov_deg=(179.0, 179.0), range_m=(0.0, 100.0)
        )
        meta = {
            "source": "fusion",
            "recorded_by": "ergotrack web live view",
            "fusion_url": self.link.url,
            "started_at": self.started_at.isoformat(),
        }
        recording = Recording(
            sensors=(info,),
            streams={"fusion": SensorStream.from_frames("fusion", frames)},
            meta=meta,
        )
        return recording, marks


class LiveRecorder:
    """The app's one live recording (or none)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self.current: LiveRecording | None = None

    def start(self, rec: LiveRecording) -> LiveRecording:
        with self._lock:
            if self.current is not None:
                raise Conflict(
                    _("a recording is already running (since %(time)s UTC): stop it first")
                    % {"time": f"{self.current.started_at:%H:%M:%S}"}
                )
            self.current = rec
        rec.thread = threading.Thread(target=rec.run, name="live-recording", daemon=True)
        rec.thread.start()
        return rec

    def running(self) -> LiveRecording:
        rec = self.current
        if rec is None:
            raise Conflict(_("no recording is running: start one first"))
        return rec

    def take(self) -> LiveRecording:
        """The running recording, no longer current (stopping it is the caller's)."""
        with self._lock:
            rec = self.running()
            self.current = None
        return rec

    def close(self) -> None:
        rec = self.current
        if rec is not None:
            rec.stop.set()
