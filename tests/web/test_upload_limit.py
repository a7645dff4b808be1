"""Uploads are refused as soon as they pass the limit: against a real server on loopback, a
body streamed in chunks (no Content-Length) is answered 413 before it is all sent, and a
declared Content-Length over the limit before any of it is sent."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from fastapi import FastAPI

from tests.waiting import REQUEST_S
from tests.web.conftest import PASSWORD, STATION, WORKER, add_user
from tracking.services.server import BackgroundServer
from web.app import create_app
from web.settings import Settings

MiB = 1 << 20
#: What the client announces: far more than the limit.
TOTAL = 256 * MiB


@pytest.fixture
def served(tmp_path: Path) -> Iterator[tuple[FastAPI, httpx.Client]]:
    app = create_app(Settings(data_dir=tmp_path / "data", cookie_secure=False, upload_max_mb=1))
    add_user(app, "eva")
    with BackgroundServer(app) as server, httpx.Client(base_url=server.url, timeout=REQUEST_S) as c:
        r = c.post("/api/auth/login", json={"username": "eva", "password": PASSWORD})
        c.headers["x-csrf-token"] = r.json()["csrf_token"]
        yield app, c


def read_head(sock: socket.socket) -> bytes:
    """The response's status line and headers (and whatever body came with them)."""
    answer = b""
    while b"\r\n\r\n" not in answer:
        data = sock.recv(65536)
        if not data:
            break
        answer += data
    return answer


def test_a_streamed_upload_is_answered_413_before_it_is_all_sent(
    served: tuple[FastAPI, httpx.Client],
) -> None:
    """The client sends 3 MiB of a 256 MiB chunked upload, then waits: the 413 comes while
    the rest is still unsent, so the server decided on what had passed the limit."""
    app, c = served
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    cookie = "; ".join(f"{k}={v}" for k, v in c.cookies.items())
    head = (
        '--b\r\nContent-Disposition: form-data; name="station_id"\r\n\r\n'
        f'{sid}\r\n--b\r\nContent-Disposition: form-data; name="worker_id"\r\n\r\n{wid}\r\n'
        '--b\r\nContent-Disposition: form-data; name="file"; filename="big.etrec"\r\n'
        "Content-Type: application/octet-stream\r\n\r\n"
    ).encode()
    host, port = c.base_url.host, c.base_url.port
    assert port is not None
    with socket.create_connection((host, port), timeout=REQUEST_S) as sock:
        sock.sendall(
            b"POST /api/sessions HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
            b"Content-Type: multipart/form-data; boundary=b\r\n"
            + f"Cookie: {cookie}\r\nX-CSRF-Token: {c.headers['x-csrf-token']}\r\n\r\n".encode()
        )
        sock.sendall(b"%x\r\n%s\r\n" % (len(head), head))
        for _ in range(3):
            sock.sendall(b"%x\r\n%s\r\n" % (MiB, b"\0" * MiB))
        answer = read_head(sock)  # the upload is unfinished: no terminating chunk was sent
    assert answer.startswith(b"HTTP/1.1 413"), answer[:300]
    assert b"larger than its limit of 2 MiB" in answer
    assert c.get("/api/sessions").json()["count"] == 0
    assert not any(app.state.settings.recordings_dir.iterdir())


def test_a_declared_oversize_is_refused_before_reading() -> None:
    """Content-Length over the limit: the answer comes without the body being sent at all
    (a raw socket sends the headers only and reads the 413)."""
    import tempfile

    folder = Path(tempfile.mkdtemp())
    app = create_app(Settings(data_dir=folder, cookie_secure=False, upload_max_mb=1))
    with BackgroundServer(app) as server:
        with socket.create_connection((server.host, server.port), timeout=REQUEST_S) as sock:
            sock.sendall(
                b"POST /api/sessions HTTP/1.1\r\nHost: x\r\n"
                b"Content-Type: multipart/form-data; boundary=b\r\n"
                + f"Content-Length: {TOTAL}\r\n\r\n".encode()
            )
            answer = read_head(sock)
    # Not logged in, and too large: the size is refused first, before any login check.
    assert answer.startswith(b"HTTP/1.1 413"), answer[:200]
