"""The fusion service's poller against real services on loopback: healthy, dead and back,
slow, malformed, oversized, out of order, and a clock that jumps."""

from __future__ import annotations

import asyncio
import json
import time
from collections.abc import Callable
from typing import Any

import httpx
import pytest
from fastapi import FastAPI, Response
from fastapi.responses import StreamingResponse

from tests.conftest import shared_data
from tracking.body import SensorFrame
from tracking.services.json_repr import FrameArrays, frame_to_json
from tracking.services.poller import SensorPoller
from tracking.services.sensor_app import NDJSON, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import ReplaySource
from tracking.sources import read_ntu


def poll_apps(
    apps: list[FastAPI], seconds: float
) -> tuple[list[tuple[str, FrameArrays, int]], list[Any]]:
    """Serve ``apps`` on loopback and poll them all for ``seconds``: what the poller passed
    on, and its node for each app, in order."""
    servers = [BackgroundServer(a).start() for a in apps]
    try:
        poller, got = asyncio.run(poll_for([s.url for s in servers], seconds))
    finally:
        for s in servers:
            s.stop()
    by_url = {n.url: n for n in poller.nodes.values()}
    return got, [by_url[s.url] for s in servers]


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
    urls: list[str], seconds: float, **kw: Any
) -> tuple[SensorPoller, list[tuple[str, FrameArrays, int]]]:
    got: list[tuple[str, FrameArrays, int]] = []
    async with httpx.AsyncClient() as client:
        poller = SensorPoller(urls, lambda s, f, t: got.append((s, f, t)), client=client, **kw)
        task = asyncio.create_task(poller.run())
        await asyncio.sleep(seconds)
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task
    return poller, got


def test_polls_healthy_sensors_at_their_rate_with_offsets() -> None:
    with (
        BackgroundServer(replay_app()) as a,
        BackgroundServer(replay_app("S002C001P003R001A003.skeleton")) as b,
    ):
        poller, got = asyncio.run(poll_for([a.url, b.url], 1.5))
    per_sensor = {sid: [f for s, f, _ in got if s == sid] for sid in ("C001",)}
    assert len(per_sensor["C001"]) >= 30  # two services, both C001 ids: count all of them
    for node in poller.nodes.values():
        assert node.online and node.sensor_id == "C001"
        assert node.offset_ns is not None and abs(node.offset_ns) < 5_000_000  # same machine
        assert node.rejected == {}
        assert node.frames >= 30
        assert node.to_dict()["fps"] == pytest.approx(30.0, rel=0.05)
    # Reference timestamps are recent.
    assert all(abs(t - time.time_ns()) < 3e9 for _, _, t in got)


def test_dead_sensor_is_dropped_and_rejoins_within_a_second() -> None:
    async def scenario() -> dict[str, Any]:
        app = replay_app()
        srv = BackgroundServer(app).start()
        port = srv.port
        got: list[float] = []
        async with httpx.AsyncClient() as client:
            poller = SensorPoller(
                [srv.url], lambda s, f, t: got.append(time.monotonic()), client=client
            )
            node = next(iter(poller.nodes.values()))
            task = asyncio.create_task(poller.run())
            await asyncio.sleep(0.8)
            assert node.online
            srv.stop()
            killed = time.monotonic()
            while node.online and time.monotonic() - killed < 3:
                await asyncio.sleep(0.02)
            dropped_after = time.monotonic() - killed
            srv2 = BackgroundServer(replay_app(), port=port).start()
            back = time.monotonic()
            while not node.online and time.monotonic() - back < 3:
                await asyncio.sleep(0.02)
            rejoined_after = time.monotonic() - back
            frames_before = node.frames
            await asyncio.sleep(0.5)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            srv2.stop()
        return {
            "dropped": dropped_after,
            "rejoined": rejoined_after,
            "went_offline": node.went_offline,
            "more_frames": node.frames - frames_before,
        }

    r = asyncio.run(scenario())
    assert r["dropped"] < 1.0
    assert r["rejoined"] < 1.0
    assert r["went_offline"] == 1
    assert r["more_frames"] > 5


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

    slow = FastAPI()

    @slow.get("/")
    async def describe() -> dict[str, str]:
        await asyncio.sleep(3)
        return {"sensor_id": "slow"}

    apps = [
        misbehaving_app("bad", malformed),
        misbehaving_app("big", oversized),
        misbehaving_app("old", backwards),
        misbehaving_app("jump", jumping),
        slow,
        replay_app(),
    ]
    got, nodes = poll_apps(apps, 2.0)
    bad, big, old, jump, slow_node, healthy = nodes
    assert bad.rejected["malformed"] > 3 and bad.frames > 3
    assert big.rejected["oversized"] > 3 and big.frames == 0
    assert old.rejected["out_of_order"] > 3 and old.frames == 1
    assert jump.rejected["clock_jump"] == 1 and jump.frames > 10
    assert not slow_node.online and slow_node.errors >= 1
    # The healthy sensor kept its 30 Hz despite the others.
    assert healthy.frames >= 45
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
    got, nodes = poll_apps(apps, 2.0)
    mixed_node, big_node, jump, healthy = nodes
    assert mixed_node.rejected["malformed"] > 3 and mixed_node.rejected["out_of_order"] > 3
    assert mixed_node.frames > 6
    assert big_node.rejected["oversized"] > 3 and big_node.frames > 3
    assert jump.rejected["clock_jump"] == 1 and jump.frames > 10
    assert all(n.online for n in (mixed_node, big_node, jump))
    assert healthy.frames >= 45
    # Every frame passed on has increasing numbers per sensor.
    for sid in ("mixed", "big", "jump"):
        numbers = [f.frame_number for s, f, _ in got if s == sid]
        assert numbers == sorted(set(numbers)), sid
