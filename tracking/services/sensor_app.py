"""One camera's RESTful tracking service (the paper's section 4.1), made by
:func:`create_sensor_app`.

Resources (``GET``; JSON by default, RDF Turtle for ``Accept: text/turtle`` or ``?format=turtle``,
written as N-Triples, the fast subset of Turtle, or prefixed with ``?pretty=true``):

=================================  ==========================================================
``/``                              service description: sensor, model, intrinsics, joints, clock
``/frames/latest``                 the latest body frame; ``?after=N&wait=S`` waits up to S s
                                   for a frame newer than N; ``ETag`` = frame number
``/frames?since=N&wait=S``         every buffered frame after N (catching up), oldest first,
                                   waiting up to S s for one
``/frames?since=N&stream=S``       the same, then every new frame as it is captured, for S s:
                                   ``application/x-ndjson``, one JSON frame a line; an empty
                                   line after 0.2 s without a frame says the service is alive
``/bodies``, ``/bodies/{id}``      the bodies of the latest frame and their status
``/floor``                         the latest floor plane
``/clock``                         receive and send instants on the service clock (NTP-style)
``/status``                        running, frames served and rejected, source errors;
                                   ``?through=N``: also the frames served up to frame N
``/views/{depth,color}``           camera images, where the source has them
=================================  ==========================================================

Control (``POST /control/start``, ``POST /control/stop``, ``PUT /control/config``) needs
``Authorization: Bearer <token>``; reading is open unless ``open_read`` is off (a closed
service: every resource needs the token). Tokens are compared in constant time
(:mod:`~tracking.services.keys`).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import time
from collections import deque
from collections.abc import AsyncIterator, Callable
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
from fastapi import Depends, FastAPI, Header, HTTPException, Query, Request, Response
from fastapi.responses import JSONResponse, StreamingResponse
from pydantic import BaseModel, Field

from tracking.body import JOINT_NAMES, SensorFrame
from tracking.errors import ValidationError
from tracking.services.buffer import FrameBuffer
from tracking.services.json_repr import frame_to_json
from tracking.services.keys import bearer_matches
from tracking.services.loop_watch import LoopWatch
from tracking.services.refusals import Refusal, install_refusals
from tracking.services.sources import FrameSource
from tracking.services.turtle_repr import frame_graph

TURTLE = "text/turtle; charset=utf-8"
NDJSON = "application/x-ndjson"
MAX_WAIT_S = 5.0
#: Longest a ``stream`` request stays open (a server shutting down waits for open streams).
MAX_STREAM_S = 10.0
#: A stream without a frame for this long gets an empty line (the service is alive).
HEARTBEAT_S = 0.2


@dataclass(frozen=True)
class ServiceSettings:
    """``token``: the bearer token for control (None: control is disabled); ``open_read``:
    whether reading needs the token too; ``buffer_frames``: frames kept for catching up."""

    token: str | None = None
    open_read: bool = True
    buffer_frames: int = 300
    autostart: bool = True

    def __post_init__(self) -> None:
        if not self.open_read and not self.token:
            raise ValidationError("a closed service needs a token: nobody could read it")


#: Sent with a 401, as RFC 6750 asks: the client should retry with a bearer token.
CHALLENGE = {"WWW-Authenticate": 'Bearer realm="ergotrack"'}


@dataclass(frozen=True)
class Guards:
    """The dependencies that guard a service's routes: ``read`` (every resource of a closed
    service) and ``control`` (starting, stopping, configuring, registering)."""

    read: list[Any]
    control: list[Any]


def guards(settings: ServiceSettings) -> Guards:
    """Bearer-token guards for ``settings`` (constant-time comparison)."""

    # Dependencies are ``async``: a plain ``def`` one costs a worker-thread hop per request.
    async def require_read(authorization: Annotated[str | None, Header()] = None) -> None:
        if not settings.open_read and not bearer_matches(authorization, settings.token):
            raise HTTPException(
                401,
                "reading this service needs 'Authorization: Bearer <token>'"
                + (" (the token sent is wrong)" if authorization else ""),
                headers=CHALLENGE,
            )

    async def require_control(authorization: Annotated[str | None, Header()] = None) -> None:
        if settings.token is None:
            raise Refusal(
                403,
                "control_disabled",
                "control is disabled: the service was started without a token",
            )
        if not bearer_matches(authorization, settings.token):
            raise HTTPException(
                401,
                "control needs 'Authorization: Bearer <token>'"
                + (" (the token sent is wrong)" if authorization else ""),
                headers=CHALLENGE,
            )

    return Guards(read=[Depends(require_read)], control=[Depends(require_control)])


class ConfigUpdate(BaseModel):
    speed: float | None = Field(default=None, gt=0, le=100)
    loop: bool | None = None


def lag_percentiles(lags_ns: deque[int]) -> dict[str, float] | None:
    """Median and 99th percentile (ms) of recorded lags; ``None`` before the first."""
    if not lags_ns:
        return None
    p50, p99 = np.percentile(np.fromiter(lags_ns, dtype=np.float64), [50, 99]) / 1e6
    return {"p50": round(float(p50), 3), "p99": round(float(p99), 3)}


def _wants_turtle(request: Request, fmt: str | None) -> bool:
    if fmt is not None:
        if fmt not in ("json", "turtle"):
            raise HTTPException(400, f"format must be 'json' or 'turtle', got {fmt!r}")
        return fmt == "turtle"
    return "text/turtle" in request.headers.get("accept", "")


class _Service:
    def __init__(self, source: FrameSource, settings: ServiceSettings) -> None:
        self.source = source
        self.settings = settings
        self.buffer = FrameBuffer(settings.buffer_frames)
        self.task: asyncio.Task[None] | None = None
        self.errors: list[str] = []
        self.started_ns = time.time_ns()
        #: Capture to served (ns, the service's clock) of the last frames written to streams.
        self.served_lag_ns: deque[int] = deque(maxlen=300)

    def start(self) -> bool:
        if self.task is not None and not self.task.done():
            return False
        self.task = asyncio.get_running_loop().create_task(self._run())
        return True

    async def _run(self) -> None:
        try:
            await self.source.run(self.buffer.push)
        except asyncio.CancelledError:
            raise
        except Exception as exc:  # a failing source is reported, the service stays up
            self.errors.append(f"{type(exc).__name__}: {exc}")

    async def stop(self) -> bool:
        if self.task is None or self.task.done():
            return False
        self.task.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await self.task
        return True

    @property
    def running(self) -> bool:
        return self.task is not None and not self.task.done()


def create_sensor_app(source: FrameSource, settings: ServiceSettings | None = None) -> FastAPI:
    """The FastAPI app serving ``source``; the source starts with the app (``autostart``)."""
    settings = settings or ServiceSettings()
    service = _Service(source, settings)

    watch = LoopWatch()

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        watching = asyncio.get_running_loop().create_task(watch.run())
        if settings.autostart:
            service.start()
        yield
        await service.stop()
        watching.cancel()
        with contextlib.suppress(asyncio.CancelledError):
            await watching

    app = FastAPI(
        title=f"ergotrack sensor service {source.info.sensor_id}",
        description="One Kinect v2 camera's skeletons, floor plane and clock (JSON and RDF).",
        lifespan=lifespan,
    )
    app.state.service = service
    install_refusals(app)

    guard = guards(settings)
    read = guard.read

    def base(request: Request) -> str:
        return str(request.base_url)

    # Serialising is the expensive part of a poll: the latest frame's encodings are kept, so
    # every poller of the same frame shares one.
    cache: dict[tuple[int, str], bytes] = {}

    def encode(frame: SensorFrame, kind: str, base_url: str) -> bytes:
        key = (frame.frame_number, kind)
        hit = cache.get(key)
        if hit is None:
            if kind == "json":
                hit = json.dumps(frame_to_json(frame)).encode()
            else:
                # N-Triples is a subset of Turtle and rdflib writes it about ten times faster
                # than pretty Turtle; ``?pretty=true`` asks for the prefixed form.
                hit = (
                    frame_graph(frame, base_url)
                    .serialize(format="turtle" if kind == "pretty" else "nt")
                    .encode()
                )
            if len(cache) > 64:
                cache.clear()
            cache[key] = hit
        return hit

    def render(
        request: Request,
        fmt: str | None,
        frames: list[SensorFrame],
        one: bool,
        pretty: bool = False,
    ) -> Response:
        if _wants_turtle(request, fmt):
            if not frames:
                return Response(status_code=204)
            kind = "pretty" if pretty else "turtle"
            body = b"\n".join(encode(f, kind, base(request)) for f in frames)
            return Response(body, media_type=TURTLE, headers=_etag(frames))
        parts = [encode(f, "json", base(request)) for f in frames]
        body = parts[0] if one else b"[" + b",".join(parts) + b"]"
        return Response(body, media_type="application/json", headers=_etag(frames))

    def _etag(frames: list[SensorFrame]) -> dict[str, str]:
        return {"ETag": f'"{frames[-1].frame_number}"'} if frames else {}

    @app.get("/", dependencies=read)
    def describe(request: Request) -> dict[str, Any]:
        info = source.info
        latest = service.buffer.latest
        return {
            "sensor_id": info.sensor_id,
            "model": info.model,
            "intrinsics": {"fov_deg": list(info.fov_deg), "range_m": list(info.range_m)},
            "fps": info.fps,
            "frame": "camera space: metres, right-handed, +x sensor's left, +y up, +z forward",
            "joints": list(JOINT_NAMES),
            "clock": {
                "source": type(source).__name__,
                "now_ns": source.clock(),
                "latest_frame_ns": None if latest is None else latest.timestamp_ns,
                "latest_frame_number": None if latest is None else latest.frame_number,
            },
            "links": {
                k: f"{base(request)}{v}"
                for k, v in {
                    "latest": "frames/latest",
                    "since": "frames?since=0",
                    "bodies": "bodies",
                    "floor": "floor",
                    "clock": "clock",
                    "status": "status",
                }.items()
            },
        }

    @app.get("/frames/latest", dependencies=read)
    async def latest(
        request: Request,
        after: Annotated[int | None, Query(description="wait for a frame newer than this")] = None,
        wait: Annotated[float, Query(ge=0, le=MAX_WAIT_S)] = 0.0,
        fmt: Annotated[str | None, Query(alias="format")] = None,
        if_none_match: Annotated[str | None, Header()] = None,
        pretty: bool = False,
    ) -> Response:
        frame = service.buffer.latest
        if after is not None and wait > 0:
            frame = await service.buffer.wait_newer(after, wait) or frame
        if frame is None:
            raise Refusal(404, "no_frame_yet", "no frame yet: the source has not delivered one")
        if after is not None and frame.frame_number <= after:
            return Response(status_code=304, headers=_etag([frame]))
        if if_none_match is not None and if_none_match.strip('W/"') == str(frame.frame_number):
            return Response(status_code=304, headers=_etag([frame]))
        return render(request, fmt, [frame], one=True, pretty=pretty)

    @app.get("/frames", dependencies=read)
    async def frames_since(
        request: Request,
        since: Annotated[int, Query(description="frames after this frame number")] = -1,
        limit: Annotated[int, Query(ge=1, le=1000)] = 300,
        wait: Annotated[float, Query(ge=0, le=MAX_WAIT_S)] = 0.0,
        stream: Annotated[
            float, Query(ge=0, le=MAX_STREAM_S, description="stream new frames for S seconds")
        ] = 0.0,
        fmt: Annotated[str | None, Query(alias="format")] = None,
        pretty: bool = False,
    ) -> Response:
        if stream > 0:
            if _wants_turtle(request, fmt):
                raise HTTPException(406, "streams are JSON lines only: drop format=turtle")
            return StreamingResponse(
                stream_since(since, limit, stream, base(request)), media_type=NDJSON
            )
        if wait > 0:
            await service.buffer.wait_newer(since, wait)
        return render(request, fmt, service.buffer.since(since, limit), one=False, pretty=pretty)

    async def stream_since(
        since: int, limit: int, seconds: float, base_url: str
    ) -> AsyncIterator[bytes]:
        """Every frame after ``since`` as a JSON line, as each is captured, for ``seconds``.

        One request carries every frame of the stream: a poller pays for a request every few
        seconds, not for every frame (a request costs far more than a frame's bytes)."""
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        last = since
        while True:
            frames = service.buffer.since(last, limit)
            if frames:
                last = frames[-1].frame_number
                chunk = b"".join(encode(f, "json", base_url) + b"\n" for f in frames)
                now = source.clock()
                service.served_lag_ns.extend(now - f.timestamp_ns for f in frames)
                yield chunk
            remaining = end - loop.time()
            if remaining <= 0:
                return
            if await service.buffer.wait_newer(last, min(HEARTBEAT_S, remaining)) is None:
                yield b"\n"

    def latest_or_404() -> SensorFrame:
        frame = service.buffer.latest
        if frame is None:
            raise Refusal(404, "no_frame_yet", "no frame yet: the source has not delivered one")
        return frame

    def body_status(frame: SensorFrame) -> list[dict[str, Any]]:
        return [
            {
                "tracking_id": b.tracking_id,
                "tracking_id_str": str(b.tracking_id),
                "tracked_joints": int(b.tracked.sum()),
                "href": f"bodies/{b.tracking_id}",
            }
            for b in frame.bodies
        ]

    @app.get("/bodies", dependencies=read)
    def bodies() -> dict[str, Any]:
        frame = latest_or_404()
        return {
            "frame_number": frame.frame_number,
            "timestamp_ns": frame.timestamp_ns,
            "bodies": body_status(frame),
        }

    @app.get("/bodies/{tracking_id}", dependencies=read)
    def body(
        request: Request,
        tracking_id: int,
        fmt: Annotated[str | None, Query(alias="format")] = None,
    ) -> Response:
        frame = latest_or_404()
        found = frame.body(tracking_id)
        if found is None:
            raise HTTPException(
                404,
                f"no body {tracking_id} in frame {frame.frame_number}; "
                f"it has {[b.tracking_id for b in frame.bodies]}",
            )
        only = SensorFrame(
            frame.sensor_id, frame.frame_number, frame.timestamp_ns, (found,), frame.floor_plane
        )
        return render(request, fmt, [only], one=True)

    @app.get("/floor", dependencies=read)
    def floor() -> dict[str, Any]:
        frame = latest_or_404()
        plane = frame.floor_plane
        return {
            "frame_number": frame.frame_number,
            "timestamp_ns": frame.timestamp_ns,
            "floor_plane": None if bool(np.isnan(plane).any()) else plane.tolist(),
        }

    @app.get("/clock", dependencies=read)
    def clock() -> dict[str, int]:
        received = source.clock()
        return {"receive_ns": received, "send_ns": source.clock()}

    @app.get("/status", dependencies=read)
    async def status(
        through: Annotated[
            int | None, Query(description="also count the frames pushed up to this one")
        ] = None,
    ) -> dict[str, Any]:
        return {
            "sensor_id": source.info.sensor_id,
            "running": service.running,
            "frames_pushed": service.buffer.pushed,
            "frames_pushed_through": None
            if through is None
            else service.buffer.pushed_through(through),
            "frames_rejected": service.buffer.rejected,
            "source_errors": service.errors[-20:],
            "uptime_s": (time.time_ns() - service.started_ns) / 1e9,
            # Capture to the frame's line being handed to the server (the last 300 streamed).
            "served_ms": lag_percentiles(service.served_lag_ns),
            # What held this process's event loop up (timer lateness, garbage collection).
            "loop": watch.summary(),
        }

    @app.get("/views/{view}", dependencies=read)
    def views(view: str) -> Response:
        render_view: Callable[[str], bytes] | None = getattr(source, "render_view", None)
        if view not in ("depth", "color"):
            raise HTTPException(404, f"views are 'depth' and 'color', not {view!r}")
        if render_view is None:
            raise HTTPException(404, f"this source ({type(source).__name__}) has no camera images")
        return Response(render_view(view), media_type="image/png")

    control = guard.control

    @app.post("/control/start", dependencies=control)
    async def start() -> dict[str, Any]:
        return {"started": service.start(), "running": service.running}

    @app.post("/control/stop", dependencies=control)
    async def stop() -> dict[str, Any]:
        return {"stopped": await service.stop(), "running": service.running}

    @app.put("/control/config", dependencies=control)
    def config(update: ConfigUpdate) -> JSONResponse:
        changed = {}
        for key, value in update.model_dump(exclude_none=True).items():
            if not hasattr(source, key):
                raise HTTPException(
                    422, f"this source ({type(source).__name__}) has no setting {key!r}"
                )
            setattr(source, key, value)
            changed[key] = value
        return JSONResponse({"changed": changed})

    return app
