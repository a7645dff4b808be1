"""``ergotrack bench services``: N simulated sensor services and one fusion service as
separate processes on loopback, measured from outside like a user's client.

Figures: ``latency_ms_p50`` / ``latency_ms_p99`` from the instant a fused frame
represents (the sensors' capture timestamps on the reference clock) to that frame being
readable at the fusion service; ``frames_lost_share`` (sensor frames served but never fused
in, counted by frame number: the frames each sensor served up to the last one the fusion
service had taken, against those it took); ``cpu_share_fusion`` and
``cpu_share_per_sensor`` (of one core, from ``/proc/<pid>/stat``); ``json_us_per_frame``
and ``turtle_us_per_frame`` (serialising one fused frame); ``fault_recovery_s`` (one sensor
killed halfway, restarted a second later: from the moment its service answers again until
the fusion service takes its frames again); ``fused_hz``, fused frames per second the
service produced (does it keep up with 30 Hz).
The baseline, measured in the same run with the same client: ``sensor_latency_ms_*``,
capture to readable at one sensor service directly, i.e. what the fusion hop adds on top.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import httpx
import numpy as np

from tracking.conventions import KINECT2_PERIOD_NS
from tracking.errors import ErgotrackError, ValidationError
from tracking.fusion.engine import FusionConfig
from tracking.recording import Recording, write_recording
from tracking.registration.extrinsics import Extrinsics, SensorExtrinsics, save_extrinsics
from tracking.services.json_repr import frame_from_json, frame_to_json
from tracking.services.pacing import FusionPacer
from tracking.services.sched_stat import ThreadSchedStat, machine_cpu, process_sched
from tracking.services.turtle_repr import frame_graph
from tracking.startup import freeze_startup_objects
from tracking.sync import ntp_sample

_CLK_TCK = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


@dataclass
class ServicesResult:
    sensors: int
    seconds: float
    #: Where the fusion service ran its fusion step: ``thread`` or ``loop``.
    fusion_step: str
    latency_ms_p50: float
    latency_ms_p99: float
    sensor_latency_ms_p50: float
    sensor_latency_ms_p99: float
    frames_lost_share: float
    cpu_share_fusion: float
    cpu_share_per_sensor: float
    json_us_per_frame: float
    turtle_us_per_frame: float
    fault_recovery_s: float | None
    fused_frames_read: int
    fused_hz: float
    #: Answers the fusion service rejected and times a sensor went offline, in the measured
    #: windows (the killed sensor's own outage excluded).
    rejected_answers: int
    went_offline: int
    #: The fusion service's own account of the first window's last 300 fused frames (ms):
    #: ``due``, instant to fusing (waiting for every camera's frame after the instant, their
    #: transport, queueing), ``service``, fusing and publishing one frame; and the share of
    #: frames fused at the delay's deadline rather than with every camera's frame.
    due_ms_p50: float
    due_ms_p99: float
    service_ms_p50: float
    service_ms_p99: float
    at_deadline_share: float
    #: Instants never fused in the first window: the service was over three periods behind.
    skipped_instants: int
    #: The pacing alone, without any queueing: the rig's capture instants replayed through
    #: :class:`~tracking.services.pacing.FusionPacer` with a fixed 1.5 ms transport, the wait
    #: from an instant to its being due (ms), and the share fused at the deadline (a dropped
    #: frame is not waited for: its sensor's next frame is overdue well before the deadline).
    paced_due_ms_p50: float
    paced_due_ms_p99: float
    paced_at_deadline_share: float
    #: Per hop, at the end of the first window (ms, median and 99th percentile of the last
    #: 300 frames): capture to the frame's line handed to the sensor service's server (the
    #: sensor with the worst 99th percentile); capture to its arrival in the fusion service
    #: (capture times on the reference clock: the sensor serving, the transport and the
    #: poller's own event loop); then ``due`` (instant to fused), ``service`` (fused to
    #: readable) and ``latency`` (instant to read by this client) above.
    hop_sensor_served_ms_p50: float | None = None
    hop_sensor_served_ms_p99: float | None = None
    hop_fusion_received_ms_p50: float | None = None
    hop_fusion_received_ms_p99: float | None = None
    #: What held the event loops up over their last 30 s (``tracking.services.loop_watch``):
    #: how late a 10 ms timer fired (p99, max) in the fusion service and in the worst sensor
    #: service, and the fusion service's longest garbage collection and full collections.
    loop_lag_ms_p99_fusion: float | None = None
    loop_lag_ms_max_fusion: float | None = None
    loop_lag_ms_p99_sensor: float | None = None
    gc_max_ms_fusion: float | None = None
    gc_full_fusion: int | None = None
    #: The fusion service's garbage collections over the same 30 s: how many, their p99 (ms).
    gc_count_fusion: int | None = None
    gc_p99_ms_fusion: float | None = None
    #: The share of the first window's frames fused without waiting for a sensor's dropped
    #: frame (overdue by that sensor's own transport, :meth:`FusionPacer.grace_ns`).
    when_missing_share: float | None = None
    #: Each frame this client read, both windows, its latency split (:func:`latency_split`):
    #: ``wait`` (pacing and transport), ``queue`` (the fusion service's loop busy), ``step``
    #: (fusing, publishing) and ``read`` (to this client), ms: median, 99th percentile and
    #: the mean over the slowest 5 % of frames (``tail``, beside their mean latency).
    split_frames: int | None = None
    split_wait_ms_p50: float | None = None
    split_wait_ms_p99: float | None = None
    split_wait_ms_tail: float | None = None
    split_queue_ms_p50: float | None = None
    split_queue_ms_p99: float | None = None
    split_queue_ms_tail: float | None = None
    split_step_ms_p50: float | None = None
    split_step_ms_p99: float | None = None
    split_step_ms_tail: float | None = None
    split_read_ms_p50: float | None = None
    split_read_ms_p99: float | None = None
    split_read_ms_tail: float | None = None
    split_latency_ms_tail: float | None = None
    #: The step's own split (the kernel's accounting of the fusing thread, ms): on a CPU
    #: (``ran``) and runnable but waiting for a CPU that another process had (``waited``);
    #: what the step's wall time has beyond the two, it blocked.
    split_step_ran_ms_p50: float | None = None
    split_step_ran_ms_p99: float | None = None
    split_step_ran_ms_tail: float | None = None
    split_step_waited_ms_p50: float | None = None
    split_step_waited_ms_p99: float | None = None
    split_step_waited_ms_tail: float | None = None
    #: Over the first window, the share of wall time each process's main thread was
    #: runnable but waiting for a CPU (the fusion service; the sensors' mean and worst): how
    #: crowded the machine's cores were.
    runq_share_fusion: float | None = None
    runq_share_sensor_mean: float | None = None
    runq_share_sensor_max: float | None = None
    #: The machine's CPUs over the first window: the share busy (any process), and the share
    #: stolen by the hypervisor (a virtual machine's time given to others). A quiet machine
    #: shows the bench's own load here, and no steal.
    machine_busy_share: float | None = None
    machine_steal_share: float | None = None
    #: The reading client's own wait for a CPU per frame read (ms): p50, p99, and over the
    #: slowest 5 % of frames (the part of ``read`` that is this machine's, not the service's).
    split_read_waited_ms_p50: float | None = None
    split_read_waited_ms_p99: float | None = None
    split_read_waited_ms_tail: float | None = None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _CLK_TCK


def _spawn(args: list[str], log: Path) -> subprocess.Popen[bytes]:
    # The child gets its own copy of the log's descriptor; this process's is closed at once.
    with log.open("ab") as out:
        return subprocess.Popen(
            [sys.executable, "-m", "tracking.cli", *args], stdout=out, stderr=subprocess.STDOUT
        )


def _wait_http(url: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if httpx.get(url, timeout=1).status_code < 500:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.1)
    raise ErgotrackError(f"{url} did not come up within {timeout_s:.0f} s")


def serialisation_us(recording: Recording, repeat: int = 200) -> tuple[float, float]:
    """Median microseconds to serialise one frame to JSON text and to Turtle (N-Triples, as
    served by default): the first frame with bodies of the recording's first stream."""
    stream = next(s for s in recording.streams.values() if s.n_bodies)
    frame = stream.frame(int(stream.body_frame[0]))
    t_json, t_ttl = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        json.dumps(frame_to_json(frame))
        t1 = time.perf_counter()
        frame_graph(frame, "http://127.0.0.1:8200/").serialize(format="nt")
        t2 = time.perf_counter()
        t_json.append(t1 - t0)
        t_ttl.append(t2 - t1)
    return float(np.median(t_json) * 1e6), float(np.median(t_ttl) * 1e6)


def _offset_ns(client: httpx.Client, url: str) -> int:
    best = None
    for _ in range(5):
        t0 = time.time_ns()
        c = client.get(url + "clock").json()
        s = ntp_sample(t0, c["receive_ns"], c["send_ns"], time.time_ns())
        if best is None or s.delay_ns < best.delay_ns:
            best = s
    assert best is not None
    return best.offset_ns


def _read_latencies(
    client: httpx.Client,
    url: str,
    seconds: float,
    offset_ns: int = 0,
    reads: dict[int, int] | None = None,
    waits: dict[int, int] | None = None,
) -> list[float]:
    """Long-poll ``url`` for ``seconds``; latency of every new frame (ms). ``reads``, if
    given, gets each frame's timestamp mapped to when it was read (ns, this machine);
    ``waits``, how long this thread was runnable but waiting for a CPU during that request
    (ns: mostly once the answer had arrived; absent where the kernel does not say)."""
    out: list[float] = []
    n = -1
    end = time.monotonic() + seconds
    sched = ThreadSchedStat()
    try:
        while time.monotonic() < end:
            before = sched.read()
            r = client.get(url + "frames/latest", params={"after": n, "wait": 1})
            now = time.time_ns()
            after = sched.read()
            if r.status_code != 200:
                continue
            f = frame_from_json(r.json())
            n = f.frame_number
            out.append((now - (f.timestamp_ns - offset_ns)) / 1e6)
            if reads is not None:
                reads[f.timestamp_ns] = now
            if waits is not None and before is not None and after is not None:
                waits[f.timestamp_ns] = after[1] - before[1]
    finally:
        sched.close()
    return out


#: The parts of a fused frame's latency, in order (see :func:`latency_split`).
SPLIT_PARTS = ("wait", "queue", "step", "read")


def latency_split(
    trace: list[list[int]], reads: dict[int, int], waits: dict[int, int] | None = None
) -> dict[str, float]:
    """Where the latency of the frames this client read went, from the fusion service's
    trace (``/fusion/trace`` rows: instant, due, start, published) and the client's own read
    stamps (same machine, same clock), ms: ``wait``, instant to due (the cameras' frames
    after it arriving, or the deadline: pacing and transport); ``queue``, due to fusing
    started (the service's event loop busy with something else); ``step``, fusing and
    publishing; ``read``, published to read here (the reader's request woken, the frame
    encoded, sent and received). For each part its median, 99th percentile and its mean
    over the slowest 5 % of frames (``tail``: where the 99th percentile's time goes).
    Rows that carry the step's scheduler figures (``ran``, ``waited``: on a CPU, waiting for
    one, ns; -1 unknown) add ``step_ran`` and ``step_waited`` the same way; ``waits`` (the
    reader's own wait for a CPU per frame read, ns), where every frame has one, adds
    ``read_waited``."""
    rows = [(r, reads[r[0]]) for r in trace if r[0] in reads]
    out: dict[str, float] = {"split_frames": len(rows)}
    if len(rows) < 20:
        return out
    a = (
        np.array(
            [[r[1] - r[0], r[2] - r[1], r[3] - r[2], rd - r[3], rd - r[0]] for r, rd in rows],
            dtype=np.float64,
        )
        / 1e6
    )
    tail_rows = a[:, -1] >= np.percentile(a[:, -1], 95)
    parts = {part: a[:, k] for k, part in enumerate(SPLIT_PARTS)}
    if all(len(r) >= 6 and r[4] >= 0 and r[5] >= 0 for r, _ in rows):
        sched = np.array([[r[4], r[5]] for r, _ in rows], dtype=np.float64) / 1e6
        parts["step_ran"], parts["step_waited"] = sched[:, 0], sched[:, 1]
    if waits is not None and all(r[0] in waits for r, _ in rows):
        parts["read_waited"] = np.array([waits[r[0]] for r, _ in rows], dtype=np.float64) / 1e6
    for part, x in parts.items():
        p50, p99 = np.percentile(x, [50, 99])
        out[f"split_{part}_ms_p50"] = round(float(p50), 3)
        out[f"split_{part}_ms_p99"] = round(float(p99), 3)
        out[f"split_{part}_ms_tail"] = round(float(x[tail_rows].mean()), 3)
    out["split_latency_ms_tail"] = round(float(a[tail_rows, -1].mean()), 3)
    return out


def paced_wait(
    recording: Recording, transport_ns: int = 1_500_000, *, arrivals: bool = True
) -> tuple[float, float, float]:
    """Replay the simulated rig's capture instants (each camera's, on the reference clock)
    through the fusion service's pacer, every frame arriving ``transport_ns`` after its
    capture and every deadline met on time: the wait from each fused instant to its being
    due, ms (median, 99th percentile), and the share of instants fused at the deadline. What
    the pacing itself costs in latency, apart from processing and queueing."""
    from tracking.services.sources import SimulatedSource

    events = sorted(
        (int(c) + transport_ns, sid, int(c))
        for sid in recording.streams
        for c in SimulatedSource(recording, sid).phase_ns
    )
    pacer = FusionPacer(KINECT2_PERIOD_NS, FusionConfig().align.delay_ns)
    waits: list[int] = []
    wake: int | None = None

    def fuse_due(now: int) -> int | None:
        t, next_wake = pacer.due(now)
        while t is not None:
            pacer.fused(t)
            waits.append(now - t)
            t, next_wake = pacer.due(now)
        return next_wake

    for arrival, sid, capture in events:
        while wake is not None and wake <= arrival:
            wake = fuse_due(wake)
        pacer.observe(sid, capture, arrival if arrivals else None)
        wake = fuse_due(arrival)
    w = np.array(waits[30:], dtype=np.float64) / 1e6  # past the start
    p50, p99 = np.percentile(w, [50, 99])
    fused = pacer.when_ready + pacer.when_missing + pacer.at_deadline
    return float(p50), float(p99), pacer.at_deadline / max(1, fused)


def _all_online(client: httpx.Client, fusion_url: str) -> bool:
    try:
        nodes = client.get(fusion_url + "fusion/status").json()["sensors"]
    except httpx.HTTPError:  # busy starting up (a dozen processes importing on two cores)
        return False
    return all(n["online"] for n in nodes)


def _delivery(
    client: httpx.Client, urls: dict[str, str], fusion_status: dict[str, Any]
) -> tuple[dict[str, int], dict[str, int]]:
    """Per sensor: the frames the fusion service had taken (its status) and the frames the
    sensor had served up to the last of those (by frame number, so the frames on their way
    at the moment of asking count on neither side)."""
    got, pushed = {}, {}
    for node in fusion_status["sensors"]:
        sid = node["sensor_id"]
        status = client.get(
            urls[sid] + "status", params={"through": node["last_frame_number"]}
        ).json()
        through = status["frames_pushed_through"]
        if through is None:
            raise ErgotrackError(f"the fusion service is more than a buffer behind {sid}")
        got[sid], pushed[sid] = node["frames"], through
    return got, pushed


def run(
    sensors: int = 6, seconds: float = 20.0, seed: int = 1, fusion_step: str = "loop"
) -> ServicesResult:
    """Start the processes, measure, stop them; ``fusion_step``: where the fusion service
    runs its fusion step (:attr:`~tracking.services.fusion_service.FusionSettings.fusion_step`)."""
    if fusion_step not in ("thread", "loop"):
        raise ValidationError(f"--fusion-step must be 'thread' or 'loop', got {fusion_step!r}")
    if not 2 <= sensors <= 12:
        raise ValidationError(f"--sensors must be 2 to 12, got {sensors}")
    if seconds < 6:
        raise ValidationError(f"--seconds must be at least 6, got {seconds}")
    from tracking.sim import simulate_preset

    if sensors == 6:
        rec = simulate_preset("workshop-6", seconds=60, seed=seed)
    else:
        rec = simulate_preset("ring-10", seconds=60, seed=seed, count=sensors)
    assert rec.truth is not None
    json_us, turtle_us = serialisation_us(rec)
    paced = paced_wait(rec)
    procs: dict[str, subprocess.Popen[bytes]] = {}
    with tempfile.TemporaryDirectory(prefix="ergotrack-bench-") as tmp:
        folder = Path(tmp)
        rec_path = folder / "rig.etrec"
        write_recording(rec_path, rec)
        ext_path = folder / "extrinsics.json"
        ids = list(rec.streams)
        save_extrinsics(
            ext_path,
            Extrinsics(
                master=ids[0],
                sensors={s: SensorExtrinsics(rec.truth.sensors[s].cam_to_world) for s in ids},
                method={"name": "ground truth (benchmark of the services, not registration)"},
            ),
        )
        ports = {sid: _free_port() for sid in ids}
        log = folder / "services.log"

        def start_sensor(sid: str) -> None:
            procs[sid] = _spawn(
                ["sensor", "--source", f"sim:{rec_path}:{sid}", "--port", str(ports[sid])], log
            )

        try:
            for sid in ids:
                start_sensor(sid)
            urls = {sid: f"http://127.0.0.1:{ports[sid]}/" for sid in ids}
            for u in urls.values():
                _wait_http(u + "status", 180)
            fport = _free_port()
            furl = f"http://127.0.0.1:{fport}/"
            args = ["fusion", "--port", str(fport), "--extrinsics", str(ext_path)]
            args += ["--fusion-step", fusion_step]
            for u in urls.values():
                args += ["--sensor", u]
            procs["fusion"] = _spawn(args, log)
            _wait_http(furl + "fusion/status", 180)
            # The client is this process, which holds the simulated rig and every module the
            # simulator loaded: a full garbage collection here would walk them all (tens of
            # ms) between a frame arriving and its being stamped, a tail of the measurement
            # rather than of the services. The services freeze theirs the same way.
            freeze_startup_objects()
            with httpx.Client(timeout=5) as client:
                deadline = time.monotonic() + 30
                while not _all_online(client, furl):
                    if time.monotonic() > deadline:
                        raise ErgotrackError("the fusion service did not see every sensor online")
                    time.sleep(0.2)
                time.sleep(1.0)  # let clock offsets settle
                # Baseline: one sensor service read directly.
                first = urls[ids[0]]
                base = _read_latencies(client, first, 3.0, _offset_ns(client, first))
                # The measured window.
                st0 = client.get(furl + "fusion/status").json()
                got0, pushed0 = _delivery(client, urls, st0)
                cpu0 = {k: _cpu_seconds(p.pid) for k, p in procs.items()}
                sched0 = {k: process_sched(p.pid) for k, p in procs.items()}
                t0 = time.monotonic()
                reads: dict[int, int] = {}
                waits: dict[int, int] = {}
                machine0 = machine_cpu()
                lat = _read_latencies(client, furl, seconds / 2, reads=reads, waits=waits)
                machine1 = machine_cpu()
                trace = client.get(furl + "fusion/trace").json()["frames"]
                st1 = client.get(furl + "fusion/status").json()
                sensor_status = [client.get(u + "status").json() for u in urls.values()]
                served_hops = [s.get("served_ms") for s in sensor_status]
                loops = [client.get(furl + "status").json()["loop"]] + [
                    s["loop"] for s in sensor_status
                ]
                got1, pushed1 = _delivery(client, urls, st1)
                cpu1 = {k: _cpu_seconds(p.pid) for k, p in procs.items()}
                sched1 = {k: process_sched(p.pid) for k, p in procs.items()}
                wall = time.monotonic() - t0
                # Fault: kill one sensor, restart it a second later on the same port.
                victim = ids[-1]
                procs[victim].send_signal(signal.SIGKILL)
                procs[victim].wait()
                time.sleep(1.0)
                start_sensor(victim)
                # Recovery counts from the moment the restarted service answers again (the
                # issue's "rejoins within a second of coming back"), not from its process start.
                _wait_http(urls[victim] + "status", 60)
                restarted = time.monotonic()
                recovery = None
                before = None
                while time.monotonic() - restarted < 30:
                    # By its address: until the restarted service has described itself
                    # again, the fusion service may not know its sensor id.
                    node = next(
                        (
                            n
                            for n in client.get(furl + "fusion/status").json()["sensors"]
                            if n["sensor_id"] == victim
                            or n["url"].rstrip("/") == urls[victim].rstrip("/")
                        ),
                        None,
                    )
                    if node is not None and node["online"]:
                        if before is None:
                            before = node["frames"]
                        elif node["frames"] > before:
                            recovery = time.monotonic() - restarted
                            break
                    time.sleep(0.02)
                lat += _read_latencies(client, furl, seconds / 2, reads=reads, waits=waits)
                trace += client.get(furl + "fusion/trace").json()["frames"]
                st2 = client.get(furl + "fusion/status").json()
        finally:
            for p in procs.values():
                p.terminate()
            for p in procs.values():
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
    served = sum(pushed1[s] - pushed0[s] for s in ids)

    def trouble(st: dict[str, Any]) -> tuple[int, int]:
        nodes = [n for n in st["sensors"] if n["sensor_id"] != victim]
        return (
            sum(sum(n["rejected"].values()) for n in nodes),
            sum(n["went_offline"] for n in nodes),
        )

    (rej0, off0), (rej2, off2) = trouble(st0), trouble(st2)
    timing0, timing = st0["timing"], st1["timing"]

    def fused_count(t: dict[str, Any]) -> int:
        return int(t["when_ready"] + t.get("when_missing", 0) + t["at_deadline"])

    fused_n0, fused_n = fused_count(timing0), fused_count(timing)
    fused_in = sum(got1.get(s, 0) - got0.get(s, 0) for s in ids)
    sensor_cpu = [(cpu1[s] - cpu0[s]) / wall for s in ids]
    result = ServicesResult(
        sensors=sensors,
        seconds=seconds,
        fusion_step=fusion_step,
        latency_ms_p50=float(np.percentile(lat, 50)),
        latency_ms_p99=float(np.percentile(lat, 99)),
        sensor_latency_ms_p50=float(np.percentile(base, 50)),
        sensor_latency_ms_p99=float(np.percentile(base, 99)),
        frames_lost_share=max(0.0, 1.0 - fused_in / served) if served else 1.0,
        cpu_share_fusion=(cpu1["fusion"] - cpu0["fusion"]) / wall,
        cpu_share_per_sensor=float(np.mean(sensor_cpu)),
        json_us_per_frame=json_us,
        turtle_us_per_frame=turtle_us,
        fault_recovery_s=recovery,
        fused_frames_read=len(lat),
        fused_hz=(st1["fused_frames"] - st0["fused_frames"]) / wall,
        rejected_answers=rej2 - rej0,
        went_offline=off2 - off0,
        due_ms_p50=timing["due_ms_p50"],
        due_ms_p99=timing["due_ms_p99"],
        service_ms_p50=timing["service_ms_p50"],
        service_ms_p99=timing["service_ms_p99"],
        at_deadline_share=(timing["at_deadline"] - timing0["at_deadline"])
        / max(1, fused_n - fused_n0),
        skipped_instants=timing["skipped"] - timing0["skipped"],
        paced_due_ms_p50=paced[0],
        paced_due_ms_p99=paced[1],
        paced_at_deadline_share=paced[2],
    )
    result.when_missing_share = (
        timing.get("when_missing", 0) - timing0.get("when_missing", 0)
    ) / max(1, fused_n - fused_n0)
    # The per-hop and event-loop figures, and the split of each read frame's latency.
    unique = list({int(r[0]): r for r in trace}.values())
    hops = {**_hops(served_hops, timing.get("received_ms")), **_loops(loops)}
    runq = _runq_shares(sched0, sched1, wall)
    runq.update(_machine_shares(machine0, machine1))
    for key, value in {**hops, **latency_split(unique, reads, waits), **runq}.items():
        setattr(result, key, value)
    return result


def _machine_shares(
    before: dict[str, int] | None, after: dict[str, int] | None
) -> dict[str, float | None]:
    """The machine's CPUs over the first window (``/proc/stat``): the share busy (not idle
    or waiting for I/O) and the share stolen by the hypervisor for other machines."""
    if before is None or after is None:
        return {"machine_busy_share": None, "machine_steal_share": None}
    d = {k: after[k] - before[k] for k in before}
    total = sum(d.values())
    if total <= 0:
        return {"machine_busy_share": None, "machine_steal_share": None}
    return {
        "machine_busy_share": 1.0 - (d["idle"] + d["iowait"]) / total,
        "machine_steal_share": d["steal"] / total,
    }


def _runq_shares(
    before: dict[str, tuple[int, int] | None], after: dict[str, tuple[int, int] | None], wall: float
) -> dict[str, float | None]:
    """The share of ``wall`` (s) each process waited for a CPU (``None``: not readable)."""
    share: dict[str, float] = {}
    for k, b in before.items():
        a = after.get(k)
        if a is not None and b is not None:
            share[k] = (a[1] - b[1]) / 1e9 / wall
    sensors = [v for k, v in share.items() if k != "fusion"]
    return {
        "runq_share_fusion": share.get("fusion"),
        "runq_share_sensor_mean": float(np.mean(sensors)) if sensors else None,
        "runq_share_sensor_max": max(sensors) if sensors else None,
    }


def _loops(loops: list[dict[str, Any]]) -> dict[str, float | int | None]:
    """The fusion service's (first) and the worst sensor's event-loop figures."""
    fusion, sensors = loops[0], [s["lag_ms"] for s in loops[1:] if s["lag_ms"]]
    lag, gc = fusion["lag_ms"] or {}, fusion["gc"] or {}
    return {
        "loop_lag_ms_p99_fusion": lag.get("p99"),
        "loop_lag_ms_max_fusion": lag.get("max"),
        "loop_lag_ms_p99_sensor": max((s["p99"] for s in sensors), default=None),
        "gc_max_ms_fusion": gc.get("max_ms"),
        "gc_full_fusion": gc.get("full"),
        "gc_count_fusion": gc.get("count"),
        "gc_p99_ms_fusion": gc.get("p99_ms"),
    }


def _hops(
    served: list[dict[str, float] | None], received: dict[str, float] | None
) -> dict[str, float | None]:
    known = [s for s in served if s is not None]
    worst = max(known, key=lambda s: s["p99"]) if known else None
    return {
        "hop_sensor_served_ms_p50": None if worst is None else worst["p50"],
        "hop_sensor_served_ms_p99": None if worst is None else worst["p99"],
        "hop_fusion_received_ms_p50": None if received is None else received["p50"],
        "hop_fusion_received_ms_p99": None if received is None else received["p99"],
    }


def to_dict(result: ServicesResult) -> dict[str, Any]:
    return asdict(result)
