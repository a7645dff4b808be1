"""``ergotrack bench web [--json FILE]``: page and API latency under concurrent clients with
10,000 sessions in the database, against the same requests with 100 sessions (the baseline,
measured in the same run), and the time to render a sheet's PDF.

The app runs as its own processes (``python -m web serve --workers`` :data:`WORKERS` on a
loopback port, SQLite in a temporary data dir: the app without a fusion service, as a review
and sheet server for several users runs it; with a rig the app is one worker, see
``web.cli.serve``); :data:`CLIENTS` threads, each with its own login, send :data:`ROUNDS`
rounds of the page and API requests, each thread over its own keep-alive HTTP/1.1 connection
(the standard library's ``http.client``: a real round trip over loopback, reading the whole
body, for a fraction of the CPU httpx takes per request, which would compete with the server
for the same two cores). One session is a real simulated recording (two Kinects, 8 s), fused
and analysed, with a sheet; the others are rows copied from it (same file, same analysis),
inserted in bulk. Targets: p95 under 100 ms, PDF under 3 s.
"""

from __future__ import annotations

import http.client
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from collections.abc import Iterator
from contextlib import closing, contextmanager
from importlib import resources
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import sqlalchemy as sa
from rich.console import Console
from rich.table import Table
from sqlmodel import Session

import web.models  # noqa: F401
from tracking.recording import write_recording
from tracking.sim import simulate
from tracking.sim.scenario import from_dict
from tracking.startup import freeze_startup_objects
from web import db
from web.analysis.models import SessionAnalysis
from web.auth.models import Role
from web.auth.schemas import UserCreate
from web.auth.service import create_user
from web.demo_seed import seed_demo
from web.sessions.models import RecordingSession
from web.settings import Settings

CLIENTS = 8
#: Server processes by default: one per core of the 2-core machine the targets are set for.
WORKERS = 2
ROUNDS = 25
PASSWORD = "bench password 1"
TARGET_P95_MS = 100.0
TARGET_PDF_S = 3.0


def _recording_file(folder: Path) -> Path:
    data = tomllib.loads(
        (resources.files("tracking.sim") / "presets" / "two-sensors.toml").read_text("utf-8")
    )
    data["workers"][0]["start"] = [0.0, 0.3]
    data["workers"][0]["script"] = [
        {"activity": "overhead_reach", "at": [0.0, 0.3], "facing_deg": 0.0, "duration_s": 4.0},
        {"activity": "screwing", "at": [0.0, 0.3], "facing_deg": 0.0, "duration_s": 4.0},
    ]
    path = folder / "bench.etrec"
    write_recording(path, simulate(from_dict(data, seconds=8.0), seed=3))
    return path


def _database(folder: Path, n_sessions: int) -> tuple[Settings, dict[str, Any]]:
    """A data dir with the demo stations, one analysed session and ``n_sessions`` in all."""
    settings = Settings(data_dir=folder, cookie_secure=False)
    from tracking.recording import read_recording

    rec = read_recording(_recording_file(folder))
    ids = seed_demo(settings, {"Roof antenna": rec})
    engine = db.make_engine(settings)
    with Session(engine) as session:
        create_user(session, UserCreate(username="bench", role=Role.EXPERT, password=PASSWORD))
        sid = ids["sessions"]["Roof antenna"]
        row = session.get(RecordingSession, sid)
        analysis = session.execute(
            sa.select(SessionAnalysis).where(SessionAnalysis.session_id == sid)
        ).scalar_one()
        assert row is not None
        base = row.model_dump(exclude={"id"})
        extra = n_sessions - 1
        session.execute(sa.insert(RecordingSession), [base] * extra)
        first = sid + 1
        copy = analysis.model_dump(exclude={"id", "session_id"})
        analysed = list(range(first, first + min(extra, 200)))
        session.execute(sa.insert(SessionAnalysis), [copy | {"session_id": i} for i in analysed])
        session.commit()
    engine.dispose()
    return settings, ids | {"analysed": [sid, *analysed]}


@contextmanager
def _server(settings: Settings, workers: int = WORKERS) -> Iterator[str]:
    """``python -m web serve --workers N`` on a free port with ``settings``' data dir."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = os.environ | {
        "ERGOTRACK_DATA_DIR": str(settings.data_dir),
        "ERGOTRACK_COOKIE_SECURE": "false",
    }
    env.pop("ERGOTRACK_DATABASE_URL", None)
    log = (settings.data_dir / "server.log").open("wb")
    where = ["--host", "127.0.0.1", "--port", str(port), "--workers", str(workers)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "web", "serve", *where],
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
    )
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                if httpx.get(f"{url}/api/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                err = (settings.data_dir / "server.log").read_text(errors="replace")
                raise RuntimeError(f"the web app did not start: {err[-2000:]}")
            time.sleep(0.2)
        yield url
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        log.close()


def _requests(ids: dict[str, Any]) -> tuple[list[str], list[str]]:
    sid, sheet = ids["sessions"]["Roof antenna"], ids["assessments"]["Roof antenna"]
    other = ids["analysed"][-1]
    pages = ["/", "/sessions", "/sessions?page=20", f"/sessions/{sid}", f"/sessions/{other}",
             f"/assessments/{sheet}", "/stations"]  # fmt: skip
    api = ["/api/sessions?limit=50", f"/api/sessions/{other}", f"/api/sessions/{sid}/analysis",
           f"/api/assessments/{sheet}", f"/api/sessions/{sid}/plots/rula.svg"]  # fmt: skip
    return pages, api


def _client(url: str) -> httpx.Client:
    c = httpx.Client(base_url=url, timeout=30)
    r = c.post("/api/auth/login", json={"username": "bench", "password": PASSWORD})
    r.raise_for_status()
    return c


def _login_cookie(url: str) -> str:
    """The ``Cookie`` header of a new login (its own login session, as a browser's)."""
    with closing(_client(url)) as c:
        return "; ".join(f"{k}={v}" for k, v in c.cookies.items())


def _load(url: str, ids: dict[str, Any]) -> dict[str, list[float]]:
    pages, api = _requests(ids)
    times: dict[str, list[float]] = {"page": [], "api": []}
    lock = threading.Lock()
    errors: list[str] = []
    where = httpx.URL(url)

    def worker(cookie: str) -> None:
        conn = http.client.HTTPConnection(where.host, where.port, timeout=30)
        headers = {"Cookie": cookie}
        with closing(conn):
            for _ in range(ROUNDS):
                for kind, paths in (("page", pages), ("api", api)):
                    for path in paths:
                        t0 = time.perf_counter()
                        conn.request("GET", path, headers=headers)
                        r = conn.getresponse()
                        r.read()  # the whole body, as a browser waits for it
                        dt = (time.perf_counter() - t0) * 1000
                        if r.status != 200:
                            errors.append(f"{path}: {r.status}")
                        with lock:
                            times[kind].append(dt)

    with closing(_client(url)) as warm:  # first requests compile templates, warm caches
        for path in pages + _requests(ids)[1]:
            warm.get(path)
    # Every client logs in before any is timed: a login hashes its password (argon2, tens of
    # milliseconds of server CPU on purpose), which would otherwise land on the first timed
    # requests of the clients already running.
    cookies = [_login_cookie(url) for _ in range(CLIENTS)]
    # The load generator's own full garbage collections (this process holds the simulated
    # session's objects) would stall all its threads at once and read as server latency.
    freeze_startup_objects()
    threads = [threading.Thread(target=worker, args=(c,)) for c in cookies]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    if errors:
        raise RuntimeError(f"{len(errors)} failed requests, e.g. {errors[:3]}")
    return times


def _pdf_seconds(url: str, ids: dict[str, Any], n: int = 3) -> list[float]:
    out = []
    with closing(_client(url)) as c:
        for _ in range(n):
            t0 = time.perf_counter()
            r = c.get(f"/api/assessments/{ids['assessments']['Roof antenna']}/pdf")
            r.raise_for_status()
            out.append(time.perf_counter() - t0)
    return out


def _run(n_sessions: int, workers: int = WORKERS) -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="ergotrack-bench-web-") as tmp:
        settings, ids = _database(Path(tmp), n_sessions)
        with _server(settings, workers) as url:
            times = _load(url, ids)
            pdf = _pdf_seconds(url, ids)
    page, api = np.array(times["page"]), np.array(times["api"])
    return {
        "sessions": n_sessions,
        "requests": int(page.size + api.size),
        "page_ms_p50": float(np.percentile(page, 50)),
        "page_ms_p95": float(np.percentile(page, 95)),
        "api_ms_p50": float(np.percentile(api, 50)),
        "api_ms_p95": float(np.percentile(api, 95)),
        "pdf_seconds": float(np.median(pdf)),
        "pdf_seconds_max": float(np.max(pdf)),
    }


def bench_web(
    json_path: Path | str | None = None,
    *,
    console: Console | None = None,
    workers: int = WORKERS,
    sessions: int = 10_000,
    baseline_sessions: int = 100,
) -> dict[str, Any]:
    """Run the benchmark, print a table, write JSON (if ``json_path``); returns the figures:
    ``page_ms_p50``, ``page_ms_p95``, ``api_ms_p95``, ``pdf_seconds`` (10,000 sessions) and
    ``baseline`` (the same with 100 sessions). ``workers``: server processes (``serve
    --workers``). ``sessions`` and ``baseline_sessions`` other than the defaults are for a
    small run (the smoke test); the figures use the defaults. The machine's load before the
    run is reported beside the figures."""
    console = console or Console()
    load_before = os.getloadavg()[0]
    baseline = _run(baseline_sessions, workers)
    full = _run(sessions, workers)
    keys = ("page_ms_p50", "page_ms_p95", "api_ms_p50", "api_ms_p95", "pdf_seconds")
    table = Table(
        title=f"ergotrack web: {CLIENTS} concurrent clients × {ROUNDS} rounds, "
        f"{workers} server worker{'s' if workers > 1 else ''}, load before {load_before:.2f}"
    )
    table.add_column("figure")
    table.add_column(f"{baseline_sessions:,} sessions (baseline)", justify="right")
    table.add_column(f"{sessions:,} sessions", justify="right")
    table.add_column("target", justify="right")
    for k in keys:
        target = f"< {TARGET_PDF_S:g} s" if k.startswith("pdf") else (
            f"< {TARGET_P95_MS:g} ms" if k.endswith("p95") else ""
        )  # fmt: skip
        table.add_row(k, f"{baseline[k]:.3g}", f"{full[k]:.3g}", target)
    console.print(table)
    result = {k: full[k] for k in keys} | {
        "sessions": full["sessions"],
        "clients": CLIENTS,
        "workers": workers,
        "load_1min_before": load_before,
        "load_1min_after": os.getloadavg()[0],
        "requests": full["requests"],
        "pdf_seconds_max": full["pdf_seconds_max"],
        "meets_targets": full["page_ms_p95"] < TARGET_P95_MS
        and full["api_ms_p95"] < TARGET_P95_MS
        and full["pdf_seconds"] < TARGET_PDF_S,
        "baseline": baseline,
    }
    if json_path is not None:
        Path(json_path).write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    return result
