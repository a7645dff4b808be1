"""A worker's segment lengths measured from one of their sessions: stored with provenance,
source session and date, versioned and audited, shown beside the entered anthropometry."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from tests.web.conftest import WORKER
from tests.web.test_analysis import imported
from tracking.body.segments import BONE_NAMES


def test_measure_from_a_session_of_the_worker(admin: TestClient, sim_recording_file: Path) -> None:
    row = imported(admin, sim_recording_file)
    wid = row["worker_id"]
    worker = admin.get(f"/api/workers/{wid}").json()
    assert worker["segment_lengths_m"] is None and worker["segment_stats"] is None
    r = admin.post(
        f"/api/workers/{wid}/segments",
        json={"session_id": row["id"], "version": worker["version"]},
    )
    assert r.status_code == 200, r.text
    w = r.json()
    stats = w["segment_stats"]
    assert w["version"] == worker["version"] + 1 and w["segments_session_id"] == row["id"]
    assert w["segments_measured_at"] and stats["provenance"] == "measured"
    assert stats["session_id"] == row["id"] and stats["skeleton"].startswith("fused from")
    assert list(stats["bones"]) == list(BONE_NAMES)

    # the same numbers from the played-back frames: median over frames with both joints Tracked
    d = admin.get(f"/api/sessions/{row['id']}/frames").json()
    joints = np.array(
        [[[np.nan] * 3 if p is None else p for p in f] for f in d["joints"]], dtype=float
    )
    tracked = np.array(d["states"]) == 2
    for (a, b), name in zip(d["bones"], BONE_NAMES, strict=True):
        ok = tracked[:, a] & tracked[:, b]
        bone = stats["bones"][name]
        assert bone["frames"] == int(ok.sum()), name
        if ok.any():
            lengths = np.linalg.norm(joints[ok, b] - joints[ok, a], axis=1)
            assert abs(bone["length_m"] - np.median(lengths)) < 1e-3, name
            assert w["segment_lengths_m"][name] == bone["length_m"]
    upper_arm = stats["bones"]["ShoulderLeft-ElbowLeft"]
    assert 0.2 < upper_arm["length_m"] < 0.4 and upper_arm["spread_m"] < 0.03

    stale = admin.post(f"/api/workers/{wid}/segments", json={"session_id": row["id"], "version": 1})
    assert stale.status_code == 409  # the first measurement stays
    assert admin.get(f"/api/workers/{wid}").json()["version"] == w["version"]
    audit = admin.get("/api/audit", params={"entity": "worker", "entity_id": wid}).json()
    entries = audit["data"] if isinstance(audit, dict) else audit
    assert any(e["action"] == "measure" and "segment_lengths_m" in e["changes"] for e in entries)

    # editing the entered data keeps the measurement
    edit = admin.put(f"/api/workers/{wid}", json=WORKER | {"mass_kg": 79, "version": w["version"]})
    assert edit.status_code == 200 and edit.json()["segment_stats"] == stats

    page = admin.get(f"/workers/{wid}").text
    assert "Provenance: measured" in page and f"session {row['id']}" in page
    assert "1780 mm" in page and page.count("<tr><td>") >= 24  # beside the entered stature
    upper = re.search(r"ShoulderLeft-ElbowLeft</td><td>(\d+)</td>\s*<td>(\d+)</td>", page)
    assert upper is not None
    assert int(upper[1]) == round(upper_arm["length_m"] * 1000)
    assert int(upper[2]) == upper_arm["frames"]


def test_only_the_workers_own_sessions_and_the_form(
    expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    other = expert.post("/api/workers", json=WORKER | {"code": "W-999"}).json()
    wrong = expert.post(
        f"/api/workers/{other['id']}/segments", json={"session_id": row["id"], "version": 1}
    )
    assert wrong.status_code == 422 and "not a session of worker W-999" in wrong.json()["error"]
    assert wrong.json()["errors"][0]["loc"] == "session_id"
    missing = expert.post(
        f"/api/workers/{other['id']}/segments", json={"session_id": 12345, "version": 1}
    )
    assert missing.status_code == 422 and "no session with id 12345" in missing.json()["error"]
    bad = expert.post(f"/api/workers/{other['id']}/segments", json={"session_id": "x"})
    assert bad.status_code == 422
    assert expert.get(f"/api/workers/{other['id']}").json()["segment_stats"] is None
    assert "No sessions of this worker yet" in expert.get(f"/workers/{other['id']}").text

    wid = row["worker_id"]
    page = expert.get(f"/workers/{wid}").text
    assert 'id="measure-segments"' in page and f'<option value="{row["id"]}"' in page
    token = expert.headers["X-CSRF-Token"]
    form = {"csrf_token": token, "version": "1", "session_id": str(row["id"])}
    done = expert.post(f"/workers/{wid}/segments", data=form)
    assert done.status_code == 303 and done.headers["location"] == f"/workers/{wid}"
    assert expert.get(f"/api/workers/{wid}").json()["segments_session_id"] == row["id"]
    again = expert.post(f"/workers/{wid}/segments", data=form)
    assert again.status_code == 409 and "changed by someone else" in again.text
    wrong_form = form | {"version": "2", "session_id": "abc"}
    shown = expert.post(f"/workers/{wid}/segments", data=wrong_form)
    assert shown.status_code == 422 and 'class="error"' in shown.text
