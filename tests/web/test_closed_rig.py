"""A closed rig end to end, every hop a real server on loopback: two closed simulated sensor
services, a closed fusion service reading them with the sensors' token, and the web app's rig
link reading the fusion service with its token. Every hop refuses a missing or wrong key."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from tests.waiting import REQUEST_S, eventually
from tests.web.conftest import add_user, login
from tracking.recording import Recording
from tracking.registration.extrinsics import Extrinsics, SensorExtrinsics, save_extrinsics
from tracking.services.fusion_service import FusionSettings, create_fusion_app
from tracking.services.keys import new_token
from tracking.services.sensor_app import ServiceSettings, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import SimulatedSource
from tracking.sim import simulate_preset
from web.app import create_app
from web.rig.link import HttpFusionLink
from web.settings import Settings

SENSOR_TOKEN = new_token()
FUSION_TOKEN = new_token()
WRONG = new_token()
#: What a reader of each hop reads (every resource of a closed service needs the key).
SENSOR_PATHS = ("", "frames/latest", "frames?since=-1", "bodies", "floor", "clock", "status")
FUSION_PATHS = (*SENSOR_PATHS, "fusion/status", "registration")


@pytest.fixture(scope="module")
def walk() -> Recording:
    return simulate_preset("two-sensors", seconds=30, seed=11, angle_deg=90)


@pytest.fixture(scope="module")
def sensor_urls(walk: Recording) -> Iterator[list[str]]:
    closed = ServiceSettings(token=SENSOR_TOKEN, open_read=False)
    servers = [
        BackgroundServer(create_sensor_app(SimulatedSource(walk, sid), closed)).start()
        for sid in walk.streams
    ]
    yield [s.url for s in servers]
    for s in servers:
        s.stop()


@pytest.fixture(scope="module")
def extrinsics_path(walk: Recording, tmp_path_factory: pytest.TempPathFactory) -> Path:
    assert walk.truth is not None
    ids = list(walk.streams)
    path = tmp_path_factory.mktemp("rig") / "extrinsics.json"
    truth = {s: SensorExtrinsics(walk.truth.sensors[s].cam_to_world) for s in ids}
    save_extrinsics(path, Extrinsics(master=ids[0], sensors=truth))
    return path


def closed_fusion(urls: list[str], path: Path, sensor_token: str | None) -> BackgroundServer:
    app = create_fusion_app(
        urls,
        FusionSettings(extrinsics_path=path, sensor_token=sensor_token),
        ServiceSettings(token=FUSION_TOKEN, open_read=False),
    )
    return BackgroundServer(app).start()


@pytest.fixture(scope="module")
def fusion_url(sensor_urls: list[str], extrinsics_path: Path) -> Iterator[str]:
    server = closed_fusion(sensor_urls, extrinsics_path, SENSOR_TOKEN)
    yield server.url
    server.stop()


def bearer(token: str) -> dict[str, str]:
    return {"authorization": f"Bearer {token}"}


def assert_refuses_all_but_the_key(url: str, paths: tuple[str, ...], token: str) -> None:
    with httpx.Client(base_url=url, timeout=REQUEST_S) as c:
        for path in paths:
            for headers in ({}, bearer(WRONG), {"authorization": token}, bearer(token[:-1])):
                r = c.get(path, headers=headers)
                assert r.status_code == 401, (path, headers, r.status_code)
                assert r.headers["www-authenticate"].startswith("Bearer")
            assert c.get(path, headers=bearer(token)).status_code in (200, 404), path
        for path in ("control/stop", "control/start"):
            assert c.post(path).status_code == 401
            assert c.post(path, headers=bearer(WRONG)).status_code == 401


def test_every_sensor_refuses_a_missing_or_wrong_key(sensor_urls: list[str]) -> None:
    for url in sensor_urls:
        assert_refuses_all_but_the_key(url, SENSOR_PATHS, SENSOR_TOKEN)


def test_the_fusion_service_reads_closed_sensors_with_their_key_and_is_closed_itself(
    fusion_url: str,
) -> None:
    with httpx.Client(base_url=fusion_url, timeout=REQUEST_S, headers=bearer(FUSION_TOKEN)) as c:
        status: dict[str, Any] = {}

        def fusing_every_sensor() -> bool:
            # A sensor whose lines are late on a loaded machine is offline until its next one.
            status.update(c.get("fusion/status").json())
            return status["fused_frames"] > 30 and all(
                n["online"] and n["frames"] > 0 for n in status["sensors"]
            )

        eventually(fusing_every_sensor, "30 fused frames, every sensor online")
        assert all("unauthorized" not in n["rejected"] for n in status["sensors"])
        # The per-hop figures the benchmark reads: capture to arrival here, and this
        # process's event loop.
        assert status["timing"]["received_ms"]["p99"] >= status["timing"]["received_ms"]["p50"]
        assert c.get("status").json()["loop"]["lag_ms"] is not None
    assert_refuses_all_but_the_key(fusion_url, FUSION_PATHS, FUSION_TOKEN)
    # Its control and registration too (the sensors' key is not the fusion service's).
    with httpx.Client(base_url=fusion_url, timeout=REQUEST_S) as c:
        for headers in ({}, bearer(WRONG), bearer(SENSOR_TOKEN)):
            assert c.post("registration/start", headers=headers).status_code == 401
            assert c.post("registration/accept", headers=headers).status_code == 401


@pytest.mark.parametrize("sensor_token", [None, WRONG, FUSION_TOKEN])
def test_a_fusion_service_without_the_sensors_key_fuses_nothing(
    sensor_urls: list[str], extrinsics_path: Path, sensor_token: str | None
) -> None:
    server = closed_fusion(sensor_urls, extrinsics_path, sensor_token)
    try:
        key = bearer(FUSION_TOKEN)
        with httpx.Client(base_url=server.url, timeout=REQUEST_S, headers=key) as c:

            def refused_twice() -> bool:
                nodes = c.get("fusion/status").json()["sensors"]
                return all(n["rejected"].get("unauthorized", 0) >= 2 for n in nodes)

            eventually(refused_twice, "every sensor refused the key twice")
            status = c.get("fusion/status").json()
            assert status["frames_in"] == 0
            for node in status["sensors"]:
                assert not node["online"] and node["frames"] == 0
                assert "sensor token is missing or wrong" in node["last_error"]
    finally:
        server.stop()


def web_client(tmp_path: Path, fusion_url: str, token: str) -> tuple[TestClient, HttpFusionLink]:
    link = HttpFusionLink(fusion_url, token, timeout_s=REQUEST_S)
    app = create_app(Settings(data_dir=tmp_path / "data", cookie_secure=False), fusion=link)
    add_user(app, "eva")
    return login(app, "eva"), link


def test_the_web_apps_rig_link_sends_the_fusion_key(tmp_path: Path, fusion_url: str) -> None:
    c, link = web_client(tmp_path / "right", fusion_url, FUSION_TOKEN)
    try:
        # The web app's own hop: nothing without a login.
        anonymous = TestClient(c.app, follow_redirects=False)
        assert anonymous.get("/api/rig/status").status_code == 401
        status = c.get("/api/rig/status")
        assert status.status_code == 200 and len(status.json()["sensors"]) == 2
        assert c.get("/api/rig/registration").json()["registered"] is True
    finally:
        link.close()
    for token in ("", WRONG, SENSOR_TOKEN):
        c, link = web_client(tmp_path / f"t{len(token)}{token[:3]}", fusion_url, token)
        try:
            refused = c.get("/api/rig/status")
            assert refused.status_code == 409, refused.text
            error = refused.json()["error"]
            assert ("refused the token" if token else "needs a token") in error
            assert "ERGOTRACK_FUSION_TOKEN" in error
            assert c.get("/api/rig/registration").status_code == 409
        finally:
            link.close()


def test_the_settings_read_the_rig_key_from_a_file(tmp_path: Path) -> None:
    key = tmp_path / "fusion.key"
    key.write_text(FUSION_TOKEN + "\n")
    assert Settings(fusion_token_file=key).rig_token() == FUSION_TOKEN
    assert Settings(fusion_token="x" * 20, fusion_token_file=key).rig_token() == "x" * 20
    key.write_text("short\n")
    with pytest.raises(ValueError, match="at least 16"):
        Settings(fusion_token_file=key).rig_token()
