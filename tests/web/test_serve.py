"""``python -m web serve --workers N``: several server processes share one database correctly,
and a fusion service (live recording in one process) keeps the app to one worker."""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest
from sqlmodel import Session

from tests.waiting import PATIENCE_S, REQUEST_S, eventually
from tests.web.conftest import PASSWORD, STATION, WORKER, free_port, overwrite_scores
from web import db
from web.analysis import service as views
from web.settings import Settings

WORKERS = 2


def web_cli(env: dict[str, str], *args: str, stdin: str = "") -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "web", *args],
        env=env,
        input=stdin,
        capture_output=True,
        text=True,
        timeout=PATIENCE_S,
    )


@pytest.fixture
def served(tmp_path: Path) -> Iterator[tuple[str, Settings]]:
    """``serve --workers 2`` on a free port with a fresh data dir and the user ``eva``."""
    settings = Settings(data_dir=tmp_path / "data", cookie_secure=False)
    env = os.environ | {
        "ERGOTRACK_DATA_DIR": str(settings.data_dir),
        "ERGOTRACK_COOKIE_SECURE": "false",
    }
    env.pop("ERGOTRACK_DATABASE_URL", None)
    env.pop("ERGOTRACK_FUSION_URL", None)
    added = web_cli(env, "users", "add", "eva", "--password-stdin", stdin=PASSWORD + "\n")
    assert added.returncode == 0, added.stderr
    port = free_port()
    log = (tmp_path / "server.log").open("w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "web", "serve", "--port", str(port), "--workers", str(WORKERS)],
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}"
    try:

        def answering() -> bool:
            assert proc.poll() is None, (tmp_path / "server.log").read_text()
            try:
                return httpx.get(f"{url}/api/health", timeout=REQUEST_S).status_code == 200
            except httpx.TransportError:
                return False

        eventually(answering, "the server answering /api/health", step_s=0.2)
        yield url, settings
    finally:
        proc.terminate()
        proc.wait(timeout=PATIENCE_S)
        log.close()


def fresh_connections(
    url: str, cookies: httpx.Cookies, path: str, n: int = 16
) -> list[httpx.Response]:
    """``n`` GETs of ``path`` at once, each on its own connection: while one worker is busy
    the other accepts, so both answer some of them."""

    def get(_: int) -> httpx.Response:
        with httpx.Client(base_url=url, cookies=cookies, timeout=REQUEST_S) as c:
            return c.get(path)

    with ThreadPoolExecutor(n) as pool:
        return list(pool.map(get, range(n)))


def test_workers_share_the_database_and_draw_what_it_holds(
    served: tuple[str, Settings], recording_file: Path
) -> None:
    url, settings = served
    with sqlite3.connect(settings.data_dir / "ergotrack.db") as conn:
        assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    client = httpx.Client(base_url=url, timeout=REQUEST_S)
    login = client.post("/api/auth/login", json={"username": "eva", "password": PASSWORD})
    assert login.status_code == 200, login.text
    client.headers["X-CSRF-Token"] = login.json()["csrf_token"]
    sid = client.post("/api/stations", json=STATION).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    with recording_file.open("rb") as f:
        made = client.post(
            "/api/sessions",
            data={"station_id": str(sid), "worker_id": str(wid)},
            files={"file": (recording_file.name, f, "application/octet-stream")},
        )
    assert made.status_code == 201, made.text
    session_id = made.json()["id"]

    # the login and the new rows are seen by every worker
    for r in fresh_connections(url, client.cookies, f"/api/stations/{sid}"):
        assert r.status_code == 200 and r.json()["name"] == STATION["name"]
    plot = f"/api/sessions/{session_id}/plots/rula.svg"
    before = {r.text for r in fresh_connections(url, client.cookies, plot)}
    assert len(before) == 1  # every worker drew (and now keeps) the same

    # the analysis changes behind the workers' backs: none may serve its kept drawing
    engine = db.make_engine(settings)
    with Session(engine) as session:
        expected = views.rula_svg(overwrite_scores(session, {"rula": 7, "reba": 2, "owas": 1}))
    engine.dispose()
    assert expected not in before
    after = fresh_connections(url, client.cookies, plot)
    assert all(r.status_code == 200 and r.text == expected for r in after)
    client.close()


def test_a_fusion_service_keeps_the_app_to_one_worker(tmp_path: Path) -> None:
    env = os.environ | {
        "ERGOTRACK_DATA_DIR": str(tmp_path / "data"),
        "ERGOTRACK_FUSION_URL": "http://127.0.0.1:9/",
    }
    refused = web_cli(env, "serve", "--workers", "2")
    assert refused.returncode == 2
    assert "--workers 2" in refused.stderr and "live recording" in refused.stderr
    assert not (tmp_path / "data").exists()  # refused before touching anything
