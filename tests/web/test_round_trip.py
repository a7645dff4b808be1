"""The API round-trips: what a GET returns, a PUT takes back as it is; every time carries
its UTC offset; a method a resource does not have is a 405 with ``Allow``."""

from __future__ import annotations

import re
from datetime import datetime
from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.conftest import STATION, WORKER
from tests.web.test_sessions_assessments import upload

TIME = re.compile(r"^\d{4}-\d\d-\d\dT\d\d:\d\d")


def times(value: Any, where: str = "") -> list[tuple[str, str]]:
    """Every string in ``value`` that looks like a date-time, with where it is."""
    if isinstance(value, dict):
        return [t for k, v in value.items() for t in times(v, f"{where}.{k}")]
    if isinstance(value, list):
        return [t for i, v in enumerate(value) for t in times(v, f"{where}.{i}")]
    return [(where, value)] if isinstance(value, str) and TIME.match(value) else []


def station_with_tasks() -> dict[str, Any]:
    return {
        **STATION,
        "tasks": [
            {"name": "Fit the antenna", "load_kg": 1.5, "frequency_per_h": 60},
            {"name": "Torque the nut", "force_n": 40.0},
        ],
    }


def test_a_station_and_a_worker_read_are_sent_back_as_they_are(expert: TestClient) -> None:
    for create, path, body in (
        ("/api/stations", "/api/stations/{}", station_with_tasks()),
        ("/api/workers", "/api/workers/{}", WORKER),
    ):
        made = expert.post(create, json=body)
        assert made.status_code == 201, made.text
        url = path.format(made.json()["id"])
        read = expert.get(url).json()
        again = expert.put(url, json=read)
        assert again.status_code == 200, again.text
        back = again.json()
        assert back["version"] == read["version"] + 1
        for key in set(read) - {"version", "updated_at", "tasks"}:
            assert back[key] == read[key], key
        # A change made on what GET returned is kept; an id of another row is refused.
        edited = {**back, "notes": "seen on the line"} if "code" in back else {**back, "name": "X"}
        assert expert.put(url, json=edited).status_code == 200
        current = expert.get(url).json()
        wrong = expert.put(url, json={**current, "id": current["id"] + 1000})
        assert wrong.status_code == 422 and wrong.json()["errors"][0]["loc"] == "id"


def test_tasks_sent_back_keep_their_content(expert: TestClient) -> None:
    made = expert.post("/api/stations", json=station_with_tasks()).json()
    read = expert.get(f"/api/stations/{made['id']}").json()
    back = expert.put(f"/api/stations/{made['id']}", json=read).json()

    def content(tasks: list[dict[str, Any]]) -> list[dict[str, Any]]:
        return [{k: v for k, v in t.items() if k != "id"} for t in tasks]

    assert content(back["tasks"]) == content(read["tasks"])


def test_every_time_the_api_returns_carries_its_offset(
    app: FastAPI, expert: TestClient, recording_file: Path
) -> None:
    sid = expert.post("/api/stations", json=STATION).json()["id"]
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    session_id = upload(expert, recording_file, sid, wid).json()["id"]  # type: ignore[attr-defined]
    expert.post("/api/assessments", json={"session_id": session_id, "method": "rula"})
    found = []
    for url in (
        "/api/auth/me",
        f"/api/stations/{sid}",
        "/api/stations",
        f"/api/workers/{wid}",
        f"/api/sessions/{session_id}",
        "/api/sessions",
        f"/api/sessions/{session_id}/analysis",
        "/api/assessments?session_id=" + str(session_id),
    ):
        r = expert.get(url)
        assert r.status_code == 200, (url, r.text)
        found += [(url + where, text) for where, text in times(r.json())]
    assert len(found) >= 8
    for where, text in found:
        assert datetime.fromisoformat(text).utcoffset() is not None, (where, text)


def test_a_method_not_allowed_names_the_allowed_ones(expert: TestClient) -> None:
    r = expert.patch("/api/stations/1")
    assert r.status_code == 405
    assert r.headers["allow"].split(", ") == ["DELETE", "GET", "PUT"]
    assert r.json()["ok"] is False and r.json()["status"] == 405


def test_every_405_of_the_api_allows_what_the_schema_declares(expert: TestClient) -> None:
    """For every path of the OpenAPI schema, a method it lacks is a 405 whose ``Allow`` is
    every method the schema declares for that path (several routes share most paths)."""
    verbs = ("get", "put", "post", "delete", "patch")
    paths = expert.get("/api/openapi.json").json()["paths"]
    shared = 0
    for template, operations in paths.items():
        declared = sorted(m.upper() for m in operations if m in verbs)
        shared += len(declared) > 1
        missing = next(m for m in reversed(verbs) if m not in operations)
        url = re.sub(r"\{[^}]+\}", "1", template)
        r = expert.request(missing.upper(), url)
        assert r.status_code == 405, (missing, url, r.status_code)
        assert r.headers["allow"].split(", ") == declared, (url, r.headers["allow"])
    assert shared >= 5  # the case that was wrong: several routes on one path
    # A page path too (GET shows the form, POST sends it).
    r = expert.put("/sessions")
    assert r.status_code == 405 and r.headers["allow"].split(", ") == ["GET", "POST"]
