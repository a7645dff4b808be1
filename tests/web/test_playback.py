"""Session playback: the analysed skeleton per frame from the stored recording, on the plots'
time axis; bad windows are 422; the page carries the player and the plots' cursor mapping."""

from __future__ import annotations

import hashlib
import logging
from pathlib import Path

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlmodel import Session, select

from tests.web.conftest import add_user, login, make_recording
from tests.web.test_analysis import imported
from tracking.body import BONES
from tracking.recording import write_recording
from web.analysis import skeleton_file
from web.analysis.engine import Skeleton
from web.analysis.models import SessionAnalysis
from web.sessions import playback
from web.settings import Settings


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
    # One time axis: tracked share, angles and the RULA, REBA and OWAS scores.
    assert page.count('data-time-axis="analysis"') == 5
    assert page.count('data-time-axis="recording"') == 0
    assert page.count("<tr data-t=") == len(a["result"]["critical"])
    for script in ("skeleton.js", "playback.js", "live.js"):
        assert expert.get(f"/static/{script}").status_code == 200


@pytest.mark.parametrize(
    ("query", "loc", "message"),
    [
        ({"start_s": "nan"}, "start_s", "finite number"),
        ({"start_s": "-1"}, "start_s", "must be at least 0"),
        ({"start_s": "99"}, "start_s", "after the skeleton's end"),
        ({"start_s": "2", "stop_s": "1"}, "stop_s", "must be after start_s"),
        ({"stop_s": "inf"}, "stop_s", "finite number"),
        ({"step": "0"}, "step", "must be at least 1"),
        ({"step": "two"}, "step", '"two" is not a whole number'),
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


def stored_file(app: FastAPI, settings: Settings, session_id: int) -> tuple[Path, str]:
    with Session(app.state.engine) as session:
        a = session.exec(
            select(SessionAnalysis).where(SessionAnalysis.session_id == session_id)
        ).one()
        return settings.recordings_dir / a.skeleton_file, a.skeleton_sha256


def test_playback_reads_the_skeleton_the_analysis_stored_and_falls_back_when_it_is_damaged(
    app: FastAPI,
    settings: Settings,
    expert: TestClient,
    sim_recording_file: Path,
    caplog: pytest.LogCaptureFixture,
) -> None:
    row = imported(expert, sim_recording_file)
    url = f"/api/sessions/{row['id']}/frames"
    path, sha = stored_file(app, settings, row["id"])
    assert path.name == f"session-{row['id']}.etrec" and path.parent.name == "analysed"
    assert hashlib.sha256(path.read_bytes()).hexdigest() == sha
    playback.PLAYBACKS.clear()  # as after a restart
    stored = expert.get(url, params={"step": 3}).json()
    assert stored["source"] == "stored" and stored["frame"] == "world"

    # The same frames as choosing (fusing) the skeleton again from the recording.
    path.unlink()
    playback.PLAYBACKS.clear()
    with caplog.at_level(logging.WARNING, logger="web.sessions.playback"):
        again = expert.get(url, params={"step": 3})
    assert again.status_code == 200 and again.json()["source"] == "recording"
    assert "is missing" in caplog.text and f"session {row['id']}" in caplog.text
    for key in ("skeleton", "n_frames", "index", "t_s", "timestamp_ns", "states"):
        assert stored[key] == again.json()[key], key
    assert stored["recording_offset_s"] == pytest.approx(again.json()["recording_offset_s"])
    a = np.array([[[np.nan] * 3 if j is None else j for j in f] for f in stored["joints"]])
    b = np.array([[[np.nan] * 3 if j is None else j for j in f] for f in again.json()["joints"]])
    np.testing.assert_allclose(a, b, atol=2e-4)

    # Analysing again writes it again; a damaged (truncated) file is noticed, never a 500.
    assert expert.post(f"/api/sessions/{row['id']}/analysis").status_code == 200
    assert path.is_file() and stored_file(app, settings, row["id"])[1] == sha
    path.write_bytes(path.read_bytes()[:-40])
    playback.PLAYBACKS.clear()
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="web.sessions.playback"):
        damaged = expert.get(url, params={"step": 50})
    assert damaged.status_code == 200 and damaged.json()["source"] == "recording"
    assert "not the file the analysis stored" in caplog.text


def test_a_damaged_skeleton_file_with_its_own_checksum_is_refused(tmp_path: Path) -> None:
    rec = make_recording(n_frames=30)
    series = next(iter(rec.streams["k0"].tracks().values()))
    skeleton = Skeleton(series, (0.0, 1.0, 0.0), 1.0, "camera k0")
    path, sha = skeleton_file.write_temporary(tmp_path, skeleton, 0.5)
    back, offset = skeleton_file.read_skeleton(path, sha)
    assert offset == 0.5 and back.up == (0.0, 1.0, 0.0) and back.floor_offset_m == 1.0
    np.testing.assert_allclose(back.series.positions, series.positions)
    np.testing.assert_array_equal(back.series.timestamp_ns, series.timestamp_ns)
    cut = path.read_bytes()[:-40]
    path.write_bytes(cut)
    with pytest.raises(skeleton_file.StoredSkeletonError, match=r"truncated|damaged"):
        skeleton_file.read_skeleton(path, hashlib.sha256(cut).hexdigest())
    write_recording(path, rec)  # an intact recording that is not a skeleton
    with pytest.raises(skeleton_file.StoredSkeletonError, match="holds no analysed skeleton"):
        skeleton_file.read_skeleton(path, hashlib.sha256(path.read_bytes()).hexdigest())


def test_a_failed_analysis_leaves_no_skeleton_file(
    app: FastAPI, settings: Settings, expert: TestClient, tmp_path: Path
) -> None:
    from tests.web.test_sessions_assessments import setup_ids, upload

    rec = make_recording(n_frames=30)
    path = tmp_path / "ok.etrec"
    write_recording(path, rec)
    sid, wid = setup_ids(expert)
    row = upload(expert, path, sid, wid).json()  # type: ignore[attr-defined]
    stored, _ = stored_file(app, settings, row["id"])
    assert stored.is_file()
    # The recording file now holds no body (written over): analysing again fails.
    empty = make_recording(30)
    for stream in empty.streams.values():
        object.__setattr__(stream, "body_frame", stream.body_frame[:0])
        for name in ("tracking_id", "positions", "states", "orientations", "hand_states"):
            object.__setattr__(stream, name, getattr(stream, name)[:0])
    write_recording(settings.recordings_dir / f"{row['file_sha256']}.etrec", empty)
    again = expert.post(f"/api/sessions/{row['id']}/analysis")
    assert again.status_code == 200 and again.json()["status"] == "failed"
    assert not stored.exists() and stored_file(app, settings, row["id"]) == (
        settings.recordings_dir,
        "",
    )
