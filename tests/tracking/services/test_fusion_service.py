"""Simulated sensor services and the fusion service, all real servers on loopback."""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from pathlib import Path

import httpx
import numpy as np
import pytest

from tests.waiting import REQUEST_S, eventually
from tracking.body import SensorFrame
from tracking.errors import ValidationError
from tracking.recording import Recording
from tracking.registration.extrinsics import Extrinsics, SensorExtrinsics, load_extrinsics
from tracking.services import frame_from_json, frame_from_turtle
from tracking.services.fusion_service import FusionSettings, create_fusion_app
from tracking.services.sensor_app import ServiceSettings, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import SimulatedSource
from tracking.sim import simulate_preset

TOKEN = "fusion-token"


@pytest.fixture(scope="module")
def rig() -> Iterator[tuple[Recording, list[str]]]:
    rec = simulate_preset("two-sensors", seconds=30, seed=11, angle_deg=90)
    servers = [
        BackgroundServer(create_sensor_app(SimulatedSource(rec, sid))) for sid in rec.streams
    ]
    for s in servers:
        s.start()
    yield rec, [s.url for s in servers]
    for s in servers:
        s.stop()


def truth_extrinsics(rec: Recording) -> Extrinsics:
    assert rec.truth is not None
    ids = list(rec.streams)
    return Extrinsics(
        master=ids[0],
        sensors={sid: SensorExtrinsics(rec.truth.sensors[sid].cam_to_world) for sid in ids},
    )


@pytest.mark.parametrize("fusion_step", ["thread", "loop"])
def test_fusion_service_serves_fused_skeletons_like_a_sensor(
    rig: tuple[Recording, list[str]], tmp_path: Path, fusion_step: str
) -> None:
    """Whether the fusion step runs in its own thread (frames arriving meanwhile are handed
    to the engine after it) or on the event loop, the service fuses and serves the worker."""
    rec, urls = rig
    from tracking.registration.extrinsics import save_extrinsics

    path = tmp_path / "extrinsics.json"
    save_extrinsics(path, truth_extrinsics(rec))
    app = create_fusion_app(urls, FusionSettings(extrinsics_path=path, fusion_step=fusion_step))
    started_ns = time.time_ns()
    with BackgroundServer(app) as fusion, httpx.Client(base_url=fusion.url, timeout=REQUEST_S) as c:
        eventually(lambda: c.get("fusion/status").json()["fused_frames"] > 30, "30 fused frames")
        status = c.get("fusion/status").json()
        assert status["registered"] and all(n["online"] for n in status["sensors"])
        assert {n["sensor_id"] for n in status["sensors"]} == set(rec.streams)
        # The same resources as a sensor service, in both formats.
        desc = c.get("").json()
        assert desc["sensor_id"] == "fusion"
        latest: list[SensorFrame] = []

        def fused_worker() -> bool:
            r = c.get("frames/latest", params={"after": -1, "wait": 1})
            latest[:] = [frame_from_json(r.json())]
            return bool(latest[0].bodies)

        eventually(fused_worker, "a fused frame with the worker")
        frame = latest[0]
        turtle = c.get(
            f"frames?since={frame.frame_number - 1}&limit=1", headers={"accept": "text/turtle"}
        )
        same = frame_from_turtle(turtle.text)
        assert same.frame_number == frame.frame_number
        # Fused frames are of now (on the reference clock, since this service started; the
        # replayed recording's own times would be decades off) and in the world frame: the
        # neck at standing height.
        assert started_ns - 1e9 < frame.timestamp_ns < time.time_ns() + 1e9
        neck_y = frame.bodies[0].positions[2, 1]
        assert 1.2 < neck_y < 1.8
        # The trace: each fused frame due (a frame's arrival or the deadline), fused and
        # published in that order, after its instant; the frame read above among them.
        # (Due may precede the instant only when every sensor stalled: not asserted.)
        trace = c.get("fusion/trace").json()
        assert trace["fields"] == ["t", "due", "start", "published", "ran", "waited"]
        rows = trace["frames"]
        assert len(rows) > 30
        out_of_order = [r for r in rows if not (r[1] <= r[2] <= r[3] and r[0] < r[3])]
        assert not out_of_order, out_of_order[:5]
        # The step's time on a CPU and waiting for one (the kernel's accounting, on Linux):
        # neither negative, and together within the step's wall time (1 ms for the clocks'
        # granularity); a step that fuses persons runs for a while.
        if sys.platform == "linux":
            negative = [r for r in rows if r[4] < 0 or r[5] < 0]
            assert not negative, negative[:5]
            beyond = [r for r in rows if r[4] + r[5] > r[3] - r[2] + 1_000_000]
            assert not beyond, beyond[:5]
            assert max(r[4] for r in rows) > 0
        assert frame.timestamp_ns in {row[0] for row in rows}


def test_registration_over_http(rig: tuple[Recording, list[str]], tmp_path: Path) -> None:
    rec, urls = rig
    path = tmp_path / "stored.json"
    app = create_fusion_app(
        urls, FusionSettings(extrinsics_path=path), ServiceSettings(token=TOKEN)
    )
    auth = {"authorization": f"Bearer {TOKEN}"}
    with BackgroundServer(app) as fusion, httpx.Client(base_url=fusion.url, timeout=REQUEST_S) as c:
        assert c.get("registration").json()["state"] == "idle"
        eventually(
            lambda: all(n["online"] for n in c.get("fusion/status").json()["sensors"]),
            "every sensor online",
        )
        assert c.post("registration/start", params={"seconds": 12}).status_code == 401
        started = c.post("registration/start", params={"seconds": 12}, headers=auth)
        assert started.status_code == 200, started.text
        again = c.post("registration/start", params={"seconds": 12}, headers=auth)
        assert again.status_code == 409

        def capturing_every_camera() -> bool:
            live = c.get("registration").json()
            assert live["state"] == "capturing", live  # for 12 s: it cannot have ended yet
            return set(live["progress"]["samples"]) == set(rec.streams)

        eventually(capturing_every_camera, "the capture's progress names every camera")
        eventually(
            lambda: c.get("registration").json()["state"] in ("done", "failed"),
            "the registration finished",
        )
        done = c.get("registration").json()
        assert done["state"] == "done", done
        assert done["progress"]["pairs_covered"] == 1
        bad = c.post(
            "registration/accept", headers=auth, json={"station_from_world": [[1, 2]], "note": "x"}
        )
        assert bad.status_code == 422
        accepted = c.post("registration/accept", headers=auth).json()
        assert accepted["accepted"] is True and accepted["stored"] == str(path)
        ext = load_extrinsics(path)
        assert accepted["extrinsics"] == ext.to_dict()
        # Anchored in the station's frame: every pose moves by the same rigid transform.
        shift = np.eye(4)
        shift[:3, 3] = [1.0, 0.0, -2.0]
        anchored = c.post(
            "registration/accept",
            headers=auth,
            json={"station_from_world": shift.tolist(), "note": "car body frame"},
        ).json()["extrinsics"]
        assert anchored["world_frame"] == "anchored: car body frame"
        a0 = next(iter(ext.sensors))
        np.testing.assert_allclose(
            anchored["sensors"][a0]["cam_to_world"], shift @ ext.sensors[a0].cam_to_world
        )
    # The registered pose of the second camera relative to the first agrees with the truth.
    assert rec.truth is not None
    a, b = list(rec.streams)
    true_rel = np.linalg.inv(rec.truth.sensors[a].cam_to_world) @ rec.truth.sensors[b].cam_to_world
    got = ext.cam_to_world()
    rel = np.linalg.inv(got[a]) @ got[b]
    assert np.linalg.norm(rel[:3, 3] - true_rel[:3, 3]) < 0.1
    angle = np.degrees(
        np.arccos(np.clip((np.trace(rel[:3, :3].T @ true_rel[:3, :3]) - 1) / 2, -1, 1))
    )
    assert angle < 3.0


def test_fusion_service_streams_dtrack_and_feeds_export_from_url(
    rig: tuple[Recording, list[str]], tmp_path: Path
) -> None:
    """The service's own DTrack stream, and ``export`` reading the service by URL."""
    import itertools
    import socket

    from tracking.export.options import ExportOptions
    from tracking.export.sources import ServiceSource
    from tracking.registration.extrinsics import save_extrinsics

    rec, urls = rig
    path = tmp_path / "extrinsics.json"
    save_extrinsics(path, truth_extrinsics(rec))
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as receiver:
        receiver.bind(("127.0.0.1", 0))
        receiver.settimeout(REQUEST_S)
        port = receiver.getsockname()[1]
        settings = FusionSettings(
            extrinsics_path=path, export=ExportOptions(dtrack_to=f"127.0.0.1:{port}")
        )
        with BackgroundServer(create_fusion_app(urls, settings)) as fusion:
            datagrams = [receiver.recv(20_000) for _ in range(5)]
            with ServiceSource(fusion.url) as source:
                frames = list(itertools.islice(source, 5))
    for d in datagrams:
        lines = d.decode("ascii").splitlines()
        assert lines[0].startswith("fr ") and any(x.startswith("6dcal ") for x in lines)
        assert len(d) <= 20_000
    assert [f.sensor_id for f in frames] == ["fusion"] * 5
    numbers = [f.frame_number for f in frames]
    assert numbers == sorted(set(numbers))


def test_a_camera_that_moved_is_reported(rig: tuple[Recording, list[str]], tmp_path: Path) -> None:
    """Extrinsics that no longer fit one camera (as after someone bumped it by 30 cm): the
    fusion service's monitor says so in its status."""
    from tracking.registration.extrinsics import save_extrinsics

    rec, urls = rig
    good = truth_extrinsics(rec)
    moved = next(iter(good.sensors))
    bumped = good.sensors[moved].cam_to_world.copy()
    bumped[:3, 3] += [0.3, 0.0, 0.0]
    sensors = dict(good.sensors)
    sensors[moved] = SensorExtrinsics(bumped)
    path = tmp_path / "bumped.json"
    save_extrinsics(path, Extrinsics(master=good.master, sensors=sensors))
    settings = FusionSettings(extrinsics_path=path, monitor_window_s=2.0, monitor_baseline_mm=20.0)
    with (
        BackgroundServer(create_fusion_app(urls, settings)) as fusion,
        httpx.Client(base_url=fusion.url, timeout=REQUEST_S) as c,
    ):
        eventually(
            lambda: bool(c.get("fusion/status").json()["camera_moved"]), "the moved camera named"
        )
        message = c.get("fusion/status").json()["camera_moved"][0]
    assert moved in message
    # The same watch on the true registration stays quiet.
    save_extrinsics(path, good)
    with (
        BackgroundServer(create_fusion_app(urls, settings)) as fusion,
        httpx.Client(base_url=fusion.url, timeout=REQUEST_S) as c,
    ):
        eventually(lambda: c.get("fusion/status").json()["fused_frames"] > 150, "150 fused frames")
        assert c.get("fusion/status").json()["camera_moved"] == []


def test_every_405_of_the_fusion_service_allows_what_its_schema_declares() -> None:
    """The fusion service is a sensor service plus its own routes: for every path of its
    OpenAPI schema, a method it lacks is a 405 whose ``Allow`` is every declared method."""
    import re

    from fastapi.testclient import TestClient

    from tracking.services.fusion_service import create_fusion_app

    verbs = ("get", "put", "post", "delete", "patch")
    # Not started (no lifespan): routing alone answers a 405.
    client = TestClient(create_fusion_app(["http://127.0.0.1:9/"]))
    paths = client.get("/openapi.json").json()["paths"]
    assert len(paths) >= 15
    for template, operations in paths.items():
        declared = sorted(m.upper() for m in operations if m in verbs)
        missing = next(m for m in reversed(verbs) if m not in operations)
        url = re.sub(r"\{[^}]+\}", "1", template)
        r = client.request(missing.upper(), url)
        assert r.status_code == 405, (missing, url, r.status_code)
        assert r.headers["allow"].split(", ") == declared, (url, r.headers["allow"])


def test_an_unknown_fusion_step_is_refused() -> None:
    with pytest.raises(ValidationError, match="fusion_step must be one of"):
        FusionSettings(fusion_step="gpu")


def test_on_the_loop_a_fused_frame_is_published_before_anything_queued_during_its_step() -> None:
    """With the step on the event loop, nothing that became ready while it fused (a sensor
    frame's arrival, a reader's request) runs before the fused frame is published: it would
    sit on that frame's path."""
    import asyncio

    from tracking.services.fusion_service import FusionSource
    from tracking.services.json_repr import frame_arrays_from_json, frame_to_json

    rec = simulate_preset("two-sensors", seconds=3, seed=11, angle_deg=90)
    source = FusionSource(["http://127.0.0.1:9/"], FusionSettings())
    source.use(truth_extrinsics(rec))
    order: list[str] = []
    fuse_step = source._fuse_step

    def step_queueing_a_callback(*args: object) -> SensorFrame:
        asyncio.get_running_loop().call_soon(order.append, "queued during the step")
        return fuse_step(*args)  # type: ignore[arg-type]

    source._fuse_step = step_queueing_a_callback  # type: ignore[method-assign,assignment]

    async def main() -> None:
        now = time.time_ns()
        for sid, stream in rec.streams.items():
            for i in range(stream.n_frames):
                arrays = frame_arrays_from_json(frame_to_json(stream.frame(i)))
                # The recording's frames moved to the last three seconds of this clock.
                t_ref = arrays.timestamp_ns - stream.timestamp_ns[-1] + now - 50_000_000
                source._on_frame(sid, arrays, int(t_ref))
        published = asyncio.Event()

        def push(frame: SensorFrame) -> None:
            order.append("published")
            published.set()

        # No sensor answers at that address: the poller keeps retrying, the frames are in.
        fusing = asyncio.create_task(source.run(push))
        await published.wait()
        fusing.cancel()
        with pytest.raises(asyncio.CancelledError):
            await fusing

    asyncio.run(main())
    assert order[:2] == ["published", "queued during the step"], order
