"""Login throttling driven by an injected clock (no waiting): growing delays per user name
and per client address, a lockout only an admin lifts (API and CLI), all of it audited."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from typer.testing import CliRunner

from tests.web.conftest import PASSWORD, add_user, login
from web.app import create_app
from web.auth.models import Role
from web.auth.throttle import LoginThrottle, ThrottlePolicy
from web.cli import app as web_cli
from web.settings import Settings


class Clock:
    """A clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = datetime(2026, 12, 19, 8, 0, tzinfo=UTC)

    def __call__(self) -> datetime:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += timedelta(seconds=seconds)


@pytest.fixture
def clock() -> Clock:
    return Clock()


@pytest.fixture
def settings(tmp_path: Path) -> Settings:
    return Settings(data_dir=tmp_path / "data", cookie_secure=False)


def make_app(settings: Settings, clock: Clock, **policy: int) -> FastAPI:
    app = create_app(settings, login_throttle=LoginThrottle(ThrottlePolicy(**policy), clock))
    add_user(app, "eva")
    add_user(app, "ada", Role.ADMIN)
    return app


def attempt(client: TestClient, username: str, password: str) -> tuple[int, dict[str, object]]:
    r = client.post("/api/auth/login", json={"username": username, "password": password})
    return r.status_code, {"retry": r.headers.get("retry-after"), **r.json()}


def test_delays_grow_per_user_name_and_a_success_clears_them(
    settings: Settings, clock: Clock
) -> None:
    app = make_app(settings, clock)
    addresses = iter(range(1, 250))

    class Roaming:
        """Each attempt from another address: only the user name's count applies."""

        def post(self, *args: object, **kwargs: object) -> object:
            client = TestClient(app, client=(f"10.2.0.{next(addresses)}", 4000))
            return client.post(*args, **kwargs)  # type: ignore[arg-type]

    c: TestClient = Roaming()  # type: ignore[assignment]
    for _ in range(3):  # the first three cost nothing
        assert attempt(c, "eva", "wrong password")[0] == 401
    assert attempt(c, "eva", PASSWORD)[0] == 200  # a success clears the count
    for _ in range(4):
        assert attempt(c, "eva", "wrong password")[0] == 401
    # The fourth failure in a row: the next attempt waits 1 s, then 2 s, 4 s, 8 s.
    for delay in (1, 2, 4, 8):
        status, body = attempt(c, "eva", PASSWORD)  # refused unchecked, even the right one
        assert status == 429 and body["retry"] == str(delay), body
        assert f"try again in {delay} s" in str(body["error"]) and body["ok"] is False
        clock.advance(delay - 0.5)
        assert attempt(c, "eva", PASSWORD)[0] == 429
        clock.advance(0.5)
        assert attempt(c, "eva", "wrong password")[0] == 401
    clock.advance(16)
    assert attempt(c, "eva", PASSWORD)[0] == 200
    assert attempt(c, "eva", "wrong password")[0] == 401  # counting starts again
    # An hour later that count is forgotten, and dropped with the next failure anywhere.
    clock.advance(3601)
    attempt(c, "someone", "wrong password")
    admin = login(app, "ada")
    keys = {(r["kind"], r["key"]) for r in admin.get("/api/auth/throttles").json()["data"]}
    assert ("user", "eva") not in keys and ("user", "someone") in keys


def test_unknown_names_are_throttled_alike_and_the_login_page_says_so(
    settings: Settings, clock: Clock
) -> None:
    app = make_app(settings, clock)
    c = TestClient(app)
    for name in ("eva", "nobody"):
        client = TestClient(app, client=(f"10.0.0.{len(name)}", 4000))
        answers = [attempt(client, name, "wrong password")[0] for _ in range(5)]
        assert answers == [401, 401, 401, 401, 429], (name, answers)
    # The form login shows the same message on the page.
    page = c.get("/login")
    csrf = page.cookies.get("ergotrack_login_csrf") or c.cookies["ergotrack_login_csrf"]
    form = {"username": "eva", "password": PASSWORD, "csrf_token": csrf}
    r = c.post("/login", data=form, follow_redirects=False)
    assert r.status_code == 429 and "try again in" in r.text and r.headers["retry-after"]


def test_one_address_guessing_many_names_is_delayed_and_locked(
    settings: Settings, clock: Clock
) -> None:
    app = make_app(settings, clock, lock_address_after=8)
    guesser = TestClient(app, client=("10.0.0.66", 4000))
    for k in range(4):
        assert attempt(guesser, f"user{k}", "wrong password")[0] == 401
    status, body = attempt(guesser, "user9", "wrong password")
    assert status == 429 and "your address" in str(body["error"])
    # Another address is not held up, nor is the user whose name was not guessed.
    assert attempt(TestClient(app, client=("10.0.0.7", 4000)), "eva", PASSWORD)[0] == 200
    for k in range(4, 8):
        clock.advance(600)
        assert attempt(guesser, f"user{k}", "wrong password")[0] == 401
    clock.advance(86_400)
    status, body = attempt(guesser, "eva", PASSWORD)
    assert status == 429 and "locked" in str(body["error"]) and body["retry"] is None


def test_a_locked_user_stays_locked_until_an_admin_lifts_it(
    settings: Settings, clock: Clock
) -> None:
    app = make_app(settings, clock)
    c = TestClient(app)
    for _ in range(10):
        assert attempt(c, "eva", "wrong password")[0] == 401
        clock.advance(600)  # past every delay
    clock.advance(30 * 86_400)
    status, body = attempt(c, "eva", PASSWORD)
    assert status == 429 and "administrator must unlock" in str(body["error"])
    admin = login(app, "ada")  # another name from the same address still gets in
    rows = admin.get("/api/auth/throttles").json()["data"]
    eva = next(r for r in rows if r["kind"] == "user" and r["key"] == "eva")
    assert eva["failures"] == 10 and eva["locked_at"] is not None
    assert datetime.fromisoformat(eva["last_failure_at"]) == clock.now - timedelta(
        days=30, seconds=600
    )
    # Experts may not lift it; a huge or unknown id is a clear error, not a crash.
    add_user(app, "tom")
    assert login(app, "tom").delete(f"/api/auth/throttles/{eva['id']}").status_code == 403
    assert admin.delete("/api/auth/throttles/99999").status_code == 404
    assert admin.delete(f"/api/auth/throttles/{2**63}").status_code == 422
    assert admin.delete(f"/api/auth/throttles/{eva['id']}").status_code == 204
    assert attempt(c, "eva", PASSWORD)[0] == 200
    audit = admin.get("/api/audit", params={"entity": "login_throttle"}).json()["data"]
    assert [(e["action"], e["username"]) for e in audit] == [
        ("unlock", "ada"),
        ("lock", "(login throttle)"),
    ]
    assert "'eva' locked after 10 failed logins" in audit[1]["summary"]


def test_the_console_lifts_a_lockout(settings: Settings, clock: Clock) -> None:
    app = make_app(settings, clock, lock_user_after=4)
    c = TestClient(app)
    for _ in range(4):
        attempt(c, "ada", "wrong password")
        clock.advance(600)
    assert attempt(c, "ada", PASSWORD)[0] == 429  # the only admin is locked out
    env = {"ERGOTRACK_DATA_DIR": str(settings.data_dir)}
    runner = CliRunner()
    missing = runner.invoke(web_cli, ["users", "unlock", "nobody"], env=env)
    assert missing.exit_code == 2 and "no failed logins are counted" in missing.output
    done = runner.invoke(web_cli, ["users", "unlock", "ada"], env=env)
    assert done.exit_code == 0 and "unlocked user ada" in done.output, done.output
    admin = login(app, "ada")
    audit = admin.get("/api/audit", params={"entity": "login_throttle"}).json()["data"]
    assert audit[0]["action"] == "unlock" and audit[0]["username"].startswith("(console: ")


def test_the_login_page_speaks_the_browsers_language(settings: Settings, clock: Clock) -> None:
    app = make_app(settings, clock)
    german = TestClient(app, headers={"Accept-Language": "de-DE,de;q=0.9,en;q=0.8"})
    page = german.get("/login")
    assert page.status_code == 200 and "<h1>Anmelden</h1>" in page.text, page.text
    csrf = german.cookies["ergotrack_login_csrf"]
    form = {"username": "eva", "password": "wrong password", "csrf_token": csrf}
    wrong = german.post("/login", data=form, follow_redirects=False)
    assert wrong.status_code == 401 and "Benutzername oder Passwort falsch" in wrong.text
    expired = german.post("/login", data={**form, "csrf_token": "x"}, follow_redirects=False)
    assert expired.status_code == 403 and "Anmeldeformular ist abgelaufen" in expired.text
    for _ in range(4):  # the throttle's own message, too
        german.post("/login", data=form, follow_redirects=False)
    held = german.post("/login", data=form, follow_redirects=False)
    assert held.status_code == 429 and "zu viele fehlgeschlagene Anmeldungen" in held.text
    # English, or a language not offered, or none: English.
    for header in ({"Accept-Language": "en-GB"}, {"Accept-Language": "fr, *;q=0.1"}, {}):
        english = TestClient(app, headers=header).get("/login")
        assert "<h1>Log in</h1>" in english.text, header


def test_the_browsers_language_is_read_by_its_q_values() -> None:
    from web.i18n.catalog import browser_language

    assert browser_language("de-DE,de;q=0.9,en;q=0.8") == "de"
    assert browser_language("en;q=0.5, de;q=0.9") == "de"
    assert browser_language("fr-FR, en;q=0.3, de;q=0") == "en"
    assert browser_language("de;q=abc, en") == "en"
    assert browser_language("fr") is None and browser_language(None) is None
    assert browser_language("") is None
