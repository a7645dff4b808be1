"""``create_app(settings)``: the workshop web app, its database brought up to date first."""

from __future__ import annotations

import contextlib
from collections.abc import AsyncIterator

from fastapi import APIRouter, FastAPI, Request
from fastapi.responses import HTMLResponse, Response
from fastapi.staticfiles import StaticFiles
from sqlalchemy.engine import Engine
from sqlmodel import func, select
from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from web import db
from web.assessments import pages as assessment_pages
from web.assessments import router as assessment_api
from web.audit import router as audit
from web.auth import router as auth
from web.auth.throttle import LoginThrottle
from web.body_limit import BodyLimits
from web.compare import pages as compare_pages
from web.compare import router as compare_api
from web.deps import LOGGED_IN, SessionDep
from web.errors import install_error_handlers
from web.i18n import pages as i18n_pages
from web.live import pages as live_pages
from web.live import router as live_api
from web.live.recorder import LiveRecorder
from web.pages import make_templates, render
from web.populations import router as populations
from web.populations import service as population_service
from web.resources import static_dir
from web.rig import pages as rig_pages
from web.rig import router as rig_api
from web.rig.link import FusionLink, HttpFusionLink
from web.sessions import pages as session_pages
from web.sessions import router as session_api
from web.sessions.models import RecordingSession
from web.settings import Settings
from web.stations import pages as station_pages
from web.stations import router as station_api
from web.stations.models import Station
from web.workers import pages as worker_pages
from web.workers import router as worker_api
from web.workers.models import Worker

#: Sent with every response: no framing, no sniffing, only our own scripts, nothing cached
#: (pages show personal data).
SECURITY_HEADERS = {
    "Content-Security-Policy": (
        "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data:; "
        "frame-ancestors 'none'; form-action 'self'; base-uri 'none'"
    ),
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "same-origin",
    "Cache-Control": "no-store",
}

home = APIRouter(dependencies=LOGGED_IN, include_in_schema=False)
health = APIRouter(tags=["health"])


@home.get("/", response_class=HTMLResponse)
async def index(request: Request, session: SessionDep) -> Response:
    counts = {
        name: session.exec(select(func.count()).select_from(model)).one()
        for name, model in (
            ("stations", Station),
            ("workers", Worker),
            ("sessions", RecordingSession),
        )
    }
    return render(request, "index.html", {"counts": counts})


@health.get("/api/health")
async def healthcheck() -> dict[str, bool]:
    """Whether the app is up (no login needed, no data)."""
    return {"ok": True}


#: Every router of the app, in matching order (tests walk their routes).
ROUTERS: tuple[APIRouter, ...] = (
    health,
    auth.public,
    auth.api_public,
    auth.api,
    auth.pages,
    home,
    station_api.router,
    station_pages.pages,
    worker_api.router,
    worker_pages.pages,
    compare_api.router,  # before the sessions' /{session_id} routes
    compare_pages.pages,
    session_api.router,
    session_pages.pages,
    assessment_api.router,
    assessment_pages.pages,
    audit.api,
    audit.pages,
    rig_api.router,
    rig_pages.pages,
    live_api.router,
    live_pages.pages,
    i18n_pages.pages,
    populations.api,
    populations.pages,
)

#: The routes that read a worker's anthropometry (forms, analysis, sheets).
READS_BODIES: tuple[APIRouter, ...] = (
    worker_api.router,
    worker_pages.pages,
    session_api.router,
    session_pages.pages,
    assessment_api.router,
    assessment_pages.pages,
)

#: Our own scripts (no CDN): the registration wizard, the live view and the playback.
STATIC = static_dir()


def create_app(
    settings: Settings,
    *,
    engine: Engine | None = None,
    fusion: FusionLink | None = None,
    login_throttle: LoginThrottle | None = None,
) -> FastAPI:
    """The app for ``settings``; its database is upgraded to the newest schema first.

    ``engine`` replaces the one ``settings`` would make (tests pass theirs); ``fusion`` the
    link to the fusion service ``settings.fusion_url`` would make (closed by the caller);
    ``login_throttle`` the default policy on the wall clock (tests pass their own clock).
    """
    engine = engine or db.make_engine(settings)
    own_link = fusion is None and bool(settings.fusion_url)
    if own_link:
        fusion = HttpFusionLink(settings.fusion_url, settings.rig_token())

    @contextlib.asynccontextmanager
    async def lifespan(_app: FastAPI) -> AsyncIterator[None]:
        yield
        _app.state.live.close()
        if own_link and fusion is not None:
            fusion.close()

    db.upgrade(settings, engine)
    population_service.sync_engine(engine)  # the imported populations beside the held ones
    settings.recordings_dir.mkdir(parents=True, exist_ok=True)
    app = FastAPI(
        title="ergotrack workshop",
        summary="Stations, workers, sessions and ergonomic assessment sheets",
        version="0.1.0",
        openapi_url="/api/openapi.json",
        docs_url=None,  # Swagger UI would load its scripts from a CDN
        redoc_url=None,
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.engine = engine
    app.state.fusion = fusion
    app.state.live = LiveRecorder()
    app.state.login_throttle = login_throttle or LoginThrottle()
    app.state.templates = make_templates(settings.templates_dir)
    install_error_handlers(app)
    for router in ROUTERS:
        # the routes that read anthropometry see populations another process imported
        app.include_router(
            router, dependencies=populations.SYNCED if router in READS_BODIES else None
        )
    app.mount("/static", StaticFiles(directory=STATIC), name="static")

    app.add_middleware(BodyLimits, upload_max_bytes=settings.upload_max_mb << 20)
    app.add_middleware(SecurityHeaders)
    return app


class SecurityHeaders:
    """Adds :data:`SECURITY_HEADERS` to every HTTP response that does not set them itself.

    Plain ASGI, not ``@app.middleware("http")``: Starlette's ``BaseHTTPMiddleware`` runs each
    request through an extra task and memory streams, a fixed cost on every request.
    """

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                for key, value in SECURITY_HEADERS.items():
                    if key not in headers:
                        headers[key] = value
            await send(message)

        await self.app(scope, receive, send_with_headers)
