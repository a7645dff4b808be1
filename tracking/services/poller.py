"""Poll sensor services concurrently and keep every node's clock offset (the fusion
service's input side; the paper's sections 4.2 and 4.2.4).

One task per sensor: it reads the service description, estimates the node's clock offset
from NTP-style round trips on ``/clock`` (and again every ``resync_s``, beside the frames,
keeping the shortest round trip of the last eight syncs: RFC 5905's clock filter),
then reads ``/frames?since=N&stream=S``: every frame since the last, then each new one as it
is captured, one JSON line each, for ``stream_s`` seconds a request over a keep-alive
connection; a service that answers with a plain list instead (no streams) is long-polled
with ``wait`` as before. A node that stops answering (no line, not even the service's
heartbeat, for ``timeout_s``) is marked offline at once and retried every ``retry_s``; a slow
node stalls nobody else. Answers or lines that are malformed, oversized or out of order are
rejected, counted and logged, never passed on; a clock jump triggers a new offset estimate.
A service that refuses the token (401, 403) is offline, counted as ``unauthorized`` and
retried every ``retry_s``, like one that answers with any other error.

Frames reach ``on_frame`` as :class:`~tracking.services.json_repr.FrameArrays` (the fusion
engine takes arrays; a :class:`~tracking.body.Body` per body would cost more than fusing).
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
from collections import Counter, deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import httpx

from tracking.conventions import KINECT2_PERIOD_NS, NS_PER_S
from tracking.errors import ValidationError
from tracking.services.json_repr import FrameArrays, frame_arrays_from_json
from tracking.services.sensor_app import NDJSON
from tracking.sync import OffsetSample, best_offset, ntp_sample

log = logging.getLogger(__name__)

#: A frame whose timestamp disagrees with its frame number by more than this is a clock jump.
CLOCK_JUMP_NS = 250_000_000
#: Exchanges the clock filter keeps per node (RFC 5905, section 10: an eight-stage shift
#: register whose shortest round trip gives the offset). One resync with every round trip slow
#: (a busy machine) then cannot replace a good estimate with a bad one; over 8 resyncs of 10 s
#: a drift of 15 ppm moves the clock by about 1 ms.
CLOCK_FILTER_STAGES = 8
#: A node back within this many frames is read on from its last frame (a sensor service
#: buffers 300); one back later is read from its latest.
CATCH_UP_FRAMES = 150


@dataclass
class NodeStatus:
    """What the poller knows about one sensor service (shown by the fusion service's status)."""

    url: str
    sensor_id: str | None = None
    online: bool = False
    frames: int = 0
    last_frame_number: int = -1
    last_timestamp_ns: int | None = None
    offset_ns: int | None = None
    offset_delay_ns: int | None = None
    last_seen_ns: int | None = None
    rejected: Counter[str] = field(default_factory=Counter)
    errors: int = 0
    last_error: str | None = None
    went_offline: int = 0
    #: Capture timestamps (sensor clock) of the last frames, for the frame rate.
    recent_ns: deque[int] = field(default_factory=lambda: deque(maxlen=31))
    #: The best exchange of each of the last clock syncs (the clock filter's register).
    clock_samples: deque[OffsetSample] = field(
        default_factory=lambda: deque(maxlen=CLOCK_FILTER_STAGES)
    )

    @property
    def fps(self) -> float | None:
        """Frames per second over the last 30 frames (by their capture timestamps)."""
        if len(self.recent_ns) < 2 or self.recent_ns[-1] <= self.recent_ns[0]:
            return None
        return (len(self.recent_ns) - 1) * NS_PER_S / (self.recent_ns[-1] - self.recent_ns[0])

    def to_dict(self) -> dict[str, Any]:
        return {
            "url": self.url,
            "sensor_id": self.sensor_id,
            "online": self.online,
            "frames": self.frames,
            "fps": None if self.fps is None else round(self.fps, 2),
            "last_frame_number": self.last_frame_number,
            "offset_ms": None if self.offset_ns is None else self.offset_ns / 1e6,
            "offset_error_bound_ms": None
            if self.offset_delay_ns is None
            else self.offset_delay_ns / 2e6,
            "last_seen_s_ago": None
            if self.last_seen_ns is None
            else (time.time_ns() - self.last_seen_ns) / 1e9,
            "rejected": dict(self.rejected),
            "errors": self.errors,
            "last_error": self.last_error,
            "went_offline": self.went_offline,
        }


#: ``on_frame(sensor_id, frame, reference_timestamp_ns)`` receives every accepted frame.
FrameHandler = Callable[[str, FrameArrays, int], object]


class SensorPoller:
    """Poll ``urls`` with ``client`` (an ``httpx.AsyncClient`` passed in) until cancelled."""

    def __init__(
        self,
        urls: list[str],
        on_frame: FrameHandler,
        *,
        client: httpx.AsyncClient,
        timeout_s: float = 0.5,
        wait_s: float = 0.2,
        retry_s: float = 0.2,
        resync_s: float = 10.0,
        max_bytes: int = 1_000_000,
        clock_samples: int = 5,
        stream_s: float = 5.0,
    ) -> None:
        if not urls:
            raise ValidationError("no sensor URLs given")
        norm = [u if u.endswith("/") else u + "/" for u in urls]
        if len(set(norm)) != len(norm):
            raise ValidationError(f"sensor URLs repeat: {urls}")
        self.nodes = {u: NodeStatus(url=u) for u in norm}
        self.on_frame = on_frame
        self.client = client
        self.timeout_s = timeout_s
        self.wait_s = wait_s
        self.retry_s = retry_s
        self.resync_s = resync_s
        self.max_bytes = max_bytes
        self.clock_samples = clock_samples
        self.stream_s = stream_s
        self._resyncs: dict[str, asyncio.Task[None]] = {}

    async def run(self) -> None:
        try:
            await asyncio.gather(*(self._node(n) for n in self.nodes.values()))
        finally:
            for task in self._resyncs.values():
                task.cancel()

    async def _get(self, node: NodeStatus, path: str, **params: Any) -> httpx.Response:
        timeout = self.timeout_s + float(params.get("wait", 0))
        async with self.client.stream(
            "GET", node.url + path, params=params, timeout=timeout
        ) as response:
            declared = response.headers.get("content-length")
            if declared is not None and int(declared) > self.max_bytes:
                raise _Rejected("oversized", f"{declared} bytes announced")
            body = b""
            async for chunk in response.aiter_bytes():
                body += chunk
                if len(body) > self.max_bytes:
                    raise _Rejected("oversized", f"more than {self.max_bytes} bytes")
            response._content = body  # keep the body we read for .json()/.text
            return response

    async def sync_clock(self, node: NodeStatus, *, fresh: bool = False) -> OffsetSample:
        """Estimate the node's clock offset from ``clock_samples`` round trips, then take the
        shortest round trip of this and the last syncs (:data:`CLOCK_FILTER_STAGES`) as the
        node's offset; ``fresh`` forgets the earlier syncs (a new service, a clock jump).
        Returns this sync's own shortest exchange."""
        samples = []
        for _ in range(self.clock_samples):
            t0 = time.time_ns()
            r = await self._get(node, "clock")
            t3 = time.time_ns()
            data = _json(r)
            samples.append(ntp_sample(t0, int(data["receive_ns"]), int(data["send_ns"]), t3))
        best = best_offset(samples)
        if fresh:
            node.clock_samples.clear()
        node.clock_samples.append(best)
        kept = best_offset(list(node.clock_samples))
        node.offset_ns, node.offset_delay_ns = kept.offset_ns, kept.delay_ns
        return best

    async def _node(self, node: NodeStatus) -> None:
        while True:
            try:
                if node.sensor_id is None or not node.online:
                    desc = _json(await self._get(node, ""))
                    if not isinstance(desc, dict):
                        raise _Rejected("malformed", "the service description is not an object")
                    sid = desc.get("sensor_id")
                    if not isinstance(sid, str) or not sid:
                        raise _Rejected("malformed", "service description lacks sensor_id")
                    if node.sensor_id not in (None, sid):
                        log.warning("%s now serves %s instead of %s", node.url, sid, node.sensor_id)
                    clock = desc.get("clock")
                    latest = clock.get("latest_frame_number") if isinstance(clock, dict) else None
                    last = node.last_frame_number
                    if not isinstance(latest, int) or latest < 0:
                        start = -1
                    elif sid == node.sensor_id and 0 <= last <= latest < last + CATCH_UP_FRAMES:
                        # The same service after a short outage: catch up on what it served.
                        start = last
                    else:
                        # A new service, or one that restarted its frame counter: its latest.
                        start = latest - 1
                    node.sensor_id = sid
                    node.last_frame_number = start
                    if start != last:
                        node.last_timestamp_ns = None
                    node.recent_ns.clear()
                    # The same service back from a short outage keeps its clock's history.
                    await self.sync_clock(node, fresh=start != last)
                    node.online = True
                    synced = time.monotonic()
                await self._poll_once(node)
                if time.monotonic() - synced > self.resync_s:
                    # Beside the frames: a resync on the frames' path would hold them up.
                    self._resync_beside(node)
                    synced = time.monotonic()
            except asyncio.CancelledError:
                raise
            except _Rejected as exc:
                await self._rejected(node, exc)
                if exc.reason in ("http_error", "unauthorized"):
                    # The service answers, but not with frames: do not ask again at once.
                    if exc.reason == "unauthorized" and node.online:
                        node.online = False
                        node.went_offline += 1
                    await asyncio.sleep(self.retry_s)
            except (httpx.HTTPError, OSError, ValueError, KeyError, TypeError) as exc:
                node.errors += 1
                node.last_error = f"{type(exc).__name__}: {exc}"
                if node.online:
                    node.online = False
                    node.went_offline += 1
                    log.warning("%s is offline (%s)", node.url, node.last_error)
                await asyncio.sleep(self.retry_s)

    async def _rejected(self, node: NodeStatus, exc: _Rejected) -> None:
        node.rejected[exc.reason] += 1
        node.last_error = f"{exc.reason}: {exc.detail}"
        log.warning("%s: rejected answer (%s)", node.url, node.last_error)
        if exc.reason == "clock_jump":
            await self._safe_resync(node, fresh=True)

    async def _safe_resync(self, node: NodeStatus, *, fresh: bool = False) -> None:
        try:
            await self.sync_clock(node, fresh=fresh)
        except (httpx.HTTPError, OSError, ValueError, KeyError, _Rejected) as exc:
            node.last_error = f"resync failed: {exc}"

    def _resync_beside(self, node: NodeStatus) -> None:
        running = self._resyncs.get(node.url)
        if running is None or running.done():
            self._resyncs[node.url] = asyncio.get_running_loop().create_task(
                self._safe_resync(node)
            )

    async def _poll_once(self, node: NodeStatus) -> None:
        # Every frame since the last one, not just the latest: two frames arriving between
        # polls must both be fused.
        params: dict[str, Any] = {"since": node.last_frame_number, "limit": 30}
        if self.stream_s > 0:
            params["stream"] = self.stream_s
        else:
            params["wait"] = self.wait_s
        # The read timeout bounds the silence between two reads: a streaming service sends a
        # line (a frame or its heartbeat) every 0.2 s at most.
        timeout = httpx.Timeout(self.timeout_s + self.wait_s, read=self.timeout_s + self.wait_s)
        async with self.client.stream(
            "GET", node.url + "frames", params=params, timeout=timeout
        ) as response:
            if response.status_code in (204, 304, 404):
                return
            if response.status_code != 200:
                raise _http_error(response.status_code)
            if response.headers.get("content-type", "").startswith(NDJSON):
                await self._read_lines(node, response)
                return
            declared = response.headers.get("content-length")
            if declared is not None and int(declared) > self.max_bytes:
                raise _Rejected("oversized", f"{declared} bytes announced")
            body = bytearray()
            async for chunk in response.aiter_bytes():
                body += chunk
                if len(body) > self.max_bytes:
                    raise _Rejected("oversized", f"more than {self.max_bytes} bytes")
        data = _loads(bytes(body))
        if not isinstance(data, list):
            raise _Rejected("malformed", f"expected a list of frames, got {type(data).__name__}")
        for item in data:
            self._accept(node, item)

    async def _read_lines(self, node: NodeStatus, response: httpx.Response) -> None:
        """Take every frame line of a stream as it comes; a bad line is rejected and counted
        and the next one read (the lines keep their framing); an oversized one ends the
        stream (what follows it cannot be trusted)."""
        pending = bytearray()
        async for chunk in response.aiter_bytes():
            pending += chunk
            start = 0
            while (end := pending.find(b"\n", start)) >= 0:
                line = bytes(pending[start:end])
                start = end + 1
                if not line:
                    continue  # the service's heartbeat
                if len(line) > self.max_bytes:
                    raise _Rejected("oversized", f"a line of {len(line)} bytes")
                try:
                    self._accept(node, _loads(line))
                except _Rejected as exc:
                    await self._rejected(node, exc)
            del pending[:start]
            if len(pending) > self.max_bytes:
                raise _Rejected("oversized", f"a line of more than {self.max_bytes} bytes")

    def _accept(self, node: NodeStatus, item: Any) -> None:
        try:
            frame = frame_arrays_from_json(item)
        except (ValidationError, ValueError) as exc:
            raise _Rejected("malformed", str(exc)) from None
        if frame.sensor_id != node.sensor_id:
            raise _Rejected(
                "malformed", f"frame of {frame.sensor_id!r}, expected {node.sensor_id!r}"
            )
        if frame.frame_number <= node.last_frame_number:
            raise _Rejected(
                "out_of_order", f"frame {frame.frame_number} after {node.last_frame_number}"
            )
        if node.last_timestamp_ns is not None and node.last_frame_number >= 0:
            expected = (frame.frame_number - node.last_frame_number) * KINECT2_PERIOD_NS
            actual = frame.timestamp_ns - node.last_timestamp_ns
            if abs(actual - expected) > CLOCK_JUMP_NS + expected // 2:
                node.last_frame_number = frame.frame_number
                node.last_timestamp_ns = frame.timestamp_ns
                raise _Rejected("clock_jump", f"{(actual - expected) / NS_PER_S:+.3f} s")
        node.last_frame_number = frame.frame_number
        node.last_timestamp_ns = frame.timestamp_ns
        node.last_seen_ns = time.time_ns()
        node.frames += 1
        node.recent_ns.append(frame.timestamp_ns)
        assert node.offset_ns is not None and node.sensor_id is not None
        self.on_frame(node.sensor_id, frame, frame.timestamp_ns - node.offset_ns)


class _Rejected(Exception):
    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


def _loads(content: bytes) -> Any:
    try:
        return json.loads(content)
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise _Rejected("malformed", f"not JSON ({exc})") from None


def _http_error(status: int) -> _Rejected:
    if status in (401, 403):
        return _Rejected("unauthorized", f"status {status}: the sensor token is missing or wrong")
    return _Rejected("http_error", f"status {status}")


def _json(response: httpx.Response) -> Any:
    if response.status_code != 200:
        raise _http_error(response.status_code)
    return _loads(response.content)
