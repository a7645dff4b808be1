"""The fusion service: polls the sensor services, registers them, fuses, and serves the fused
skeletons exactly like one more sensor service (the paper's section 4.2 and conclusion).

:func:`create_fusion_app` builds the sensor service app (:mod:`~tracking.services.sensor_app`)
over a :class:`FusionSource`, so every client of a sensor service reads the fusion service
the same way, and adds:

=======================================  ================================================
``GET /fusion/status``                   every node (online, offset, rejected answers),
                                         fusion issues, registration state
``GET /fusion/trace``                    when each of the last fused frames was due,
                                         fused and published (where latency goes)
``POST /registration/start?seconds=S``   capture S seconds of one person walking
``GET /registration``                    live progress: samples per sensor and pair, hints,
                                         then the result with its quality
``POST /registration/accept``            use the result for fusion and store it (optionally
                                         anchored in the station's frame)
=======================================  ================================================

Hints and a failure come in English and by code, for a client to say in its user's language
(``progress.hint_codes``: ``no_common_view``, ``several_people``, ``cut_short``, each with its
sensors and figures; ``failure_code`` and ``failure_params``, from
:class:`~tracking.registration.errors.RegistrationError`); refusals carry a ``code`` too
(:mod:`~tracking.services.refusals`).

Control routes need the bearer token as the sensor service's do; a closed service
(``open_read`` off) needs it for every route, status and registration progress included.
It reads the sensors with ``FusionSettings.sensor_token`` (closed sensors need it).
In-process consumers (exporters, the web app) call :meth:`FusionSource.subscribe` and get
every fused frame without another HTTP hop.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Executor, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import httpx
import numpy as np
from fastapi import FastAPI, Query
from pydantic import BaseModel, Field

from tracking.body import Joint, SensorFrame, TrackingState
from tracking.conventions import NS_PER_S
from tracking.errors import ErgotrackError, ValidationError
from tracking.export.options import ExportOptions, open_exporters
from tracking.fusion.engine import FusedFrame, FusionConfig, FusionEngine
from tracking.recording import Recording, SensorInfo, SensorStream
from tracking.registration.extrinsics import Extrinsics, save_extrinsics
from tracking.registration.monitor import MovedCameraMonitor
from tracking.registration.pairing import ClockMode
from tracking.registration.pipeline import RegistrationConfig, register
from tracking.services.json_repr import FrameArrays
from tracking.services.keys import auth_header
from tracking.services.pacing import FusionPacer
from tracking.services.poller import SensorPoller
from tracking.services.refusals import Refusal
from tracking.services.sched_stat import ThreadSchedStat
from tracking.services.sensor_app import (
    ServiceSettings,
    create_sensor_app,
    guards,
    lag_percentiles,
)

FUSION_INFO = SensorInfo(
    "fusion", model="ergotrack fusion service", fov_deg=(179.0, 179.0), range_m=(0.0, 100.0)
)
#: Neck samples a pair needs in common before it counts as covered (about 3 s of walking).
PAIR_SAMPLES_NEEDED = 90
#: The interpreter's switch interval while the service fuses in its own thread (s).
FUSE_SWITCH_S = 0.001
#: Fused frames kept in :meth:`FusionSource.trace` (20 s at 30 Hz).
TRACE_FRAMES = 600
#: Where the fusion step may run (:attr:`FusionSettings.fusion_step`).
FUSION_STEPS = ("thread", "loop")
#: How long after its window a registration capture waits for sensors still delivering it
#: (s): a bound for a hung sensor, not a guess at the delay of a loaded machine.
CAPTURE_PATIENCE_S = 120.0


@dataclass(frozen=True)
class FusionSettings:
    """``extrinsics_path``: where an accepted registration is stored (and loaded from at
    start when it exists); ``rate_hz``: fused frames per second; ``export``: exporters fed
    with every fused frame."""

    extrinsics_path: Path | None = None
    rate_hz: float = 30.0
    fusion: FusionConfig = field(default_factory=FusionConfig)
    #: DTrack / VRPN streams the service runs itself (``None``: none).
    export: ExportOptions | None = None
    #: The moved-camera monitor's window, and each camera's neck disagreement right after
    #: registration (``None``: learned from the first window).
    monitor_window_s: float = 60.0
    monitor_baseline_mm: float | None = None
    #: The bearer token sent to the sensor services (closed sensors need it).
    sensor_token: str | None = None
    #: Where the fusion step runs: ``"loop"``, on the event loop (the default: the frame
    #: that makes an instant due is the last one that instant needs, so nothing the step
    #: holds up is on that frame's path), or ``"thread"``, a thread of its own (the loop
    #: keeps receiving meanwhile, but the two share the GIL: every frame arriving during a
    #: step takes it from the step for a switch interval, and the step's wall time, which
    #: is on the fused frame's path, grows by as much).
    fusion_step: str = "loop"

    def __post_init__(self) -> None:
        if self.fusion_step not in FUSION_STEPS:
            raise ValidationError(
                f"fusion_step must be one of {FUSION_STEPS}, got {self.fusion_step!r}"
            )


class _Capture:
    """Frames gathered for registration: per sensor, on the sensor's own clock, with the
    offset to the reference clock the poller estimated for each.

    The capture covers ``seconds`` of the reference clock from its start, by when each frame
    was captured (not when it arrived): on a loaded machine frames arrive late, and a capture
    cut by arrival would miss the walk's end. It is complete once every sensor that is online,
    or delivered part of the window, has delivered a frame captured after the window (a sensor
    that is offline throughout is not waited for; one that dropped out during the walk, as
    polls time out on a loaded machine, usually comes back with the rest), or
    :data:`CAPTURE_PATIENCE_S` after the window ended, should a sensor hang.

    The poller refines its offset estimates as it goes (more so on a loaded machine), so
    mapping every frame with the estimate of its moment would make a sensor's capture jump
    back and forth in time; the capture maps all of a sensor's frames with one offset, the
    median of its estimates, and keeps a frame delivered again (a reconnect) only once."""

    def __init__(self, sensor_ids: list[str], seconds: float, start_ns: int) -> None:
        self.frames: dict[str, list[SensorFrame]] = {s: [] for s in sensor_ids}
        self._offsets_ns: dict[str, list[int]] = {s: [] for s in sensor_ids}
        #: The reference time of each sensor's latest frame, in the window or not (ns).
        self._latest_ns: dict[str, int] = {}
        self.seconds = seconds
        self.start_ns = start_ns
        self.end_ns = start_ns + int(seconds * NS_PER_S)
        self.started = time.monotonic()
        self.result: dict[str, Any] | None = None
        self.extrinsics: Extrinsics | None = None
        self.failure: str | None = None
        #: The failure's case for machines and its figures (``RegistrationError.code``).
        self.failure_code: str | None = None
        self.failure_params: dict[str, Any] = {}
        self.running = False
        #: Set once the window's frames are in (see :meth:`complete`).
        self.done = False
        #: Sensors that were online at the end but delivered nothing after the window.
        self.cut_short: list[str] = []

    def complete(self, online: set[str]) -> bool:
        """Whether every sensor in ``online``, and every one with frames in the window, has
        delivered the window, or patience ran out (then the sensors still behind are in
        :attr:`cut_short`)."""
        waited = online | {s for s, frames in self.frames.items() if frames}
        behind = [s for s in waited if self._latest_ns.get(s, -1) < self.end_ns]
        if behind and time.monotonic() - self.started < self.seconds + CAPTURE_PATIENCE_S:
            return False
        self.cut_short = sorted(behind)
        return True

    def add(self, sensor_id: str, frame: SensorFrame, t_ref: int) -> None:
        """One frame of ``sensor_id`` (its own clock) that the poller put at ``t_ref`` (ns)
        on the reference clock; one captured outside the window, or with a frame number not
        above the last one kept, is dropped."""
        self._latest_ns[sensor_id] = max(t_ref, self._latest_ns.get(sensor_id, t_ref))
        if not self.start_ns <= t_ref <= self.end_ns:
            return
        frames = self.frames.setdefault(sensor_id, [])
        if frames and frame.frame_number <= frames[-1].frame_number:
            return
        frames.append(frame)
        self._offsets_ns.setdefault(sensor_id, []).append(frame.timestamp_ns - t_ref)

    def on_reference(self, sensor_id: str) -> list[SensorFrame]:
        """``sensor_id``'s frames on the reference clock, all shifted by one offset."""
        frames = self.frames.get(sensor_id, [])
        if not frames:
            return []
        offset = int(np.median(np.asarray(self._offsets_ns[sensor_id], dtype=np.float64)))
        return [
            SensorFrame(sensor_id, f.frame_number, f.timestamp_ns - offset, f.bodies, f.floor_plane)
            for f in frames
        ]

    def progress(self) -> dict[str, Any]:
        """Samples per sensor (frames with exactly one body whose neck is Tracked) and per
        pair (such samples within 50 ms of each other), with hints on what is missing."""
        times = {
            sid: np.array(
                [
                    f.timestamp_ns
                    for f in frames
                    if len(f.bodies) == 1
                    and f.bodies[0].states[Joint.Neck] == TrackingState.Tracked
                ],
                dtype=np.int64,
            )
            for sid, frames in ((sid, self.on_reference(sid)) for sid in self.frames)
        }
        crowded = {sid: sum(len(f.bodies) > 1 for f in fr) for sid, fr in self.frames.items()}
        ids = list(times)
        counted: list[tuple[str, str, int]] = []
        for i, a in enumerate(ids):
            for b in ids[i + 1 :]:
                ta, tb = times[a], times[b]
                common = 0
                if ta.size and tb.size:
                    k = np.clip(np.searchsorted(tb, ta), 1, max(tb.size - 1, 1))
                    near = np.minimum(
                        np.abs(tb[k - 1] - ta), np.abs(tb[np.minimum(k, tb.size - 1)] - ta)
                    )
                    common = int(np.sum(near < 50_000_000))
                counted.append((a, b, common))
        # Each hint in English and by its code (``hint_codes``, with its sensors and
        # figures), so that a client says it in its user's language.
        coded: list[tuple[str, dict[str, Any]]] = [
            (
                f"{a} and {b} have no common view yet: walk where both see you",
                {"code": "no_common_view", "sensors": [a, b]},
            )
            for a, b, n in counted
            if n == 0
        ]
        coded += [
            (
                f"{sid} sees {n} frames with several people: only one person may walk",
                {"code": "several_people", "sensor": sid, "frames": n},
            )
            for sid, n in crowded.items()
            if n > 10
        ]
        covered = [c for c in counted if c[2] >= PAIR_SAMPLES_NEEDED]
        if self.cut_short:
            coded.append(
                (
                    "no frames after the capture's end from "
                    + ", ".join(self.cut_short)
                    + f" within {CAPTURE_PATIENCE_S:.0f} s: registered without their last part",
                    {
                        "code": "cut_short",
                        "sensors": list(self.cut_short),
                        "patience_s": CAPTURE_PATIENCE_S,
                    },
                )
            )
        hints = [text for text, _code in coded]
        return {
            "elapsed_s": round(min(time.monotonic() - self.started, self.seconds), 2),
            "seconds": self.seconds,
            "samples": {sid: int(t.size) for sid, t in times.items()},
            "pairs": [{"sensors": [a, b], "samples": n} for a, b, n in counted],
            "pairs_covered": len(covered),
            "hints": hints,
            "hint_codes": [code for _text, code in coded],
        }

    def recording(self) -> Recording:
        sensors = tuple(SensorInfo(sid) for sid in self.frames)
        streams = {
            sid: SensorStream.from_frames(sid, self.on_reference(sid)) for sid in self.frames
        }
        return Recording(sensors=sensors, streams=streams, meta={"source": "fusion service"})


def _spent(before: tuple[int, int] | None, after: tuple[int, int] | None) -> tuple[int, int]:
    """ns on a CPU and waiting for one between two :meth:`ThreadSchedStat.read` (-1, -1:
    not known)."""
    if before is None or after is None:
        return -1, -1
    return after[0] - before[0], after[1] - before[1]


class FusionSource:
    """The fused skeletons as a frame source (see :mod:`~tracking.services.sources`)."""

    info = FUSION_INFO

    def __init__(
        self,
        sensor_urls: list[str],
        settings: FusionSettings,
        *,
        client_factory: Callable[[], httpx.AsyncClient] = httpx.AsyncClient,
    ) -> None:
        self.settings = settings
        self.sensor_urls = sensor_urls
        self._client_factory = client_factory
        self.poller: SensorPoller | None = None
        self.engine: FusionEngine | None = None
        self.extrinsics: Extrinsics | None = None
        self.capture: _Capture | None = None
        self.fused_frames = 0
        self.frames_in = 0
        self.monitor: MovedCameraMonitor | None = None
        self.moved: list[str] = []
        self._subscribers: list[asyncio.Queue[SensorFrame]] = []
        self._arrived = asyncio.Event()
        self.pacer: FusionPacer | None = None
        #: (instant to fusing, fusing to readable) ns of the last fused frames.
        self._timing: deque[tuple[int, int]] = deque(maxlen=300)
        #: Capture (on the reference clock) to arrival here, ns, of the last sensor frames.
        self._received_lag: deque[int] = deque(maxlen=600)
        #: Per fused frame (:meth:`trace`): instant, what made it due, fusing, published, and
        #: the step's time on a CPU and waiting for one (ns; -1: not known).
        self._trace: deque[tuple[int, int, int, int, int, int]] = deque(maxlen=TRACE_FRAMES)
        #: The scheduler figures of the thread that runs the fusion step (opened there).
        self._sched = threading.local()
        self._sched_opened: list[ThreadSchedStat] = []
        self._last_arrival_ns = 0
        #: While the engine fuses in its thread (``_fusing``), frames arriving wait here: the
        #: engine is only ever touched by one thread at a time.
        self._fusing = False
        self._deferred: list[tuple[Any, ...]] = []
        path = settings.extrinsics_path
        if path is not None and path.exists():
            from tracking.registration.extrinsics import load_extrinsics

            self.use(load_extrinsics(path))

    def clock(self) -> int:
        return time.time_ns()

    def use(self, extrinsics: Extrinsics) -> None:
        """Fuse with these extrinsics from now on (and watch that they keep holding)."""
        self.extrinsics = extrinsics
        # Every sensor's view is kept so the monitor can compare the cameras' necks.
        config = dataclasses.replace(self.settings.fusion, keep_views=True)
        # Frames arrive on the service's NTP time: of the registration's clocks only residuals on
        # a shared time base apply (offsets of a recording's raw sensor clocks do not).
        clocks = {
            sid: c.model()
            for sid, s in extrinsics.sensors.items()
            if (c := s.clock) is not None and c.base == "shared"
        }
        self.engine = FusionEngine(extrinsics.cam_to_world(), clocks, config=config)
        self.pacer = FusionPacer(int(NS_PER_S / self.settings.rate_hz), config.align.delay_ns)
        ids = tuple(extrinsics.sensors)
        baseline = self.settings.monitor_baseline_mm
        self.monitor = (
            MovedCameraMonitor(
                ids,
                window_s=self.settings.monitor_window_s,
                baseline_mm=None if baseline is None else dict.fromkeys(ids, baseline),
            )
            if len(ids) >= 2
            else None
        )
        self.moved = []

    def _watch(self, fused: FusedFrame) -> None:
        """Feed the moved-camera monitor with the first person's neck as each camera sees it."""
        if self.monitor is None or not fused.persons:
            return
        person = fused.persons[0]
        if person.views is None or person.weights is None:
            return
        necks = {
            sid: person.views[k, Joint.Neck]
            for k, sid in enumerate(fused.sensor_ids)
            if person.weights[k, Joint.Neck] > 0
        }
        for alert in self.monitor.feed(fused.timestamp_ns, necks):
            self.moved.append(alert.message)
            del self.moved[:-20]

    def subscribe(self, maxsize: int = 60) -> asyncio.Queue[SensorFrame]:
        """A queue receiving every fused frame (the oldest is dropped when it is full)."""
        queue: asyncio.Queue[SensorFrame] = asyncio.Queue(maxsize)
        self._subscribers.append(queue)
        return queue

    def _on_frame(self, sensor_id: str, frame: FrameArrays, t_ref: int) -> None:
        self.frames_in += 1
        arrived = self._last_arrival_ns = time.time_ns()
        self._received_lag.append(arrived - t_ref)
        if self.capture is not None and not self.capture.done:
            sf = frame.to_sensor_frame()
            own = SensorFrame(
                sensor_id, frame.frame_number, sf.timestamp_ns, sf.bodies, sf.floor_plane
            )
            self.capture.add(sensor_id, own, t_ref)
        engine, pacer = self.engine, self.pacer
        if engine is not None and pacer is not None:
            # Arrays straight into the engine: no Body per body on the way.
            pushed = (
                sensor_id,
                frame.frame_number,
                t_ref,
                frame.tracking_id,
                frame.positions,
                frame.states,
                frame.orientations,
                frame.confidence,
            )
            if self._fusing:
                # The engine is fusing in its thread: it takes the frame once it is done.
                self._deferred.append(pushed)
            else:
                engine.push_arrays(*pushed)
            if sensor_id in engine.sensor_ids:
                pacer.observe(sensor_id, t_ref - engine.config.align.latency_ns, arrived)
            self._arrived.set()

    async def run(self, push: Callable[[SensorFrame], object]) -> None:
        exporters = [] if self.settings.export is None else open_exporters(self.settings.export)

        def publish(frame: SensorFrame) -> None:
            push(frame)
            for exporter in exporters:
                exporter.publish(frame)

        # On the loop (the default) the step runs where it is submitted. In a thread of its
        # own the event loop keeps receiving, pacing and serving meanwhile; the engine is
        # Python over small arrays and holds the GIL most of the time, so the interpreter's
        # switch interval (5 ms by default) bounds how long the loop waits for it: 1 ms keeps
        # that wait well under a frame's transport.
        switch = sys.getswitchinterval()
        fuser: ThreadPoolExecutor | None = None
        if self.settings.fusion_step == "thread":
            sys.setswitchinterval(min(switch, FUSE_SWITCH_S))
            fuser = ThreadPoolExecutor(max_workers=1, thread_name_prefix="fusion-step")
        async with self._client_factory() as client:
            client.headers.update(auth_header(self.settings.sensor_token))
            self.poller = SensorPoller(self.sensor_urls, self._on_frame, client=client)
            poll = asyncio.create_task(self.poller.run())
            try:
                await self._fuse_loop(publish, fuser)
            finally:
                poll.cancel()
                with contextlib.suppress(asyncio.CancelledError):
                    await poll
                for exporter in exporters:
                    exporter.close()
                if fuser is not None:
                    fuser.shutdown(wait=False, cancel_futures=True)
                sys.setswitchinterval(switch)
                for stat in self._sched_opened:
                    stat.close()

    def _thread_stat(self) -> ThreadSchedStat:
        """The scheduler figures of the calling thread (opened on its first call there)."""
        stat = getattr(self._sched, "stat", None)
        if stat is None or stat.closed:
            stat = self._sched.stat = ThreadSchedStat()
            self._sched_opened.append(stat)
        return stat

    def _fuse_step(self, engine: FusionEngine, t: int) -> SensorFrame:
        """Fuse instant ``t`` (on the loop, or in the fusion thread while the loop defers new
        frames)."""
        fused = engine.fuse(t)
        self._watch(fused)
        return fused.to_sensor_frame()

    def _fuse_step_counted(self, engine: FusionEngine, t: int) -> tuple[SensorFrame, int, int]:
        """:meth:`_fuse_step` with the ns its thread ran on a CPU and waited for one
        meanwhile (-1: not known)."""
        stat = self._thread_stat()
        before = stat.read()
        frame = self._fuse_step(engine, t)
        return (frame, *_spent(before, stat.read()))

    def _take_deferred(self) -> None:
        """Push the frames that arrived during a fusion step into the engine (on the loop)."""
        self._fusing = False
        deferred, self._deferred = self._deferred, []
        engine = self.engine
        if engine is not None:
            for pushed in deferred:
                engine.push_arrays(*pushed)

    async def _fuse_in_thread(
        self, fuser: Executor, engine: FusionEngine, t: int
    ) -> tuple[SensorFrame, int, int]:
        """:meth:`_fuse_step` in the fusion thread; frames arriving meanwhile are deferred."""
        self._fusing = True
        step = asyncio.get_running_loop().run_in_executor(fuser, self._fuse_step_counted, engine, t)
        try:
            out = await asyncio.shield(step)
        except asyncio.CancelledError:
            # Stopping: the step may still be running; the engine stays its until done.
            step.add_done_callback(lambda _: self._take_deferred())
            raise
        except BaseException:
            self._take_deferred()
            raise
        self._take_deferred()
        return out

    async def _fuse_loop(
        self, push: Callable[[SensorFrame], object], fuser: Executor | None
    ) -> None:
        # Each instant is fused the moment it is due (:mod:`~tracking.services.pacing`): when
        # the last live sensor's frame after it arrives, or when the delay has passed. A fixed
        # timer would add up to a period of latency on top of the delay.
        timer_ns = 0  # the wake-up the loop last slept until (a deadline), ns
        while True:
            self._arrived.clear()
            engine, pacer = self.engine, self.pacer
            t, wake = (None, None) if pacer is None else pacer.due(time.time_ns())
            if t is None or engine is None or pacer is None:
                timeout = None if wake is None else max(0.0, (wake - time.time_ns()) / NS_PER_S)
                try:
                    async with asyncio.timeout(timeout):
                        await self._arrived.wait()
                except TimeoutError:
                    # The deadline, or when the timer fired if that was earlier (the event
                    # loop's monotonic clock and this wall clock may drift apart).
                    timer_ns = min(wake or 0, time.time_ns())
                continue
            start = time.time_ns()
            # On the loop the step's scheduler figures cover it from start to published
            # (read within those two stamps, so that they never count more than the step).
            counted = self._thread_stat().read() if fuser is None else None
            # What made the instant due: the last frame's arrival, or the timer it slept on.
            trigger = max(self._last_arrival_ns, timer_ns)
            pacer.fused(t)
            if fuser is None:
                # On the loop: fused and published in one go. Awaiting even a finished step
                # would hand the loop every callback and arrival queued meanwhile before the
                # frame is published, on this frame's path.
                frame = self._fuse_step(engine, t)
            else:
                frame, ran, waited = await self._fuse_in_thread(fuser, engine, t)
            self.fused_frames += 1
            push(frame)
            for q in self._subscribers:
                if q.full():
                    q.get_nowait()
                q.put_nowait(frame)
            if fuser is None:
                ran, waited = _spent(counted, self._thread_stat().read())
            published = time.time_ns()
            self._timing.append((start - t, published - start))
            self._trace.append((t, trigger, start, published, ran, waited))
            # Let the frames, the readers and the status in before the next instant: behind
            # (a busy machine), instants are due back to back and would starve them.
            await asyncio.sleep(0)

    async def register(self, seconds: float) -> None:
        """Capture ``seconds`` of walking from now (every sensor's frames of that time, however
        late they arrive), then register (in a worker thread)."""
        cap = _Capture([n.sensor_id or n.url for n in self._nodes()], seconds, self.clock())
        self.capture = cap
        cap.running = True
        try:
            await asyncio.sleep(seconds)
            while not cap.complete({n.sensor_id or n.url for n in self._nodes() if n.online}):
                await asyncio.sleep(0.1)
            cap.done = True
            rec = cap.recording()
            result = await asyncio.to_thread(
                register, rec, RegistrationConfig(clock=ClockMode.shared)
            )
            cap.extrinsics = result.extrinsics
            cap.result = result.extrinsics.to_dict()
        except ErgotrackError as exc:
            cap.failure = str(exc)
            cap.failure_code = getattr(exc, "code", None) or "registration_failed"
            cap.failure_params = dict(getattr(exc, "params", None) or {})
        finally:
            cap.done = True
            cap.running = False

    def _nodes(self) -> list[Any]:
        return [] if self.poller is None else list(self.poller.nodes.values())

    def status(self) -> dict[str, Any]:
        engine = self.engine
        return {
            "registered": self.extrinsics is not None,
            "clocks": {} if self.extrinsics is None else self.extrinsics.clock_bases(),
            "sensors": [n.to_dict() for n in self._nodes()],
            "frames_in": self.frames_in,
            "fused_frames": self.fused_frames,
            "camera_moved": list(self.moved),
            "issues": [] if engine is None else engine.issues.to_list(),
            "timing": self.timing(),
        }

    def trace(self) -> dict[str, Any]:
        """The last :data:`TRACE_FRAMES` fused frames, one row each (ns, this service's
        clock): the instant ``t``; ``due``, what made it due (the arrival of the last frame
        taken before fusing, or the deadline timer the service slept on, the later of the
        two); ``start``, fusing began (``start - due``: this event loop busy elsewhere);
        ``published``, the frame was readable; ``ran`` and ``waited``, how long the fusing
        thread was on a CPU and runnable but waiting for one during the step (the kernel's
        accounting, :mod:`~tracking.services.sched_stat`; -1 where it is not available): a
        step's wall time beyond the two is time it blocked. A reader's own stamp of when it
        read frame ``t`` completes the path (``ergotrack bench services`` does: ``split_*``)."""
        return {
            "fields": ["t", "due", "start", "published", "ran", "waited"],
            "frames": list(self._trace),
        }

    def timing(self) -> dict[str, Any]:
        """Where the latency of the last 300 fused frames went (ms, median and 99th
        percentile): ``due``, from the instant a frame represents to its fusing starting (the
        wait for the sensors' frames after it, their transport, and any queueing in this
        process); ``service``, fusing and publishing it (this process's own cost per frame).
        ``when_ready`` / ``when_missing`` / ``at_deadline``: frames fused once every live
        sensor had a frame after the instant, once every one had it or was overdue with it
        (a dropped frame, :meth:`~tracking.services.pacing.FusionPacer.grace_ns`), or when
        the delay ran out; ``skipped``: instants never
        fused because the service had fallen more than three periods behind; ``received``,
        from a sensor frame's capture (on the reference clock) to its arrival here (the last
        600 frames)."""
        pacer = self.pacer
        out: dict[str, Any] = {
            "when_ready": 0 if pacer is None else pacer.when_ready,
            "when_missing": 0 if pacer is None else pacer.when_missing,
            "at_deadline": 0 if pacer is None else pacer.at_deadline,
            "skipped": 0 if pacer is None else pacer.skipped,
        }
        out["received_ms"] = lag_percentiles(self._received_lag)
        if self._timing:
            a = np.array(self._timing, dtype=np.float64) / 1e6
            for k, name in enumerate(("due", "service")):
                p50, p99 = np.percentile(a[:, k], [50, 99])
                out[f"{name}_ms_p50"], out[f"{name}_ms_p99"] = round(p50, 3), round(p99, 3)
        return out


class Anchor(BaseModel):
    """Optional body of ``/registration/accept``: express the registration in the station's
    frame (``station_from_world`` 4x4, rigid) and say what that frame is."""

    station_from_world: list[list[float]] = Field(min_length=4, max_length=4)
    note: str = Field(min_length=1, max_length=300)


def create_fusion_app(
    sensor_urls: list[str],
    settings: FusionSettings | None = None,
    service: ServiceSettings | None = None,
) -> FastAPI:
    """The fusion service's app: a sensor service over :class:`FusionSource`, plus status and
    the registration workflow."""
    settings = settings or FusionSettings()
    service = service or ServiceSettings()
    source = FusionSource(sensor_urls, settings)
    app = create_sensor_app(source, service)
    app.title = "ergotrack fusion service"
    app.state.fusion = source

    guard = guards(service)
    # A closed service guards its status and the registration's progress like its frames.
    read, control = guard.read, guard.control
    tasks: set[asyncio.Task[None]] = set()

    @app.get("/fusion/status", dependencies=read)
    async def status() -> dict[str, Any]:
        return source.status()

    @app.get("/fusion/trace", dependencies=read)
    async def trace() -> dict[str, Any]:
        return source.trace()

    @app.post("/registration/start", dependencies=control)
    async def start_registration(
        seconds: Annotated[float, Query(gt=1, le=120)] = 10.0,
    ) -> dict[str, Any]:
        if source.capture is not None and source.capture.running:
            raise Refusal(409, "capture_running", "a registration capture is already running")
        if not any(n.online for n in source._nodes()):
            raise Refusal(
                409, "no_sensor_online", "no sensor service is online: nothing to register"
            )
        task = asyncio.get_running_loop().create_task(source.register(seconds))
        tasks.add(task)
        task.add_done_callback(tasks.discard)
        await asyncio.sleep(0)
        return {"started": True, "seconds": seconds}

    @app.get("/registration", dependencies=read)
    def registration() -> dict[str, Any]:
        cap = source.capture
        if cap is None:
            return {"state": "idle", "registered": source.extrinsics is not None}
        state = "capturing" if not cap.done else ("registering" if cap.running else "done")
        if cap.failure:
            state = "failed"
        return {
            "state": state,
            "progress": cap.progress(),
            "failure": cap.failure,
            "failure_code": cap.failure_code,
            "failure_params": cap.failure_params,
            "result": cap.result,
        }

    @app.post("/registration/accept", dependencies=control)
    def accept(anchor: Anchor | None = None) -> dict[str, Any]:
        cap = source.capture
        if cap is None or cap.extrinsics is None:
            raise Refusal(409, "no_result", "no registration result to accept")
        extrinsics = cap.extrinsics
        if anchor is not None:
            try:
                extrinsics = extrinsics.anchored(anchor.station_from_world, note=anchor.note)
            except ErgotrackError as exc:
                raise Refusal(422, "bad_anchor", f"anchor: {exc}", {"reason": str(exc)}) from None
        source.use(extrinsics)
        stored = None
        if settings.extrinsics_path is not None:
            save_extrinsics(settings.extrinsics_path, extrinsics)
            stored = str(settings.extrinsics_path)
        return {"accepted": True, "stored": stored, "extrinsics": extrinsics.to_dict()}

    return app


def wait_until(predicate: Callable[[], bool], timeout_s: float, step_s: float = 0.05) -> bool:
    """Poll ``predicate`` until it holds or ``timeout_s`` passes (for scripts and tests)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(step_s)
    return predicate()
