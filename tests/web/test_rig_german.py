"""The rig wizard in German against real services on loopback: the fusion service's hints,
failures and refusals come with codes beside their English, and the web app says them in the
user's language by those codes (the English stays for English users and programs)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient

from tests.waiting import REQUEST_S, eventually
from tests.web.conftest import PASSWORD, add_user, login
from tests.web.test_e2e_browser import (
    CHROMIUM,
    CHROMIUM_ARGS,
    need_chromium,
    patient,
    sign_in,
    sync_api,
    wait_for,
)
from tests.web.test_german_pages import choose
from tests.web.test_rig import TOKEN
from tracking.recording import Recording
from tracking.registration.errors import RegistrationError
from tracking.registration.pipeline import RegistrationConfig, register
from tracking.services.fusion_service import FusionSettings, _Capture, create_fusion_app
from tracking.services.sensor_app import ServiceSettings, create_sensor_app
from tracking.services.server import BackgroundServer
from tracking.services.sources import SimulatedSource
from tracking.sim import simulate_preset
from web.app import create_app
from web.auth.models import Role
from web.i18n.catalog import speaking
from web.rig.link import FusionRefused, HttpFusionLink
from web.rig.service_words import failure_words, registration_words
from web.settings import Settings


@pytest.fixture(scope="module")
def walk() -> Recording:
    return simulate_preset("two-sensors", seconds=20, seed=11, angle_deg=90)


@pytest.fixture(scope="module")
def one_sensor_fusion(walk: Recording) -> Iterator[str]:
    """A fusion service over one sensor service: a registration fails for want of a second."""
    sid = next(iter(walk.streams))
    sensor = BackgroundServer(create_sensor_app(SimulatedSource(walk, sid))).start()
    app = create_fusion_app([sensor.url], FusionSettings(), ServiceSettings(token=TOKEN))
    with BackgroundServer(app) as fusion:
        yield fusion.url
    sensor.stop()


def test_the_hints_come_by_code_and_read_in_german() -> None:
    progress = _Capture(["kinect-a", "kinect-b"], 10.0, 0).progress()
    assert progress["hints"] == [
        "kinect-a and kinect-b have no common view yet: walk where both see you"
    ]
    assert progress["hint_codes"] == [
        {"code": "no_common_view", "sensors": ["kinect-a", "kinect-b"]}
    ]
    reg = {"state": "capturing", "progress": progress, "failure": None}
    with speaking("de"):
        words = registration_words(reg)
    assert words["state_text"] == "Aufnahme läuft"
    assert words["progress"]["hint_texts"] == [
        "kinect-a und kinect-b haben noch keine gemeinsame Sicht: gehen Sie dort, wo beide "
        "Sie sehen"
    ]
    with speaking("en"):
        assert registration_words(reg)["progress"]["hint_texts"] == progress["hints"]


def test_a_failed_pair_reads_in_german_by_its_code(walk: Recording) -> None:
    """A registration of two sensors that never see the person together fails with
    ``unlinked``; each pair's reason has its own code."""
    cut = simulate_preset("two-sensors", seconds=3, seed=11, angle_deg=90)
    with pytest.raises(RegistrationError) as caught:
        register(cut, RegistrationConfig(min_pairs=10_000))
    exc = caught.value
    assert exc.code == "saw_nobody" and exc.params["needed"] == 10_000
    with speaking("de"):
        german = failure_words(exc.code, exc.params, str(exc))
    assert "haben niemanden lange genug gesehen (10000 Messpunkte" in german, german
    with speaking("en"):
        assert failure_words(exc.code, exc.params, str(exc)) == str(exc)
    unlinked = {
        "sensors": ["b"],
        "master": "a",
        "pairs": [
            {"sensors": ["a", "b"], "reason": "x", "code": "few_instants", "n": 3, "needed": 30},
            {"sensors": ["a", "c"], "reason": "a fit's own reason"},
        ],
    }
    with speaking("de"):
        german = failure_words("unlinked", unlinked, "english")
    assert german == (
        "die Sensoren b lassen sich nicht mit dem Master a verbinden: kein Paar mit genug "
        "Überlappung (a – b: nur 3 Zeitpunkte, an denen beide die Person sehen (30 nötig): "
        "gehen Sie dort, wo sich beide Sichten überlappen; a – c: a fit's own reason)"
    )
    assert failure_words("a_newer_code", {}, "as the service said") == "as the service said"


def link_refusal(link: HttpFusionLink) -> str:
    with pytest.raises(FusionRefused) as refused:
        link.accept_registration()
    assert refused.value.code == "no_result"
    return refused.value.message


def test_the_wizard_says_a_failure_and_a_refusal_in_german(
    one_sensor_fusion: str, tmp_path: Path
) -> None:
    link = HttpFusionLink(one_sensor_fusion, TOKEN, timeout_s=REQUEST_S)
    try:
        app = create_app(Settings(data_dir=tmp_path / "data", cookie_secure=False), fusion=link)
        add_user(app, "eva", Role.ADMIN)
        c: TestClient = login(app, "eva")
        eventually(
            lambda: all(n["online"] for n in c.get("/api/rig/status").json()["sensors"]),
            "the sensor online",
        )
        choose(c, "de")
        started = c.post("/api/rig/registration/start", json={"seconds": 2})
        assert started.status_code == 200, started.text
        again = c.post("/api/rig/registration/start", json={"seconds": 2})
        if again.status_code == 409:  # still capturing: the service's refusal, in German
            assert again.json()["error"] == (
                "der Fusionsdienst hat abgelehnt: eine Registrierungsaufnahme läuft bereits"
            )
        eventually(
            lambda: c.get("/api/rig/registration").json()["state"] == "failed",
            "the registration failed",
            step_s=0.5,
        )
        failed = c.get("/api/rig/registration").json()
        assert failed["failure_code"] == "too_few_sensors", failed
        assert "registration relates at least two" in failed["failure"]  # the service's own
        assert failed["state_text"] == "fehlgeschlagen"
        assert (
            failed["failure_text"]
            == "eine Registrierung verbindet mindestens zwei Sensoren; vorhanden: 1"
        )
        page = c.get("/rig").text
        assert "<strong>fehlgeschlagen</strong>: eine Registrierung verbindet mindestens" in page
        assert "at least two" not in page and "<strong>failed</strong>" not in page
        refused = c.post("/api/rig/registration/accept")
        assert refused.status_code == 409
        assert refused.json()["error"] == (
            "keine fertige Registrierung zum Übernehmen (Zustand: fehlgeschlagen, eine "
            "Registrierung verbindet mindestens zwei Sensoren; vorhanden: 1)"
        )
        # The service's refusal itself: its English and its code.
        direct = httpx.post(
            f"{one_sensor_fusion.rstrip('/')}/registration/accept",
            headers={"authorization": f"Bearer {TOKEN}"},
            timeout=REQUEST_S,
        )
        assert direct.status_code == 409
        assert direct.json() == {"detail": "no registration result to accept", "code": "no_result"}
        with speaking("de"):
            assert link_refusal(link) == (
                "der Fusionsdienst hat abgelehnt: kein Registrierungsergebnis zum Übernehmen"
            )
        with speaking("en"):
            assert link_refusal(link) == (
                "the fusion service refused: no registration result to accept"
            )
        choose(c, "en")
        english = c.post("/api/rig/registration/accept").json()["error"]
        assert english.startswith("no finished registration to accept (state: failed, ")
        assert "registration relates at least two" in english
    finally:
        link.close()


def test_the_wizard_in_a_browser_reads_in_german(one_sensor_fusion: str, tmp_path: Path) -> None:
    """The wizard's script (``/static/rig.js``) shows the state, failure and hints the web
    app words, in German."""
    need_chromium()
    link = HttpFusionLink(one_sensor_fusion, TOKEN, timeout_s=REQUEST_S)
    app = create_app(Settings(data_dir=tmp_path / "data", cookie_secure=False), fusion=link)
    add_user(app, "eva", Role.ADMIN)
    api = login(app, "eva")
    choose(api, "de")
    eventually(
        lambda: all(n["online"] for n in api.get("/api/rig/status").json()["sensors"]),
        "the sensor online",
    )
    srv = BackgroundServer(app).start()
    base = srv.url.rstrip("/")
    try:
        with sync_api.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            try:
                page = patient(browser.new_page())
                page.goto(f"{base}/rig")
                sign_in(page, "eva", PASSWORD, f"{base}/rig")
                page.fill("#f-seconds", "2")
                page.click("#start-form button[type=submit]")
                state = page.locator("#wizard-state")
                wait_for(
                    page,
                    lambda: "fehlgeschlagen" in state.inner_text(),
                    "the failed registration shown by the script",
                )
                shown = state.inner_text()
                assert shown == (
                    "Zustand: fehlgeschlagen: eine Registrierung verbindet mindestens zwei "
                    "Sensoren; vorhanden: 1"
                ), shown
            finally:
                browser.close()
    finally:
        srv.stop()
        link.close()
