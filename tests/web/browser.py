"""The browser tests' shared set-up: the app served by uvicorn on a free loopback port, Debian's
Chromium driven by Playwright, and a page signed in through the login form (the fixture
``server`` in ``conftest`` is the test's ``app`` :func:`served`).

``served(app)`` serves an app, ``fusion_app(...)`` makes one that talks to a fusion service
(its link closed afterwards), ``chromium()`` opens a page, ``signed_in(url, path, user)`` opens
``path``, checks that the app asks for a login, and signs in. Every page is :func:`patient`: a
loaded machine waits as long as it must, and :func:`wait_for` polls a condition (never a guess
of wall-clock time).
"""

from __future__ import annotations

import re
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
from fastapi import FastAPI
from playwright import sync_api

from tests.conftest import system_part
from tests.waiting import PATIENCE_S, REQUEST_S
from tests.web.conftest import PASSWORD
from tracking.services.server import BackgroundServer
from web.app import create_app
from web.rig.link import HttpFusionLink
from web.settings import Settings

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def need_chromium() -> None:
    """Skip without Debian's Chromium, or fail under CI (:func:`tests.conftest.system_part`)."""
    system_part(f"Debian's Chromium ({CHROMIUM}, Debian package chromium)", CHROMIUM.exists())


@contextmanager
def served(app: FastAPI) -> Iterator[str]:
    """``app`` served by uvicorn on a free loopback port, in a thread; yields its URL (no
    trailing slash) once it answers its health check."""
    with BackgroundServer(app) as srv:
        url = srv.url.rstrip("/")
        assert httpx.get(f"{url}/api/health", timeout=REQUEST_S).json() == {"ok": True}
        yield url


@contextmanager
def fusion_app(data_dir: Path, fusion_url: str, token: str = "") -> Iterator[FastAPI]:
    """The app on a fresh database in ``data_dir``, linked to the fusion service at
    ``fusion_url``; the link is closed afterwards."""
    link = HttpFusionLink(fusion_url, token, timeout_s=REQUEST_S)
    try:
        yield create_app(Settings(data_dir=data_dir, cookie_secure=False), fusion=link)
    finally:
        link.close()


def patient(page: Any) -> Any:
    """``page`` with Playwright's action and navigation timeouts at :data:`PATIENCE_S` (its
    30 s default is a guess a loaded machine can exceed)."""
    page.set_default_timeout(PATIENCE_S * 1000)
    page.set_default_navigation_timeout(PATIENCE_S * 1000)
    return page


def wait_for(page: Any, condition: Any, what: str, seconds: float = PATIENCE_S) -> None:
    """Poll ``condition()`` (wait_for_function needs eval, which the CSP forbids)."""
    until = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < until, what
        page.wait_for_timeout(100)


def sign_in(page: Any, username: str, password: str, then: Any) -> None:
    """Fill in the login form the page shows and wait for ``then`` (a URL or pattern)."""
    page.fill("#f-username", username)
    page.fill("#f-password", password)
    page.click("button[type=submit]")
    page.wait_for_url(then)


@contextmanager
def chromium(*, downloads: bool = False) -> Iterator[Any]:
    """A fresh page (:func:`patient`) in Debian's Chromium, closed afterwards;
    ``downloads``: the page may save downloads (a sheet's PDF)."""
    need_chromium()
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            yield patient(browser.new_context(accept_downloads=downloads).new_page())
        finally:
            browser.close()


@contextmanager
def signed_in(
    url: str,
    path: str,
    username: str,
    password: str = PASSWORD,
    *,
    downloads: bool = False,
) -> Iterator[Any]:
    """A page of the app at ``url`` that opened ``path``, was sent to the login form (the
    page is for logged-in users only) and, signed in as ``username``, is back at ``path``."""
    with chromium(downloads=downloads) as page:
        page.goto(f"{url}{path}")
        assert "/login" in page.url, page.url
        sign_in(page, username, password, re.compile(re.escape(f"{url}{path}") + "$"))
        yield page
