"""Two sessions compared (before and after a redesign): A is the simulated roof antenna
(overhead reach, then screwing bent forward), B the redesigned station (screwing only, no
overhead reach). API, page, PDF and the errors."""

from __future__ import annotations

import subprocess
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests.conftest import system_tool
from tests.web.conftest import STATION, WORKER
from tests.web.test_sessions_assessments import upload
from tracking.recording import write_recording
from tracking.sim import simulate
from tracking.sim.scenario import from_dict


@pytest.fixture(scope="module")
def after_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    data = tomllib.loads(
        (resources.files("tracking.sim") / "presets" / "two-sensors.toml").read_text("utf-8")
    )
    data["workers"][0]["start"] = [0.0, 0.3]
    data["workers"][0]["script"] = [
        {"activity": "screwing", "at": [0.0, 0.3], "facing_deg": 0.0, "duration_s": 6.0},
    ]
    path = tmp_path_factory.mktemp("after") / "redesigned.etrec"
    write_recording(path, simulate(from_dict(data, seconds=6.0), seed=8))
    return path


def _pair(c: TestClient, before: Path, after: Path) -> tuple[int, int]:
    sid = c.post("/api/stations", json=STATION).json()["id"]
    wid = c.post("/api/workers", json=WORKER).json()["id"]
    ids = []
    for path in (before, after):
        r = upload(c, path, sid, wid)
        assert r.status_code == 201, r.text  # type: ignore[attr-defined]
        ids.append(r.json()["id"])  # type: ignore[attr-defined]
    return ids[0], ids[1]


def test_compare_two_sessions(
    expert: TestClient, sim_recording_file: Path, after_file: Path, tmp_path: Path
) -> None:
    a, b = _pair(expert, sim_recording_file, after_file)
    r = expert.get("/api/sessions/compare", params={"a": a, "b": b})
    assert r.status_code == 200, r.text
    c: dict[str, Any] = r.json()
    assert c["a"]["session_id"] == a and c["b"]["session_id"] == b
    methods = {m["method"]: m for m in c["methods"]}
    assert {"rula", "reba", "owas"} <= set(methods)
    for m in methods.values():
        assert sum(x["a"] for x in m["levels"]) == pytest.approx(1, abs=0.02)
        assert sum(x["b"] for x in m["levels"]) == pytest.approx(1, abs=0.02)
    values = {v["key"]: v for v in c["values"]}
    for key in ("rula.score", "reba.score", "eaws.total_points", "niosh.lifting_index"):
        assert key in values
    for v in values.values():
        if isinstance(v["a"], int | float) and isinstance(v["b"], int | float):
            assert v["diff"] == pytest.approx(v["b"] - v["a"], abs=1e-3)
            higher_better = v["key"] == "niosh.rwl_kg"
            expected = (
                "same"
                if v["diff"] == 0
                else ("better" if (v["diff"] > 0) == higher_better else "worse")
            )
            assert v["verdict"] == expected, v
    [reach] = c["reach"]
    assert reach["target"] == "antenna mount" and reach["a_closest_mm"] is not None
    assert c["better"] + c["worse"] > 0

    page = expert.get("/sessions/compare", params={"a": a, "b": b})
    assert page.status_code == 200
    assert page.text.count('class="plot compare-bars"') == len(c["methods"])
    assert 'class="plot compare-values"' in page.text
    assert "diff-better" in page.text or "diff-worse" in page.text
    assert "Roof antenna" in page.text and WORKER["code"] in page.text
    picker = expert.get("/sessions/compare")
    assert picker.status_code == 200 and 'id="compare-form"' in picker.text
    assert 'href="/sessions/compare"' in expert.get("/sessions").text
    assert f'href="/sessions/compare?a={a}"' in expert.get(f"/sessions/{a}").text
    chosen = expert.get("/sessions/compare", params={"a": b}).text
    assert f'<option value="{b}" selected>' in chosen

    pdf = expert.get("/api/sessions/compare.pdf", params={"a": a, "b": b})
    assert pdf.status_code == 200 and pdf.content[:5] == b"%PDF-"
    path = tmp_path / "compare.pdf"
    path.write_bytes(pdf.content)
    text = subprocess.run(
        [system_tool("pdftotext", "poppler-utils"), "-layout", str(path), "-"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert "Sessions compared" in text and "EAWS total points" in text


def test_compare_bad_input_is_a_clear_error(
    expert: TestClient, sim_recording_file: Path, tmp_path: Path
) -> None:
    sid = expert.post("/api/stations", json=STATION).json()["id"]
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    a = upload(expert, sim_recording_file, sid, wid).json()["id"]  # type: ignore[attr-defined]
    same = expert.get("/api/sessions/compare", params={"a": a, "b": a})
    assert same.status_code == 422 and same.json()["errors"][0]["loc"] == "b"
    missing = expert.get("/api/sessions/compare", params={"a": a})
    assert missing.status_code == 422 and missing.json()["ok"] is False
    unknown = expert.get("/api/sessions/compare", params={"a": a, "b": 999})
    assert unknown.status_code == 404 and "999" in unknown.json()["error"]
    page = expert.get("/sessions/compare", params={"a": a, "b": a})
    assert page.status_code == 422 and "two different sessions" in page.text

    # A session whose analysis failed (no body frames) cannot be compared: 409.
    from tests.web.conftest import write_bodiless_recording

    path = write_bodiless_recording(tmp_path / "nobody.etrec")
    b = upload(expert, path, sid, wid).json()["id"]  # type: ignore[attr-defined]
    failed = expert.get("/api/sessions/compare", params={"a": a, "b": b})
    assert failed.status_code == 409 and "no finished analysis" in failed.json()["error"]


def test_level_shares_are_judged_by_the_direction_of_change() -> None:
    """Time that came down from RULA level 4 to level 2 is better, even though level 2 grew."""
    from web.compare.service import _at_or_worse, _judge

    before = {"1: a": 0.2, "2: b": 0.1, "3: c": 0.0, "4: d": 0.7}
    after = {"1: a": 0.2, "2: b": 0.8, "3: c": 0.0, "4: d": 0.0}
    assert _judge(_at_or_worse(before, "2: b"), _at_or_worse(after, "2: b"), False)[1] == "same"
    assert _judge(_at_or_worse(before, "4: d"), _at_or_worse(after, "4: d"), False)[1] == "better"
    worse = {"1: a": 0.9, "2: b": 0.1}
    assert _judge(_at_or_worse(worse, "2: b"), _at_or_worse(after, "2: b"), False)[1] == "worse"


def test_compare_warns_when_a_and_b_are_not_a_before_after_pair(
    expert: TestClient, sim_recording_file: Path
) -> None:
    sid = expert.post("/api/stations", json=STATION).json()["id"]
    other = expert.post("/api/stations", json={**STATION, "name": "Door seal"}).json()["id"]
    wid = expert.post("/api/workers", json=WORKER).json()["id"]
    a = upload(expert, sim_recording_file, sid, wid).json()["id"]  # type: ignore[attr-defined]
    b = upload(expert, sim_recording_file, other, wid).json()["id"]  # type: ignore[attr-defined]
    c = expert.get("/api/sessions/compare", params={"a": a, "b": b}).json()
    assert any("different stations (Roof antenna and Door seal)" in w for w in c["warnings"])
    page = expert.get("/sessions/compare", params={"a": a, "b": b}).text
    assert "data-warning" in page and "needs the same station" in page
