"""The live view survives a fusion service that answers 304 with an empty body, an empty 200
or something that is not JSON: the stream goes on, the page shows the ``problem`` events, and
a live recording stores the frames it received. In a real browser (Debian's Chromium)."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi import FastAPI, Request
from fastapi.responses import Response

from tests.waiting import REQUEST_S, eventually
from tests.web.browser import fusion_app, need_chromium, served, signed_in, wait_for
from tests.web.conftest import STATION, WORKER, add_user, login
from tests.web.test_live import fusion_url, scene  # noqa: F401 (fixtures)
from tracking.services.server import BackgroundServer
from web.auth.models import Role


@pytest.fixture(autouse=True)
def _browser() -> None:
    need_chromium()


FRAMES = ("frames/latest", "frames")


class Flaky:
    """A proxy before the fusion service: until ``release`` it answers every frame request
    with HTML (not JSON); after it, every second frame request is a 304 with an empty body
    and every third an empty 200, the rest go through."""

    def __init__(self, upstream: str) -> None:
        self.release = threading.Event()
        self.empty_answers = 0
        self._n = 0
        self._lock = threading.Lock()
        self._client = httpx.Client(base_url=upstream.rstrip("/") + "/", timeout=REQUEST_S)
        self.app = FastAPI()
        self.app.add_api_route("/{path:path}", self.proxy, methods=["GET", "POST"])

    def proxy(self, path: str, request: Request) -> Response:
        if path in FRAMES:
            with self._lock:
                self._n += 1
                n = self._n
            if not self.release.is_set():
                return Response(b"<html>busy</html>", media_type="text/html")
            if n % 2 == 0 or n % 3 == 0:
                with self._lock:
                    self.empty_answers += 1
                return Response(status_code=304) if n % 2 == 0 else Response(b"", 200)
        r = self._client.request(request.method, path, params=dict(request.query_params))
        return Response(r.content, r.status_code, media_type=r.headers.get("content-type"))


@pytest.fixture
def flaky(fusion_url: str) -> Iterator[tuple[Flaky, str]]:  # noqa: F811
    proxy = Flaky(fusion_url)
    with BackgroundServer(proxy.app) as srv:
        yield proxy, srv.url


def goes_on_through_empty_answers(page: Any, proxy: Flaky) -> None:
    """Once the proxy has answered 304s and empty bodies, five more frames arrive."""
    count = int(page.inner_text("#live-count"))
    wait_for(page, lambda: proxy.empty_answers >= 6, "empty answers")
    wait_for(
        page,
        lambda: int(page.inner_text("#live-count")) >= count + 5,
        "frames go on arriving after 304s and empty answers",
    )


def test_the_live_view_survives_empty_answers_and_records_what_it_received(
    tmp_path: Path, flaky: tuple[Flaky, str]
) -> None:
    proxy, url = flaky
    with fusion_app(tmp_path / "data", url) as app, served(app) as base:
        add_user(app, "eva", Role.ADMIN)
        api = login(app, "eva")
        with signed_in(base, "/live", "eva") as page:
            alert = page.locator("#live-alert")
            wait_for(page, lambda: alert.is_visible(), "a problem event is shown")
            assert "not JSON" in alert.inner_text()
            assert "Connection lost" not in page.inner_text("#live-status")
            proxy.release.set()
            wait_for(page, lambda: int(page.inner_text("#live-count")) >= 5, "frames")
            assert not alert.is_visible()  # the problem is gone once frames come
            goes_on_through_empty_answers(page, proxy)
            assert "Connection lost" not in page.inner_text("#live-status")
        sid = api.post("/api/stations", json=STATION).json()["id"]
        wid = api.post("/api/workers", json=WORKER).json()["id"]
        started = api.post("/api/live/recording/start", json={"station_id": sid, "worker_id": wid})
        assert started.status_code == 201, started.text
        seen = proxy.empty_answers
        eventually(
            lambda: (
                api.get("/api/live/recording").json()["frames_with_person"] >= 40
                and proxy.empty_answers >= seen + 4
            ),
            "40 frames with the worker recorded, through 4 more empty answers",
        )
        stopped = api.post("/api/live/recording/stop")
        assert stopped.status_code == 201, stopped.text
        assert stopped.json()["n_frames"] >= 40  # what it received is stored
