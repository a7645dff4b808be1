"""Session playback: the analysed skeleton per frame from the stored recording, on the plots'
time axis; bad windows are 422; the page carries the player and the plots' cursor mapping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.web.conftest import add_user, login, make_recording
from tests.web.test_analysis import imported
from tracking.body import BONES
from web.sessions import playback


def test_frames_are_the_analysed_skeleton_on_the_plots_time_axis(
    app: FastAPI, expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    a = expert.get(f"/api/sessions/{row['id']}/analysis").json()
    r = expert.get(f"/api/sessions/{row['id']}/frames")
    assert r.status_code == 200, r.text
    d = r.json()
    n = a["result"]["frames"]
    assert d["frame"] == "world" and d["skeleton"] == a["skeleton"]
    assert d["n_frames"] == n == len(d["joints"]) == len(d["t_s"]) == len(d["timestamp_ns"])
    assert d["index"] == list(range(n)) and d["bones"] == BONES.tolist()
    assert d["t_s"][0] == 0.0 and abs(d["t_s"][-1] - d["duration_s"]) < 1e-3
    ts = np.array(d["timestamp_ns"])
    assert ts.dtype == np.int64 and np.all(np.diff(ts) > 0)
    np.testing.assert_allclose((ts - ts[0]) / 1e9, d["t_s"], atol=1e-4)
    assert all(len(f) == 25 for f in d["joints"])
    head = np.array([f[3] for f in d["joints"] if f[3] is not None])
    assert len(head) > 0.9 * n and 1.4 < np.median(head[:, 1]) < 2.0  # metres, y up
    for k in a["key_frames"]:  # the key frames are this skeleton at these times
        i = k["frame"]
        assert abs(d["t_s"][i] - k["time_s"]) < 1e-3, k["label"]
        for p, q in zip(d["joints"][i], k["positions"], strict=True):
            assert (p is None) == (q is None)
            if p is not None:
                np.testing.assert_allclose(p, q, atol=2e-4)

    step = expert.get(f"/api/sessions/{row['id']}/frames", params={"step": 4}).json()
    assert step["index"] == list(range(0, n, 4)) and step["joints"][1] == d["joints"][4]
    part = expert.get(
        f"/api/sessions/{row['id']}/frames", params={"start_s": 2, "stop_s": 3.5}
    ).json()
    assert part["t_s"] and 2 <= part["t_s"][0] < 2.05 and 3.45 < part["t_s"][-1] <= 3.5

    add_user(app, "otto")  # another expert sees every session, as everywhere in the app
    other = login(app, "otto")
    assert other.get(f"/api/sessions/{row['id']}/frames", params={"step": 50}).status_code == 200
    assert TestClient(app).get(f"/api/sessions/{row['id']}/frames").status_code == 401
    assert expert.get("/api/sessions/999/frames").status_code == 404

    page = expert.get(f"/sessions/{row['id']}").text
    assert 'id="playback"' in page and f'data-n-frames="{n}"' in page
    assert '<script src="/static/skeleton.js"' in page and "/static/playback.js" in page
    assert page.count('data-time-axis="analysis"') == 2  # angles and scores
    assert page.count('data-time-axis="recording"') == 1  # tracked share
    assert page.count("<tr data-t=") == len(a["result"]["critical"])
    for script in ("skeleton.js", "playback.js", "live.js"):
        assert expert.get(f"/static/{script}").status_code == 200


@pytest.mark.parametrize(
    ("query", "loc", "message"),
    [
        ({"start_s": "nan"}, "start_s", "finite number"),
        ({"start_s": "-1"}, "start_s", "greater than or equal to 0"),
        ({"start_s": "99"}, "start_s", "after the skeleton's end"),
        ({"start_s": "2", "stop_s": "1"}, "stop_s", "must be after start_s"),
        ({"stop_s": "inf"}, "stop_s", "finite number"),
        ({"step": "0"}, "step", "greater than or equal to 1"),
        ({"step": "two"}, "step", "valid integer"),
    ],
)
def test_bad_windows_are_422_with_the_reason(
    expert: TestClient, recording_file: Path, query: dict[str, str], loc: str, message: str
) -> None:
    from tests.web.test_sessions_assessments import setup_ids, upload

    sid, wid = setup_ids(expert)
    row = upload(expert, recording_file, sid, wid).json()  # type: ignore[attr-defined]
    r = expert.get(f"/api/sessions/{row['id']}/frames", params=query)
    assert r.status_code == 422, r.text
    body = r.json()
    assert message in body["error"] and body["errors"][0]["loc"] == loc


def test_one_camera_is_levelled_onto_its_floor_and_large_asks_are_refused(
    expert: TestClient, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from tests.web.test_sessions_assessments import setup_ids, upload
    from tracking.recording import write_recording

    rec = make_recording(n_frames=90, seed=4)  # two cameras, no poses: camera k0 alone
    path = tmp_path / "one.etrec"
    write_recording(path, rec)
    sid, wid = setup_ids(expert)
    row = upload(expert, path, sid, wid).json()  # type: ignore[attr-defined]
    d = expert.get(f"/api/sessions/{row['id']}/frames").json()
    assert d["skeleton"].startswith("camera k0, camera space") and "levelled" in d["frame"]
    cam = rec.streams["k0"].positions.astype(float)  # floor plane (0, 1, 0, 1): 1 m below
    got = np.array(d["joints"], dtype=float)
    np.testing.assert_allclose(got, cam + np.array([0.0, 1.0, 0.0]), atol=1e-4)

    monkeypatch.setattr(playback, "MAX_FRAMES", 40)
    r = expert.get(f"/api/sessions/{row['id']}/frames")
    assert r.status_code == 422 and "use step >= 3" in r.json()["error"]
    assert len(expert.get(f"/api/sessions/{row['id']}/frames?step=3").json()["index"]) == 30
