"""Nothing but the login and health routes answers without a login; every unsafe request needs
the CSRF token; the JSON error shape is the same everywhere."""

from __future__ import annotations

import re

import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient

from tests.web.conftest import PASSWORD, WORKER, add_user, login
from web.app import ROUTERS

PUBLIC = {"/login", "/api/auth/login", "/api/health", "/api/openapi.json"}


def routes(app: FastAPI) -> list[tuple[str, str]]:
    """(method, path with ids filled in) of every route of every router the app includes."""
    found = []
    for route in (r for router in ROUTERS for r in router.routes):
        if isinstance(route, APIRoute) and route.path not in PUBLIC:
            path = re.sub(r"\{[^}]+\}", "1", route.path)
            found += [(method, path) for method in sorted(route.methods)]
    return found


def test_the_route_list_covers_every_domain(app: FastAPI) -> None:
    paths = {p for _, p in routes(app)}
    for prefix in (
        "/api/workers",
        "/api/sessions",
        "/api/assessments",
        "/workers",
        "/sessions",
        "/assessments",
        "/api/stations",
        "/stations",
        "/api/users",
        "/api/audit",
        "/live",
        "/api/live",
        "/sessions/compare",
        "/api/sessions/compare",
    ):
        assert any(p.startswith(prefix) for p in paths), prefix


def test_nothing_is_reachable_without_login(app: FastAPI, anonymous: TestClient) -> None:
    for method, path in routes(app):
        response = anonymous.request(method, path)
        if path.startswith("/api"):
            assert response.status_code == 401, (method, path, response.text)
            assert response.json()["ok"] is False
        else:
            assert response.status_code == 303, (method, path)
            assert response.headers["location"].startswith("/login?next=")


def test_unsafe_requests_need_the_csrf_token(app: FastAPI, expert: TestClient) -> None:
    token = expert.headers.pop("X-CSRF-Token")
    unsafe = [(m, p) for m, p in routes(app) if m not in {"GET", "HEAD", "OPTIONS"}]
    assert len(unsafe) > 15
    for method, path in unsafe:
        response = expert.request(method, path, data={"csrf_token": "forged"})
        assert response.status_code == 403, (method, path, response.text)
    expert.headers["X-CSRF-Token"] = token
    assert expert.post("/api/workers", json=WORKER).status_code == 201


def test_login_page_logs_in_and_out(app: FastAPI, anonymous: TestClient) -> None:
    add_user(app, "eva")
    form = anonymous.get("/login?next=/workers")
    token = re.search(r'name="csrf_token" value="([^"]+)"', form.text)
    assert token is not None
    cookie = form.cookies.get("ergotrack_login_csrf")
    assert cookie == token[1]
    wrong = anonymous.post(
        "/login", data={"csrf_token": token[1], "username": "eva", "password": "nope", "next": "/"}
    )
    assert wrong.status_code == 401 and "wrong user name or password" in wrong.text
    ok = anonymous.post(
        "/login",
        data={"csrf_token": token[1], "username": "eva", "password": PASSWORD, "next": "/workers"},
    )
    assert ok.status_code == 303 and ok.headers["location"] == "/workers"
    set_cookie = ok.headers["set-cookie"]
    assert "HttpOnly" in set_cookie and "SameSite=lax" in set_cookie
    page = anonymous.get("/workers")
    assert page.status_code == 200
    csrf = re.search(r'name="csrf_token" value="([^"]+)"', page.text)
    assert csrf is not None
    assert anonymous.post("/logout", data={"csrf_token": csrf[1]}).status_code == 303
    assert anonymous.get("/workers").status_code == 303


def test_login_form_without_its_csrf_cookie_is_refused(app: FastAPI, anonymous: TestClient) -> None:
    add_user(app, "eva")
    response = anonymous.post(
        "/login", data={"csrf_token": "x", "username": "eva", "password": PASSWORD}
    )
    assert response.status_code == 403
    assert "ergotrack_session" not in response.cookies


@pytest.mark.parametrize("target", ["https://evil.example/", "//evil.example/x", "javascript:x"])
def test_login_never_redirects_off_site(app: FastAPI, anonymous: TestClient, target: str) -> None:
    add_user(app, "eva")
    form = anonymous.get("/login")
    token = form.cookies["ergotrack_login_csrf"]
    response = anonymous.post(
        "/login",
        data={"csrf_token": token, "username": "eva", "password": PASSWORD, "next": target},
    )
    assert response.headers["location"] == "/"


def test_secure_cookie_by_default(tmp_path: object, app: FastAPI) -> None:
    from web.app import create_app
    from web.settings import Settings

    secure_app = create_app(Settings(data_dir=app.state.settings.data_dir))
    add_user(secure_app, "eva")
    client = TestClient(secure_app)
    response = client.post("/api/auth/login", json={"username": "eva", "password": PASSWORD})
    assert "Secure" in response.headers["set-cookie"]


def test_admin_only_routes(app: FastAPI, expert: TestClient, admin: TestClient) -> None:
    for path in ("/api/users", "/api/audit", "/users", "/audit"):
        assert expert.get(path).status_code == 403, path
        assert admin.get(path).status_code == 200, path
    made = admin.post(
        "/api/users", json={"username": "otto", "role": "expert", "password": "short"}
    )
    assert made.status_code == 422
    assert made.json()["errors"] == [{"loc": "password", "msg": "must have at least 10 characters"}]
    made = admin.post("/api/users", json={"username": "otto", "password": PASSWORD})
    assert made.status_code == 201 and "password_hash" not in made.json()
    assert login(app, "otto").get("/api/auth/me").json()["user"]["role"] == "expert"


def test_error_shape(expert: TestClient) -> None:
    for response in (
        expert.get("/api/stations/999"),
        expert.post("/api/workers", json={"code": ""}),
        expert.get("/api/nothing-here"),
    ):
        body = response.json()
        assert set(body) == {"ok", "error", "errors", "status"}
        assert body["ok"] is False and body["status"] == response.status_code
        assert body["error"]


def test_openapi_schema_lists_the_api(anonymous: TestClient) -> None:
    schema = anonymous.get("/api/openapi.json").json()
    assert {"/api/stations", "/api/workers", "/api/sessions", "/api/assessments"} <= set(
        schema["paths"]
    )
    assert not [p for p in schema["paths"] if not p.startswith("/api")]


def test_security_headers(anonymous: TestClient) -> None:
    headers = anonymous.get("/login").headers
    assert "default-src 'self'" in headers["content-security-policy"]
    assert headers["x-frame-options"] == "DENY"
    assert headers["cache-control"] == "no-store"
