"""Uploads are streamed to their place and refused as soon as they pass the limit: against a
real server on loopback, the file of an unfinished upload is already being written in the
recordings folder (not spooled elsewhere first), a body streamed in chunks (no
Content-Length) is answered 413 before it is all sent, a declared Content-Length over the
limit before any of it is sent, and a refused upload loses nothing already stored."""

from __future__ import annotations

import socket
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from fastapi import FastAPI

from tests.waiting import REQUEST_S, eventually
from tests.web.conftest import PASSWORD, STATION, WORKER, add_user, make_recording
from tracking.recording import write_recording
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
    """The response's status line and headers, and its body when it has a Content-Length
    (read to its end: the body may come in a later packet than the headers)."""
    answer = b""
    while b"\r\n\r\n" not in answer:
        data = sock.recv(65536)
        if not data:
            return answer
        answer += data
    head, _, body = answer.partition(b"\r\n\r\n")
    length = next(
        (
            int(line.split(b":", 1)[1])
            for line in head.split(b"\r\n")
            if line.lower().startswith(b"content-length:")
        ),
        0,
    )
    while len(body) < length:
        data = sock.recv(65536)
        if not data:
            break
        body += data
    return head + b"\r\n\r\n" + body


def start_upload(
    c: httpx.Client, path: str, fields: dict[str, str], *, csrf_header: bool = True
) -> socket.socket:
    """A raw chunked multipart upload to ``path``: its headers and ``fields`` sent, then the
    file part's headers; the caller sends the file's chunks (:func:`send_chunk`)."""
    cookie = "; ".join(f"{k}={v}" for k, v in c.cookies.items())
    head = "".join(
        f'--b\r\nContent-Disposition: form-data; name="{k}"\r\n\r\n{v}\r\n'
        for k, v in fields.items()
    )
    head += (
        '--b\r\nContent-Disposition: form-data; name="file"; filename="big.etrec"\r\n'
        "Content-Type: application/octet-stream\r\n\r\n"
    )
    csrf = f"X-CSRF-Token: {c.headers['x-csrf-token']}\r\n" if csrf_header else ""
    host, port = c.base_url.host, c.base_url.port
    assert port is not None
    sock = socket.create_connection((host, port), timeout=REQUEST_S)
    sock.sendall(
        f"POST {path} HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n".encode()
        + b"Content-Type: multipart/form-data; boundary=b\r\n"
        + f"Cookie: {cookie}\r\n{csrf}\r\n".encode()
    )
    send_chunk(sock, head.encode())
    return sock


def send_chunk(sock: socket.socket, data: bytes) -> None:
    sock.sendall(b"%x\r\n%s\r\n" % (len(data), data))


def partial_uploads(app: FastAPI) -> list[Path]:
    return sorted(app.state.settings.recordings_dir.glob(".upload-*"))


def test_a_streamed_upload_is_answered_413_before_it_is_all_sent(
    served: tuple[FastAPI, httpx.Client],
) -> None:
    """The client sends 3 MiB of a 256 MiB chunked upload, then waits: the 413 comes while
    the rest is still unsent, so the server decided on what had passed the limit."""
    app, c = served
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    with start_upload(c, "/api/sessions", {"station_id": sid, "worker_id": wid}) as sock:
        for _ in range(3):
            send_chunk(sock, b"\0" * MiB)
        answer = read_head(sock)  # the upload is unfinished: no terminating chunk was sent
    assert answer.startswith(b"HTTP/1.1 413"), answer[:300]
    assert b"larger than the import limit of 1 MiB" in answer
    assert c.get("/api/sessions").json()["count"] == 0
    assert not any(app.state.settings.recordings_dir.iterdir())


@pytest.mark.parametrize("path", ["/api/sessions", "/sessions"])
def test_an_upload_is_written_in_place_as_it_arrives_and_a_refusal_loses_nothing(
    served: tuple[FastAPI, httpx.Client], tmp_path: Path, path: str
) -> None:
    """A session is imported; a second upload (the API's, and the page's form with its CSRF
    field) sends half a MiB and waits: its bytes are already in a file of the recordings
    folder, hashed and written as they come (nothing holds the upload whole elsewhere). Past
    the 1 MiB limit it is answered 413 while still unfinished; its partial file is gone and
    the first session, its row and its file, are as they were."""
    app, c = served
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    small = tmp_path / "walk.etrec"
    write_recording(small, make_recording())
    first = c.post(
        "/api/sessions",
        data={"station_id": str(sid), "worker_id": str(wid)},
        files={"file": ("walk.etrec", small.read_bytes(), "application/octet-stream")},
    )
    assert first.status_code == 201, first.text
    stored = sorted(p for p in app.state.settings.recordings_dir.rglob("*") if p.is_file())
    before = {p: p.read_bytes() for p in stored}
    fields = {"station_id": str(sid), "worker_id": str(wid)}
    if path == "/sessions":  # the page's form: the token is a field, before the file
        fields = {"csrf_token": c.headers["x-csrf-token"], **fields}
    with start_upload(c, path, fields, csrf_header=path.startswith("/api")) as sock:
        send_chunk(sock, b"\1" * (MiB // 2))
        eventually(
            lambda: any(p.stat().st_size >= MiB // 4 for p in partial_uploads(app)),
            "the unfinished upload's bytes in a file of the recordings folder",
        )
        send_chunk(sock, b"\1" * MiB)
        answer = read_head(sock)
    assert answer.startswith(b"HTTP/1.1 413"), answer[:300]
    assert b"larger than the import limit of 1 MiB" in answer
    assert partial_uploads(app) == []
    assert {p: p.read_bytes() for p in before} == before
    assert sorted(p for p in app.state.settings.recordings_dir.rglob("*") if p.is_file()) == stored
    listed = c.get("/api/sessions").json()
    assert listed["count"] == 1 and listed["data"][0]["id"] == first.json()["id"]


def test_a_page_upload_without_its_csrf_field_is_refused_before_its_file_is_written(
    served: tuple[FastAPI, httpx.Client],
) -> None:
    """The page's form without the header: its CSRF field must come before the file; a
    form with a wrong one, or with none, is a 403 and no file is begun."""
    app, c = served
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    for fields in (
        {"station_id": str(sid), "worker_id": str(wid)},
        {"csrf_token": "forged", "station_id": str(sid)},
    ):
        with start_upload(c, "/sessions", fields, csrf_header=False) as sock:
            send_chunk(sock, b"\1" * 1000)
            answer = read_head(sock)
        assert answer.startswith(b"HTTP/1.1 403"), answer[:300]
        assert b"CSRF" in answer
        assert partial_uploads(app) == []
    assert c.get("/api/sessions").json()["count"] == 0


def test_the_page_imports_a_recording_streamed_with_its_csrf_field(
    served: tuple[FastAPI, httpx.Client], tmp_path: Path
) -> None:
    """The page's form as a browser sends it (token field first, no header) is imported."""
    app, c = served
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    small = tmp_path / "walk.etrec"
    write_recording(small, make_recording())
    token = c.headers.pop("x-csrf-token")
    r = c.post(
        "/sessions",
        data={"csrf_token": token, "station_id": str(sid), "worker_id": str(wid), "notes": "a"},
        files={"file": ("walk.etrec", small.read_bytes(), "application/octet-stream")},
    )
    c.headers["x-csrf-token"] = token
    assert r.status_code == 303, r.text
    listed = c.get("/api/sessions").json()
    assert listed["count"] == 1 and listed["data"][0]["original_filename"] == "walk.etrec"
    assert partial_uploads(app) == []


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


def test_a_body_that_is_not_a_multipart_form_is_a_422_and_stores_nothing(
    served: tuple[FastAPI, httpx.Client],
) -> None:
    app, c = served
    bad = {
        "no boundary": ("multipart/form-data", b"--b\r\n"),
        "not a form": ("application/json", b"{}"),
        "garbage": ("multipart/form-data; boundary=b", b"not a multipart body at all"),
        "a part without a name": (
            "multipart/form-data; boundary=b",
            b'--b\r\nContent-Disposition: form-data; filename="a.etrec"\r\n\r\nxx\r\n--b--\r\n',
        ),
        "cut off inside the file": (
            "multipart/form-data; boundary=b",
            b'--b\r\nContent-Disposition: form-data; name="file"; filename="a.etrec"\r\n\r\nxx',
        ),
        "two files": (
            "multipart/form-data; boundary=b",
            b'--b\r\nContent-Disposition: form-data; name="file"; filename="a.etrec"\r\n\r\nx\r\n'
            b'--b\r\nContent-Disposition: form-data; name="file"; filename="b.etrec"\r\n\r\ny\r\n'
            b"--b--\r\n",
        ),
        "no file": (
            "multipart/form-data; boundary=b",
            b'--b\r\nContent-Disposition: form-data; name="station_id"\r\n\r\n1\r\n--b--\r\n',
        ),
    }
    for what, (ctype, body) in bad.items():
        r = c.post("/api/sessions", content=body, headers={"content-type": ctype})
        assert r.status_code == 422, (what, r.status_code, r.text)
        assert r.json()["ok"] is False and r.json()["error"], what
        assert partial_uploads(app) == [], what
    assert c.get("/api/sessions").json()["count"] == 0
