"""The fusion service's poller against real services on loopback: healthy, dead and back,
slow, malformed, oversized, out of order, and a clock that jumps."""

from __future__ import annotations

import asyncio
import json
import threading
import time
from collections.abc import Callable
from typing import Any

import httpx
import pytest
from fastapi import FastAPI, Response
from fastapi.responses import StreamingResponse

from tests.conftest import shared_data
from tests.waiting import REQUEST_S, eventually_async
from tracking.body import SensorFrame
from tracking.services.json_repr import FrameArrays, frame_to_json
from tracking.services.poller import SensorPoller
from tracking.services.sensor_app import NDJSON, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import ReplaySource
from tracking.sources import read_ntu

Nodes = list[Any]
Until = Callable[[Nodes], bool]


def poll_apps(
    apps: list[FastAPI], until: Until, what: str, **kw: Any
) -> tuple[list[tuple[str, FrameArrays, int]], Nodes]:
    """Serve ``apps`` on loopback and poll them all until ``until(nodes)`` holds (the poller's
    node for each app, in order): what the poller passed on, and the nodes."""
    servers = [BackgroundServer(a).start() for a in apps]
    try:
        _, got, nodes = asyncio.run(poll_for([s.url for s in servers], until, what, **kw))
    finally:
        for s in servers:
            s.stop()
    return got, nodes


def replay_app(name: str = "S001C001P001R001A011.skeleton") -> FastAPI:
    rec = read_ntu(shared_data("ntu-rgbd") / name)
    return create_sensor_app(ReplaySource(rec, next(iter(rec.streams))))


def node_app(sensor_id: str) -> FastAPI:
    """A real HTTP service with a sensor service's description and clock resources only."""
    app = FastAPI()

    @app.get("/")
    def describe() -> dict[str, Any]:
        return {"sensor_id": sensor_id}

    @app.get("/clock")
    def clock() -> dict[str, int]:
        now = time.time_ns()
        return {"receive_ns": now, "send_ns": now}

    return app


def misbehaving_app(sensor_id: str, answer: Callable[[int], Response]) -> FastAPI:
    """A real HTTP service that speaks the protocol but answers frames with ``answer(n)``."""
    app = node_app(sensor_id)
    calls = {"n": 0}

    @app.get("/frames")
    async def since() -> Response:
        calls["n"] += 1
        await asyncio.sleep(0.03)
        return answer(calls["n"])

    return app


def good_frame(sensor_id: str, n: int, t_ns: int) -> Response:
    frame = SensorFrame(sensor_id=sensor_id, frame_number=n, timestamp_ns=t_ns)
    return Response(json.dumps([frame_to_json(frame)]), media_type="application/json")


def streaming_app(sensor_id: str, lines: Callable[[int], list[bytes]]) -> FastAPI:
    """A real HTTP service that streams JSON lines, the ``lines(n)`` of its n-th stream."""
    app = node_app(sensor_id)
    calls = {"n": 0}

    @app.get("/frames")
    async def since(stream: float = 0) -> Response:
        assert stream > 0, "the poller asks for streams"
        calls["n"] += 1

        async def body() -> Any:
            for line in lines(calls["n"]):
                await asyncio.sleep(0.02)
                yield line + b"\n"

        return StreamingResponse(body(), media_type=NDJSON)

    return app


def frame_line(sensor_id: str, n: int, t_ns: int) -> bytes:
    frame = SensorFrame(sensor_id=sensor_id, frame_number=n, timestamp_ns=t_ns)
    return json.dumps(frame_to_json(frame)).encode()


async def poll_for(
    urls: list[str], until: Until, what: str, **kw: Any
) -> tuple[SensorPoller, list[tuple[str, FrameArrays, int]], Nodes]:
    """Poll ``urls`` until ``until`` holds for their nodes (in the order of ``urls``): the
    poller, what it passed on, and the nodes."""
    got: list[tuple[str, FrameArrays, int]] = []
    async with httpx.AsyncClient() as client:
        poller = SensorPoller(urls, lambda s, f, t: got.append((s, f, t)), client=client, **kw)
        by_url = {n.url: n for n in poller.nodes.values()}
        nodes = [by_url[u] for u in urls]
        task = asyncio.create_task(poller.run())
        try:
            await eventually_async(lambda: task.done() or until(nodes), what)
        finally:
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
    return poller, got, nodes


def test_polls_healthy_sensors_at_their_rate_with_offsets() -> None:
    started_ns = time.time_ns()
    with (
        BackgroundServer(replay_app()) as a,
        BackgroundServer(replay_app("S002C001P003R001A003.skeleton")) as b,
    ):
        # A generous request timeout: a slow answer on a busy machine is not an outage here.
        poller, got, _ = asyncio.run(
            poll_for(
                [a.url, b.url],
                lambda nodes: all(n.frames >= 30 and n.online for n in nodes),
                "30 frames from each sensor",
                timeout_s=REQUEST_S,
            )
        )
    per_sensor = {sid: [f for s, f, _ in got if s == sid] for sid in ("C001",)}
    assert len(per_sensor["C001"]) >= 60  # two services, both C001 ids: count all of them
    for node in poller.nodes.values():
        assert node.online and node.sensor_id == "C001"
        # Same machine: the clock offset is zero within what the NTP exchange can tell, half
        # its round trip (a busy machine has longer round trips, never a wrong bound).
        assert node.offset_ns is not None and node.offset_delay_ns is not None
        assert abs(node.offset_ns) <= node.offset_delay_ns / 2 + 1_000_000
        assert node.rejected == {}
        # The rate by the frames' capture timestamps: 30 Hz however late they were polled.
        assert node.to_dict()["fps"] == pytest.approx(30.0, rel=0.05)
    # Reference timestamps are of now (the replayed files' own times are years off).
    assert all(started_ns - 1e9 < t < time.time_ns() + 1e9 for _, _, t in got)


def test_dead_sensor_is_dropped_and_rejoins() -> None:
    """How fast it drops and rejoins is measured by ``ergotrack bench services``
    (``fault_recovery_s``); here: that it does, once, and frames flow again."""

    async def scenario() -> dict[str, Any]:
        app = replay_app()
        srv = BackgroundServer(app).start()
        port = srv.port
        async with httpx.AsyncClient() as client:
            # A refused connection marks it offline at once; a generous request timeout keeps
            # a slow answer on a busy machine from counting as an outage too.
            poller = SensorPoller(
                [srv.url], lambda s, f, t: None, client=client, timeout_s=REQUEST_S
            )
            node = next(iter(poller.nodes.values()))
            task = asyncio.create_task(poller.run())
            try:
                await eventually_async(lambda: node.online and node.frames > 5, "frames flowing")
                srv.stop()
                await eventually_async(lambda: not node.online, "the dead sensor dropped")
                frames_dead = node.frames
                srv2 = BackgroundServer(replay_app(), port=port).start()
                try:
                    await eventually_async(lambda: node.online, "the sensor back online")
                    await eventually_async(
                        lambda: node.frames > frames_dead + 5, "frames flowing again"
                    )
                finally:
                    srv2.stop()
            finally:
                task.cancel()
                with pytest.raises(asyncio.CancelledError):
                    await task
        return node.went_offline

    assert asyncio.run(scenario()) == 1


def test_misbehaving_sensors_are_rejected_and_stall_nobody() -> None:
    t0 = time.time_ns()

    def malformed(n: int) -> Response:
        return (
            Response(b"{not json", media_type="application/json")
            if n % 2
            else good_frame("bad", n, t0 + n * 33_333_333)
        )

    def oversized(n: int) -> Response:
        return Response(b"[" + b"0," * 800_000 + b"0]", media_type="application/json")

    def backwards(n: int) -> Response:
        return good_frame("old", 100 - n, t0)

    def jumping(n: int) -> Response:
        jump = 5_000_000_000 if n > 10 else 0
        return good_frame("jump", n, t0 + n * 33_333_333 + jump)

    # The slow sensor answers only when the test is over: longer than any timeout.
    released = threading.Event()
    slow = FastAPI()

    @slow.get("/")
    async def describe() -> dict[str, str]:
        while not released.is_set():
            await asyncio.sleep(0.05)
        return {"sensor_id": "slow"}

    apps = [
        misbehaving_app("bad", malformed),
        misbehaving_app("big", oversized),
        misbehaving_app("old", backwards),
        misbehaving_app("jump", jumping),
        slow,
        replay_app(),
    ]

    def seen_everything(nodes: Nodes) -> bool:
        bad, big, old, jump, slow_node, healthy = nodes
        return (
            bad.rejected["malformed"] > 3
            and bad.frames > 3
            and big.rejected["oversized"] > 3
            and old.rejected["out_of_order"] > 3
            and jump.frames > 10
            and slow_node.errors >= 1
            and healthy.frames >= 45
        )

    try:
        # A request timeout of 5 s: the slow one never answers in time, the others always do,
        # however busy the machine.
        got, nodes = poll_apps(apps, seen_everything, "every fault seen", timeout_s=5.0)
    finally:
        released.set()
    _, big, old, jump, slow_node, healthy = nodes
    assert big.frames == 0
    assert old.frames == 1
    assert jump.rejected["clock_jump"] == 1
    assert not slow_node.online
    # The healthy sensor went on being polled (45 frames) while the slow one hung.
    assert healthy.online and healthy.rejected == {}
    accepted = {s for s, _, _ in got}
    assert "big" not in accepted and "C001" in accepted


def test_bad_configuration() -> None:
    from tracking.errors import ValidationError

    async def make(urls: list[str]) -> None:
        async with httpx.AsyncClient() as client:
            SensorPoller(urls, lambda *a: None, client=client)

    with pytest.raises(ValidationError, match="no sensor URLs"):
        asyncio.run(make([]))
    with pytest.raises(ValidationError, match="repeat"):
        asyncio.run(make(["http://a:1/", "http://a:1"]))


def test_misbehaving_streams_are_rejected_line_by_line() -> None:
    t0 = time.time_ns()

    def mixed(n: int) -> list[bytes]:
        # Per stream: a good frame, a broken line, another good one, one from the past.
        k = 3 * n
        return [
            frame_line("mixed", k, t0 + k * 33_333_333),
            b"{not json",
            b"",  # a heartbeat is no frame and no error
            frame_line("mixed", k + 1, t0 + (k + 1) * 33_333_333),
            frame_line("mixed", k - 5, t0),
        ]

    def big(n: int) -> list[bytes]:
        return [frame_line("big", n, t0 + n * 33_333_333), b"[" + b"0," * 600_000 + b"0]"]

    def jumping(n: int) -> list[bytes]:
        return [
            frame_line("jump", k, t0 + k * 33_333_333 + (5_000_000_000 if k > 10 else 0))
            for k in range(4 * n, 4 * n + 4)
        ]

    apps = [
        streaming_app("mixed", mixed),
        streaming_app("big", big),
        streaming_app("jump", jumping),
        replay_app(),
    ]

    def seen_everything(nodes: Nodes) -> bool:
        mixed_node, big_node, jump, healthy = nodes
        return (
            mixed_node.rejected["malformed"] > 3
            and mixed_node.rejected["out_of_order"] > 3
            and mixed_node.frames > 6
            and big_node.rejected["oversized"] > 3
            and big_node.frames > 3
            and jump.frames > 10
            and healthy.frames >= 45
        )

    got, nodes = poll_apps(apps, seen_everything, "every fault seen", timeout_s=REQUEST_S)
    mixed_node, big_node, jump, _ = nodes
    assert jump.rejected["clock_jump"] == 1
    assert all(n.online for n in (mixed_node, big_node, jump))
    # Every frame passed on has increasing numbers per sensor.
    for sid in ("mixed", "big", "jump"):
        numbers = [f.frame_number for s, f, _ in got if s == sid]
        assert numbers == sorted(set(numbers)), sid


def test_a_slow_resync_does_not_replace_a_good_clock_offset() -> None:
    """The clock filter keeps the shortest round trip of the last syncs: a resync whose every
    exchange is held up on the way in (a busy machine: the offset is off by half the hold)
    leaves the earlier, better estimate in place; a fresh sync (a new service) takes it."""
    app = node_app("kinect-1")
    hold = {"s": 0.0}

    @app.get("/slow-clock")
    async def slow_clock() -> dict[str, int]:
        await asyncio.sleep(hold["s"])  # the request waits before its receive stamp
        now = time.time_ns()
        return {"receive_ns": now, "send_ns": now}

    server = BackgroundServer(app).start()

    async def run() -> None:
        async with httpx.AsyncClient(timeout=REQUEST_S) as client:
            poller = SensorPoller([server.url], lambda *a: None, client=client, timeout_s=REQUEST_S)
            node = next(iter(poller.nodes.values()))
            node.url = server.url + "slow-"  # "slow-" + "clock" is the held clock
            good = await poller.sync_clock(node, fresh=True)
            assert (node.offset_ns, node.offset_delay_ns) == (good.offset_ns, good.delay_ns)
            hold["s"] = 0.4
            slow = await poller.sync_clock(node)
            assert slow.delay_ns >= 400_000_000, slow
            kept = good if good.delay_ns <= slow.delay_ns else slow
            assert (node.offset_ns, node.offset_delay_ns) == (kept.offset_ns, kept.delay_ns)
            assert len(node.clock_samples) == 2
            again = await poller.sync_clock(node, fresh=True)
            assert (node.offset_ns, node.offset_delay_ns) == (again.offset_ns, again.delay_ns)
            assert len(node.clock_samples) == 1

    try:
        asyncio.run(run())
    finally:
        server.stop()
