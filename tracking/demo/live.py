"""The live part of the demo: the simulated six-camera rig as six sensor services, the fusion
service polling them, registration over HTTP from the worker's walk, then the worker's three
tasks recorded from the fusion service and cut into one fused recording per task.

Everything runs on loopback in this process (each service on its own port and thread), over
the same HTTP interfaces as a real rig of seven PCs.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import numpy.typing as npt

from tracking.body import SensorFrame
from tracking.conventions import NS_PER_S
from tracking.errors import ErgotrackError
from tracking.export.options import ExportOptions
from tracking.export.sources import ServiceSource
from tracking.recording import Recording, SensorInfo, SensorStream
from tracking.registration.extrinsics import Extrinsics, load_extrinsics
from tracking.services.fusion_service import FusionSettings, create_fusion_app
from tracking.services.sensor_app import ServiceSettings, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import SimulatedSource
from tracking.sim import Scenario
from tracking.sim.motions import compile_script

#: The longest the demo waits for one state of the rig (s): every service online, a
#: registration finished, a task's frames fused. A bound for a hung rig, not a guess at the
#: speed of a loaded machine; what the rig waits for is its state, never the clock.
PATIENCE_S = 600.0
#: Timeout of one request to the fusion service (s): a slow answer is not a failure.
REQUEST_S = 60.0
#: Walks (laps of the looping scenario) the registration may take before the demo gives up.
REGISTRATION_WALKS = 3

#: The tasks of the demo scenario, by simulator activity, and the station each belongs to.
TASKS = {
    "overhead_reach": "Roof antenna",
    "screwing": "Screwing",
    "lifting": "Battery assembly",
}


@dataclass(frozen=True)
class TaskWindow:
    """A task of the scenario script, ``t0_s``..``t1_s`` seconds after the scenario starts."""

    activity: str
    station: str
    t0_s: float
    t1_s: float


def task_windows(scenario: Scenario, worker: int = 0) -> list[TaskWindow]:
    """The first occurrence of each task in a worker's script, and the registration walk
    (the first ``walk``) as activity ``registration``."""
    w = scenario.workers[worker]
    segments = compile_script(w.script, w.start, float(np.radians(w.facing_deg)), scenario.seconds)
    out: list[TaskWindow] = []
    seen: set[str] = set()
    for seg in segments:
        name = "registration" if seg.activity == "walk" and not out else seg.activity
        if name in seen or (name not in TASKS and name != "registration"):
            continue
        seen.add(name)
        out.append(TaskWindow(name, TASKS.get(name, ""), seg.t0, seg.t1))
    return out


@dataclass
class DemoRun:
    """What the live rig produced."""

    extrinsics: Extrinsics
    sessions: dict[str, Recording]
    registration: dict[str, object]
    fused_frames: int
    dtrack_to: str | None
    fusion_status: dict[str, object] = field(default_factory=dict)
    #: The fusion service's URL and control token while the rig keeps running.
    fusion_url: str | None = None
    token: str = ""
    servers: list[BackgroundServer] = field(default_factory=list)

    def stop(self) -> None:
        """Stop the rig's services (when it was kept running)."""
        for server in reversed(self.servers):
            server.stop()
        self.servers.clear()


class _Collector(threading.Thread):
    """Every fused frame of the fusion service, read over HTTP as any client would, until
    one captured at ``until_ns`` (reference clock) or later has come (or :attr:`stop`)."""

    def __init__(self, url: str, until_ns: int) -> None:
        super().__init__(name="demo-collector", daemon=True)
        self.source = ServiceSource(url, wait_s=0.5)
        self.until_ns = until_ns
        self.frames: list[SensorFrame] = []
        self.stop = threading.Event()
        self.finished = threading.Event()

    def run(self) -> None:
        try:
            for frame in self.source:
                self.frames.append(frame)
                if self.stop.is_set() or frame.timestamp_ns >= self.until_ns:
                    break
        finally:
            self.source.close()
            self.finished.set()


def _fused_recording(frames: list[SensorFrame], meta: dict[str, object]) -> Recording:
    info = SensorInfo(
        "fusion", model="ergotrack fusion service", fov_deg=(179.0, 179.0), range_m=(0.0, 100.0)
    )
    return Recording(
        sensors=(info,), streams={"fusion": SensorStream.from_frames("fusion", frames)}, meta=meta
    )


def _links(status: dict[str, Any]) -> str:
    """Each sensor's link as the fusion service saw it: times it went offline, answers it
    refused, the clock offset's error bound (ms); what to look at when a registration fails."""
    return ", ".join(
        f"{n['sensor_id'] or n['url']}: offline {n['went_offline']}x, refused "
        f"{sum(n['rejected'].values())}, clock bound {n['offset_error_bound_ms']} ms"
        for n in status.get("sensors", [])
    )


def _wait_for(predicate: Callable[[], bool], what: Callable[[], str]) -> None:
    """Poll ``predicate`` until it holds; after :data:`PATIENCE_S` fail with ``what()``."""
    deadline = time.monotonic() + PATIENCE_S
    while not predicate():
        if time.monotonic() > deadline:
            raise ErgotrackError(f"the live rig hangs after {PATIENCE_S:.0f} s: {what()}")
        time.sleep(0.2)


def run_live_rig(
    recording: Recording,
    scenario: Scenario,
    folder: Path,
    *,
    dtrack_to: str | None = "127.0.0.1:5000",
    say: Callable[[str], None] = print,
    progress: Callable[[str, float], None] | None = None,
    keep_running: bool = False,
    anchor: Callable[[Extrinsics], tuple[npt.NDArray[np.float64], str]] | None = None,
) -> DemoRun:
    """Serve ``recording``'s cameras live from now, register from the walk, record the tasks.

    ``folder`` receives the stored registration; ``say`` prints a line; ``progress(what,
    fraction)`` reports long waits; ``keep_running`` leaves the rig serving (the scenario
    loops) until :meth:`DemoRun.stop`; ``anchor(result)`` gives ``(station_from_world, note)``
    to accept the registration in the station's frame.
    """
    windows = {w.activity: w for w in task_windows(scenario)}
    if "registration" not in windows or not set(TASKS) <= set(windows):
        raise ErgotrackError(
            f"scenario {scenario.name!r} lacks the registration walk or one of the tasks "
            f"{sorted(TASKS)}"
        )
    token = "demo"
    extrinsics_path = folder / "extrinsics.json"
    extrinsics_path.unlink(missing_ok=True)
    # Start the scenario two seconds from now, so every service is up at its first frame.
    # The scenario loops (every camera alike): a walk that did not register, or tasks that
    # began before the registration was accepted, come round again a lap later.
    epoch = time.time_ns() + 2 * NS_PER_S
    cameras = [SimulatedSource(recording, sid, epoch_ns=epoch) for sid in recording.streams]
    lap_s = cameras[0].span_ns / NS_PER_S
    sensors = [BackgroundServer(create_sensor_app(c)) for c in cameras]
    started: list[BackgroundServer] = []
    ok = False
    try:
        for s in sensors:
            started.append(s.start())
        say(f"{len(sensors)} simulated Kinect v2 services on " + ", ".join(s.url for s in sensors))
        export = None if dtrack_to is None else ExportOptions(dtrack_to=dtrack_to)
        fusion = BackgroundServer(
            create_fusion_app(
                [s.url for s in sensors],
                FusionSettings(extrinsics_path=extrinsics_path, export=export),
                ServiceSettings(token=token),
            )
        ).start()
        started.append(fusion)
        say(
            f"fusion service on {fusion.url}"
            + (f", streaming DTrack to {dtrack_to}" if dtrack_to else "")
        )
        auth = {"authorization": f"Bearer {token}"}

        def scenario_s() -> float:
            return (time.time_ns() - epoch) / NS_PER_S

        def wait_until_scenario(t: float, what: str) -> None:
            begin = scenario_s()
            while (now := scenario_s()) < t:
                if progress is not None:
                    progress(what, min(1.0, max(0.0, (now - begin) / max(t - begin, 1e-6))))
                time.sleep(0.1)
            if progress is not None:
                progress(what, 1.0)

        with httpx.Client(base_url=fusion.url, timeout=REQUEST_S) as client:

            def offline() -> list[str]:
                nodes = client.get("fusion/status").json()["sensors"]
                return [n["sensor_id"] or n["url"] for n in nodes if not n["online"]]

            _wait_for(lambda: not offline(), lambda: f"sensors still offline: {offline()}")
            walk = windows["registration"]
            state: dict[str, Any] = {}

            def finished() -> bool:
                state.clear()
                state.update(client.get("registration").json())
                return state["state"] not in ("capturing", "registering")

            for attempt in range(1, REGISTRATION_WALKS + 1):
                # The next walk that is still wholly ahead (on a loaded machine the services
                # may come up after it began, and a walk seen in part may not link every
                # camera); the capture follows it to its end.
                lap = max(0, int(np.ceil((scenario_s() - walk.t0_s) / lap_s)))
                wait_until_scenario(lap * lap_s + walk.t0_s + 0.3, "waiting for the walk")
                seconds = lap * lap_s + walk.t1_s - 0.2 - scenario_s()
                r = client.post(
                    "registration/start", params={"seconds": round(seconds, 1)}, headers=auth
                )
                if r.status_code != 200:
                    raise ErgotrackError(f"registration could not start: {r.text}")
                say(f"registration: the worker walks around the car for {seconds:.0f} s")
                wait_until_scenario(lap * lap_s + walk.t1_s, "registration walk")
                _wait_for(finished, lambda: f"registration still {state.get('state')}: {state}")
                if state["state"] == "done":
                    break
                hints = "; ".join(state.get("progress", {}).get("hints", []))
                if attempt == REGISTRATION_WALKS:
                    raise ErgotrackError(
                        f"registration failed on {attempt} walks: {state.get('failure')}"
                        + (f" ({hints})" if hints else "")
                        + f"; samples per sensor {state.get('progress', {}).get('samples')}"
                        + f"; the sensors' links: {_links(client.get('fusion/status').json())}"
                    )
                say(f"registration failed ({state.get('failure')}): the worker walks again")
            body = None
            if anchor is not None:
                t, note = anchor(Extrinsics.from_dict(state["result"]))
                body = {"station_from_world": t.tolist(), "note": note}
            client.post("registration/accept", headers=auth, json=body).raise_for_status()
            pairs = state["progress"]
            say(
                f"registration accepted: {pairs['pairs_covered']} camera pairs covered, "
                f"stored in {extrinsics_path}"
            )
            # The tasks of the first lap that begins them after the fusion service has the
            # registration and the collector reads it.
            first = min(w.t0_s for k, w in windows.items() if k in TASKS)
            last = max(w.t1_s for k, w in windows.items() if k in TASKS)
            lap = max(0, int(np.ceil((scenario_s() + 1.0 - first) / lap_s)))
            tasks_ns = epoch + int(lap * lap_s * NS_PER_S)
            collector = _Collector(fusion.url, tasks_ns + int((last + 0.5) * NS_PER_S))
            collector.start()
            wait_until_scenario(lap * lap_s + last + 0.5, "recording the three tasks")
            # Then every frame of the tasks, however late the fusion service delivers them.
            _wait_for(
                collector.finished.is_set,
                lambda: (
                    f"the fusion service delivered {len(collector.frames)} frames, none "
                    "after the last task"
                ),
            )
            status = client.get("fusion/status").json()
        ok = True
    finally:
        if not (ok and keep_running):
            for s in reversed(started):
                s.stop()
    frames = collector.frames
    sessions: dict[str, Recording] = {}
    for activity, station in TASKS.items():
        w = windows[activity]
        lo, hi = tasks_ns + int(w.t0_s * NS_PER_S), tasks_ns + int(w.t1_s * NS_PER_S)
        picked = [f for f in frames if lo <= f.timestamp_ns <= hi]
        if len(picked) < 30:
            raise ErgotrackError(
                f"the fusion service delivered only {len(picked)} frames during {activity}"
            )
        sessions[station] = _fused_recording(
            picked,
            {
                "source": "ergotrack demo (live fusion service)",
                "scenario": scenario.name,
                "task": activity,
                "station": station,
                "window_s": [w.t0_s, w.t1_s],
            },
        )
    return DemoRun(
        extrinsics=load_extrinsics(extrinsics_path),
        sessions=sessions,
        registration=state,
        fused_frames=len(frames),
        dtrack_to=dtrack_to,
        fusion_status=status,
        fusion_url=fusion.url if keep_running else None,
        token=token,
        servers=started if keep_running else [],
    )
