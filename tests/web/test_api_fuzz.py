"""The API against hostile input: schemathesis generates requests from the OpenAPI schema
(valid and invalid ones, huge numbers included) and sends them, logged in as an admin, to an
app holding a station, a worker, a session and a sheet. No request may end in a server
error, and every refusal under ``/api`` has the app's JSON error shape.

Bounded by case count (``max_examples`` per operation, derandomised: the same cases every
run), not by time."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from typing import Any

import pytest
import schemathesis
from fastapi import FastAPI
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis import GenerationMode

from tests.waiting import REQUEST_S
from tests.web.conftest import STATION, WORKER, add_user, login, make_recording
from tests.web.test_sessions_assessments import upload
from tracking.recording import write_recording
from web.app import create_app
from web.auth.models import Role
from web.settings import Settings

#: Cases per operation and mode (valid and invalid input): a few hundred cases in all.
CASES = 5
STATUSES: Counter[int] = Counter()


@pytest.fixture(scope="module")
def fuzzed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[FastAPI, TestClient]]:
    folder = tmp_path_factory.mktemp("fuzz")
    app = create_app(Settings(data_dir=folder / "data", cookie_secure=False))
    add_user(app, "root", Role.ADMIN)
    client = login(app, "root")
    sid = client.post("/api/stations", json=STATION).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    path = folder / "walk.etrec"
    write_recording(path, make_recording())
    session_id = upload(client, path, sid, wid).json()["id"]  # type: ignore[attr-defined]
    client.post("/api/assessments", json={"session_id": session_id, "method": "rula"})
    yield app, client


def error_shape(response: Any, path: str) -> None:
    if response.status_code < 400 or not path.startswith("/api"):
        return
    body = response.json()
    assert body["ok"] is False and isinstance(body["error"], str) and body["error"], body
    assert body["status"] == response.status_code
    assert all(set(e) == {"loc", "msg"} for e in body["errors"]), body


def fuzz(operation: Any, mode: GenerationMode, client: TestClient, failures: list[str]) -> int:
    """Run ``CASES`` generated cases of ``operation``; what broke goes to ``failures``."""
    ran = 0

    @given(case=operation.as_strategy(generation_mode=mode))
    @settings(
        max_examples=CASES,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
        phases=[Phase.generate],  # every case reported, none shrunk: the count is the bound
    )
    def run(case: Any) -> None:
        nonlocal ran
        ran += 1
        # A PDF on a loaded machine may take longer than schemathesis' 10 s default; an
        # event stream is read until its timeout, so it keeps the short one.
        timeout = 10.0 if case.path.endswith("/stream") else REQUEST_S
        response = case.call(
            headers=dict(client.headers), cookies=dict(client.cookies), timeout=timeout
        )
        STATUSES[response.status_code] += 1
        try:
            assert response.status_code < 500, f"status {response.status_code}"
            error_shape(response, case.path)
        except (AssertionError, ValueError, KeyError, TypeError) as exc:
            failures.append(f"{case.as_curl_command()}\n  {exc}: {response.text[:300]}")

    try:
        run()
    except Unsatisfiable:
        pass  # no invalid input exists (an operation without parameters)
    return ran


def test_no_input_makes_a_server_error(fuzzed: tuple[FastAPI, TestClient]) -> None:
    app, client = fuzzed
    schema = schemathesis.openapi.from_asgi("/api/openapi.json", app)
    failures: list[str] = []
    ran = 0
    operations = [result.ok() for result in schema.get_all_operations()]
    for operation in operations:
        # Logging out would end the fuzzing client's login; logging in is throttled (and
        # has its own tests).
        if operation.path in ("/api/auth/logout", "/api/auth/login"):
            continue
        for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):
            ran += fuzz(operation, mode, client, failures)
    print(f"{ran} cases, statuses {sorted(STATUSES.items())}")
    assert ran >= 300, f"only {ran} cases ran over {len(operations)} operations"
    assert not failures, f"{len(failures)} of {ran} cases failed:\n" + "\n".join(failures[:20])


def integers(schema: dict[str, Any], refs: dict[str, Any], where: str) -> Iterator[str]:
    """Where ``schema`` allows an integer without an upper bound (following ``$ref``)."""
    if "$ref" in schema:
        name = schema["$ref"].rsplit("/", 1)[-1]
        yield from integers(refs[name], refs, f"{where}>{name}")
        return
    if schema.get("type") == "integer" and "maximum" not in schema:
        yield where
    for key in ("anyOf", "oneOf", "allOf"):
        for sub in schema.get(key, []):
            yield from integers(sub, refs, where)
    for name, sub in schema.get("properties", {}).items():
        yield from integers(sub, refs, f"{where}.{name}")
    if isinstance(schema.get("items"), dict):
        yield from integers(schema["items"], refs, f"{where}[]")


def test_every_integer_the_api_takes_is_bounded(fuzzed: tuple[FastAPI, TestClient]) -> None:
    """Ids, versions, offsets: a number too large for the database is a 422 by the schema,
    never a database error (as 2**63 was)."""
    spec = fuzzed[1].get("/api/openapi.json").json()
    refs = spec["components"]["schemas"]
    unbounded = []
    for path, operations in spec["paths"].items():
        for method, op in operations.items():
            for p in op.get("parameters", []):
                unbounded += integers(p["schema"], refs, f"{method} {path} {p['name']}")
            for media in op.get("requestBody", {}).get("content", {}).values():
                unbounded += integers(media["schema"], refs, f"{method} {path} body")
    assert not unbounded, unbounded
    huge = fuzzed[1].get(f"/api/stations/{2**63}")
    assert huge.status_code == 422 and huge.json()["errors"][0]["loc"] == "station_id"
