"""The rig against real services on loopback: two simulated Kinect services and the fusion
service; status, the registration wizard, accepting, the history, and sessions fused with it."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from tests.waiting import REQUEST_S, eventually
from tests.web.conftest import STATION, WORKER, add_user, login
from tests.web.test_sessions_assessments import upload
from tracking.recording import Recording, write_recording
from tracking.services.fusion_service import FusionSettings, create_fusion_app
from tracking.services.sensor_app import ServiceSettings, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import SimulatedSource
from tracking.sim import simulate_preset
from web.app import create_app
from web.auth.models import Role
from web.rig.link import HttpFusionLink
from web.settings import Settings

TOKEN = "rig-token"


@pytest.fixture(scope="module")
def walk() -> Recording:
    return simulate_preset("two-sensors", seconds=30, seed=11, angle_deg=90)


@pytest.fixture(scope="module")
def fusion_url(walk: Recording, tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    sensors = [BackgroundServer(create_sensor_app(SimulatedSource(walk, s))) for s in walk.streams]
    for s in sensors:
        s.start()
    path = tmp_path_factory.mktemp("fusion") / "extrinsics.json"
    app = create_fusion_app(
        [s.url for s in sensors], FusionSettings(extrinsics_path=path), ServiceSettings(token=TOKEN)
    )
    with BackgroundServer(app) as fusion:
        yield fusion.url
    for s in sensors:
        s.stop()


@pytest.fixture
def client_for(tmp_path: Path) -> Iterator[Callable[..., TestClient]]:
    """``client_for(url, token)``: an app linked to the fusion service at ``url``, logged in."""
    links: list[HttpFusionLink] = []

    def make(url: str, token: str = TOKEN, role: Role = Role.ADMIN) -> TestClient:
        links.append(HttpFusionLink(url, token, timeout_s=REQUEST_S))
        data = tmp_path / f"data-{len(links)}"
        app = create_app(Settings(data_dir=data, cookie_secure=False), fusion=links[-1])
        add_user(app, "eva", role)
        return login(app, "eva")

    yield make
    for link in links:
        link.close()


def test_only_the_rig_owner_starts_or_accepts_a_registration(
    fusion_url: str, client_for: Callable[..., TestClient]
) -> None:
    expert = client_for(fusion_url, role=Role.EXPERT)
    for path in ("/api/rig/registration/start", "/api/rig/registration/accept"):
        response = expert.post(path, json={"seconds": 5})
        assert response.status_code == 403 and "admin role" in response.json()["error"], path
    assert expert.get("/api/rig/status").status_code == 200  # reading the rig is for everyone
    page = expert.get("/rig").text
    assert "needs the admin role" in page and 'id="start-form" hidden' in page


def test_without_a_fusion_service_the_rig_says_so(expert: TestClient) -> None:
    page = expert.get("/rig")
    assert page.status_code == 200 and "No fusion service is configured" in page.text
    api = expert.get("/api/rig/status")
    assert api.status_code == 404 and "ERGOTRACK_FUSION_URL" in api.json()["error"]


def test_an_unreachable_or_refusing_service_is_a_clear_error(
    client_for: Callable[..., TestClient], fusion_url: str
) -> None:
    c = client_for("http://127.0.0.1:9/")
    gone = c.get("/api/rig/status")
    assert gone.status_code == 502 and "not reachable" in gone.json()["error"]
    assert "not reachable" in c.get("/rig").text
    c = client_for(fusion_url, token="wrong")
    refused = c.post("/api/rig/registration/start", json={"seconds": 5})
    assert refused.status_code == 409 and "refused the token" in refused.json()["error"]
    assert c.post("/api/rig/registration/start", json={"seconds": 500}).status_code == 422


def test_register_accept_and_fuse_sessions_with_it(
    tmp_path: Path, client_for: Callable[..., TestClient], fusion_url: str, walk: Recording
) -> None:
    c = client_for(fusion_url)
    eventually(
        lambda: all(
            n["online"] and n["fps"] is not None for n in c.get("/api/rig/status").json()["sensors"]
        ),
        "every sensor online with a frame rate",
    )
    status = c.get("/api/rig/status").json()
    assert {n["sensor_id"] for n in status["sensors"]} == set(walk.streams)
    assert all(n["fps"] is not None and 10 < n["fps"] < 40 for n in status["sensors"]), status
    page = c.get("/rig").text
    assert "online" in page and 'src="/static/rig.js"' in page
    assert c.get("/static/rig.js").status_code == 200

    assert c.post("/api/rig/registration/start", json={"seconds": 12}).status_code == 200
    early = c.post("/api/rig/registration/accept")
    assert early.status_code == 409 and "no finished registration" in early.json()["error"]

    def capturing_every_camera() -> bool:
        live = c.get("/api/rig/registration").json()
        if live["state"] != "capturing":
            # A starved test process may first look after the 12 s: the result must then
            # hold every camera (checked below), not the progress.
            assert live["state"] in ("done", "failed"), live
            return True
        return set(live["progress"]["samples"]) == set(walk.streams)

    eventually(capturing_every_camera, "the capture's progress names every camera")
    eventually(
        lambda: c.get("/api/rig/registration").json()["state"] in ("done", "failed"),
        "the registration finished",
        step_s=0.5,
    )
    done = c.get("/api/rig/registration").json()
    assert done["state"] == "done", done
    preview = c.get("/api/rig/registration/top-view.svg").text
    assert preview.count('class="frustum"') == 2

    accepted = c.post("/api/rig/registration/accept")
    assert accepted.status_code == 201, accepted.text
    reg = accepted.json()
    assert reg["n_sensors"] == 2 and reg["extrinsics"]["format"] == "ergotrack-extrinsics"
    assert [r["id"] for r in c.get("/api/rig/registrations").json()["data"]] == [reg["id"]]
    view = c.get(f"/api/rig/registrations/{reg['id']}/top-view.svg").text
    assert view.count('class="camera"') == 2 and "RMS" in view and "master" in view
    detail = c.get(f"/rig/registrations/{reg['id']}").text
    assert "Registration" in detail and "kinect-2" in detail
    with httpx.Client(base_url=fusion_url, timeout=REQUEST_S) as f:
        assert f.get("fusion/status").json()["registered"]

    # A real recording (no ground truth) of these cameras is fused with the registration.
    real = Recording(sensors=walk.sensors, streams=walk.streams, meta={"source": "kinect"})
    path = tmp_path / "real.etrec"
    write_recording(path, real)
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    row = upload(c, path, sid, wid).json()  # type: ignore[attr-defined]
    a = c.get(f"/api/sessions/{row['id']}/analysis").json()
    assert a["status"] == "done", a["error"]
    assert a["skeleton"].startswith(f"fused from kinect-1, kinect-2 with registration {reg['id']}")
