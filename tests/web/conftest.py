"""Fixtures of the web tests: a fresh app and database per test, logged-in clients, recordings,
and a real PostgreSQL server started for the test run (initdb/pg_ctl as user ``postgres``)."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import tempfile
import tomllib
import uuid
from collections.abc import Iterator
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import sqlalchemy as sa
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlmodel import Session, col, select

from tests.conftest import system_part
from tests.waiting import PATIENCE_S
from tracking.recording import Recording, SensorInfo, SensorStream, write_recording
from tracking.sim import simulate
from tracking.sim.scenario import from_dict
from web.analysis.models import SessionAnalysis
from web.app import create_app
from web.auth.models import Role
from web.auth.schemas import UserCreate
from web.auth.service import create_user
from web.settings import Settings

PG_BIN = Path("/usr/lib/postgresql/15/bin")
PASSWORD = "correct horse battery"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def settings(tmp_path: Path) -> Settings:
    return Settings(data_dir=tmp_path / "data", cookie_secure=False)


@pytest.fixture
def app(settings: Settings) -> FastAPI:
    """The app on a fresh SQLite file, migrated to head by ``create_app``."""
    return create_app(settings)


def add_user(app: FastAPI, username: str, role: Role = Role.EXPERT) -> None:
    with Session(app.state.engine) as session:
        create_user(session, UserCreate(username=username, role=role, password=PASSWORD))


def login(app: FastAPI, username: str) -> TestClient:
    """A client logged in as ``username`` through the API, sending its CSRF header."""
    client = TestClient(app, follow_redirects=False)
    response = client.post("/api/auth/login", json={"username": username, "password": PASSWORD})
    assert response.status_code == 200, response.text
    client.headers["X-CSRF-Token"] = response.json()["csrf_token"]
    return client


@pytest.fixture
def server(app: FastAPI) -> Iterator[str]:
    """``app`` served by uvicorn on a free loopback port (:func:`tests.web.browser.served`);
    its URL."""
    from tests.web.browser import served  # it needs Playwright, which only browser tests use

    with served(app) as url:
        yield url


@pytest.fixture
def anonymous(app: FastAPI) -> TestClient:
    return TestClient(app, follow_redirects=False)


@pytest.fixture
def expert(app: FastAPI) -> TestClient:
    add_user(app, "eva")
    return login(app, "eva")


@pytest.fixture
def admin(app: FastAPI) -> TestClient:
    add_user(app, "root", Role.ADMIN)
    return login(app, "root")


STATION = {
    "plant": "Leipzig",
    "line": "Final assembly 2",
    "name": "Roof antenna",
    "cycle_time_s": 62.5,
    "tasks": [{"name": "mount antenna", "load_kg": 0.4, "force_n": 30, "frequency_per_h": 55}],
    "target_points": [{"name": "antenna mount", "x_m": 0.2, "y_m": 1.1, "z_m": 1.85}],
    "reference_postures": [{"name": "overhead", "angles_deg": {"upper_arm_flexion_deg": 150}}],
    "room_transform": [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
}
WORKER = {"code": "W-017", "stature_mm": 1780, "mass_kg": 81.5, "sex": "male"}


def make_recording(n_frames: int = 90, seed: int = 0) -> Recording:
    """Two sensors, one body each frame, ~30 Hz: small but a real recording."""
    rng = np.random.default_rng(seed)
    streams = {}
    for sid in ("k0", "k1"):
        streams[sid] = SensorStream(
            sensor_id=sid,
            frame_number=np.arange(n_frames),
            timestamp_ns=np.arange(n_frames) * 33_333_333,
            floor_plane=np.tile([0.0, 1.0, 0.0, 1.0], (n_frames, 1)),
            body_frame=np.arange(n_frames),
            tracking_id=np.full(n_frames, 7, dtype=np.uint64),
            positions=rng.normal(size=(n_frames, 25, 3)).astype(np.float32),
            states=rng.integers(1, 3, size=(n_frames, 25)),
            orientations=rng.normal(size=(n_frames, 25, 4)).astype(np.float32),
            hand_states=np.zeros((n_frames, 2), dtype=np.int64),
        )
    return Recording(sensors=(SensorInfo("k0"), SensorInfo("k1")), streams=streams)


def write_bodiless_recording(path: Path, n_frames: int = 30) -> Path:
    """:func:`make_recording`'s frames with every body taken out, written to ``path``: a
    valid recording that no analysis can use."""
    empty = make_recording(n_frames)
    for stream in empty.streams.values():
        # The streams are frozen; emptying their body arrays in place keeps frames and clocks.
        object.__setattr__(stream, "body_frame", stream.body_frame[:0])
        for name in ("tracking_id", "positions", "states", "orientations", "hand_states"):
            object.__setattr__(stream, name, getattr(stream, name)[:0])
    write_recording(path, empty)
    return path


def overwrite_scores(session: Session, scores: dict[str, int]) -> SessionAnalysis:
    """Give the one stored analysis constant per-frame ``scores`` (method -> score) behind the
    app's back, as another worker or a re-analysis would, and return it as stored."""
    a = session.exec(select(SessionAnalysis)).one()
    n = len(a.timeline["t_s"])
    timeline = a.timeline | {"scores": {m: [v] * n for m, v in scores.items()}}
    session.execute(
        sa.update(SessionAnalysis).where(col(SessionAnalysis.id) == a.id).values(timeline=timeline)
    )
    session.commit()
    return session.exec(select(SessionAnalysis)).one()


@pytest.fixture
def recording_file(tmp_path: Path) -> Path:
    path = tmp_path / "roof-antenna.etrec"
    write_recording(path, make_recording())
    return path


def simulate_workshop(seconds: float = 8.0, seed: int = 3) -> Recording:
    """Two overlapping simulated Kinects; one worker reaches overhead (the roof antenna), then
    screws bent forward. The app fuses it once the rig's registration is accepted
    (:func:`accept_rig_registration`); its ground truth the app never reads."""
    data = tomllib.loads(
        (resources.files("tracking.sim") / "presets" / "two-sensors.toml").read_text("utf-8")
    )
    data["workers"][0]["start"] = [0.0, 0.3]
    data["workers"][0]["script"] = [
        {"activity": "overhead_reach", "at": [0.0, 0.3], "facing_deg": 0.0, "duration_s": 4.0},
        {"activity": "screwing", "at": [0.0, 0.3], "facing_deg": 0.0, "duration_s": 4.0},
    ]
    return simulate(from_dict(data, seconds=seconds), seed=seed)


@pytest.fixture(scope="session")
def sim_recording_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """:func:`simulate_workshop` written once per test run."""
    path = tmp_path_factory.mktemp("sim") / "roof-and-screwing.etrec"
    write_recording(path, simulate_workshop())
    return path


def accept_rig_registration(app: FastAPI, recording: Recording) -> int:
    """Store an accepted registration of the simulated rig, as a surveyed rig would have: the
    cameras' poses and clocks (relative to the first camera's, latency included) taken from
    the simulation, accepted by a user ``surveyor``. Returns its id."""
    from tracking.registration.clocks import SensorClock
    from tracking.registration.extrinsics import Extrinsics, SensorExtrinsics
    from web.rig import service as rig_service

    truth = recording.truth
    assert truth is not None
    ids = [s.sensor_id for s in recording.sensors]
    ref = truth.sensors[ids[0]]
    sensors = {
        sid: SensorExtrinsics(
            truth.sensors[sid].cam_to_world,
            {"rms_mm": 0.0},
            SensorClock(
                "estimated",
                (truth.sensors[sid].clock_offset_ns + truth.sensors[sid].latency_ns)
                - (ref.clock_offset_ns + ref.latency_ns),
                note="surveyed for the tests",
            ),
        )
        for sid in ids
    }
    ext = Extrinsics(master=ids[0], sensors=sensors, floor_aligned=False)
    with Session(app.state.engine) as session:
        user = create_user(
            session, UserCreate(username="surveyor", role=Role.ADMIN, password=PASSWORD)
        )
        row = rig_service.store(session, ext.to_dict(), user=user)
        session.commit()
        return int(row.id)  # type: ignore[arg-type]


@pytest.fixture
def sim_recording_file(app: FastAPI, sim_recording_path: Path) -> Path:
    """:func:`simulate_workshop`'s file, with the rig's registration accepted in ``app``."""
    from tracking.recording import read_recording

    accept_rig_registration(app, read_recording(sim_recording_path))
    return sim_recording_path


def as_postgres(*command: str) -> list[str]:
    """``command`` run as the ``postgres`` user when we are root (PostgreSQL refuses root)."""
    return ["runuser", "-u", "postgres", "--", *command] if os.geteuid() == 0 else list(command)


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[str]:
    """A PostgreSQL 15 server for this test run on a free loopback port; yields its URL."""
    system_part(
        f"PostgreSQL 15 ({PG_BIN}/initdb, Debian package postgresql)", (PG_BIN / "initdb").exists()
    )
    base = Path(tempfile.mkdtemp(prefix="ergotrack-pg-"))
    data, sockets = base / "data", base / "sockets"
    sockets.mkdir()
    if os.geteuid() == 0:
        shutil.chown(base, "postgres")
        shutil.chown(sockets, "postgres")
    port = free_port()
    subprocess.run(
        as_postgres(
            str(PG_BIN / "initdb"),
            "-D",
            str(data),
            "-U",
            "postgres",
            "-A",
            "trust",
            "-E",
            "UTF8",
            "--no-sync",
        ),
        check=True,
        capture_output=True,
    )
    options = f"-p {port} -k {sockets} -c listen_addresses=127.0.0.1 -c fsync=off"
    subprocess.run(
        as_postgres(
            str(PG_BIN / "pg_ctl"),
            "-D",
            str(data),
            "-o",
            options,
            "-w",
            "-t",  # how long pg_ctl waits for the server (its default 60 s is a guess)
            str(int(PATIENCE_S)),
            "-l",
            str(base / "server.log"),
            "start",
        ),
        check=True,
        capture_output=True,
    )
    try:
        yield f"postgresql://postgres@127.0.0.1:{port}/postgres"
    finally:
        subprocess.run(
            as_postgres(str(PG_BIN / "pg_ctl"), "-D", str(data), "-m", "immediate", "stop"),
            check=False,
            capture_output=True,
        )
        shutil.rmtree(base, ignore_errors=True)


@pytest.fixture
def postgres_url(postgres_server: str) -> Iterator[str]:
    """A fresh, empty database on the test run's server, dropped afterwards."""
    name = f"t_{uuid.uuid4().hex[:12]}"
    admin = sa.create_engine(
        postgres_server.replace("postgresql://", "postgresql+psycopg://"),
        isolation_level="AUTOCOMMIT",
    )
    with admin.connect() as conn:
        conn.execute(sa.text(f'CREATE DATABASE "{name}"'))
    try:
        yield postgres_server.rsplit("/", 1)[0] + f"/{name}"
    finally:
        with admin.connect() as conn:
            conn.execute(sa.text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
        admin.dispose()
