"""The ergonomics engine wired in: a simulated recording is fused, analysed and fills the sheet."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlmodel import Session

from tests.web.conftest import WORKER, write_bodiless_recording
from tests.web.test_sessions_assessments import upload
from web.analysis.engine import station_input
from web.stations.models import Station, Task
from web.workers.models import Worker

ROOF = {
    "plant": "Leipzig",
    "line": "FA2",
    "name": "Roof antenna",
    "cycle_time_s": 60,
    "tasks": [
        {"name": "mount antenna", "load_kg": 0.4, "force_n": 30, "frequency_per_h": 60},
        {"name": "battery module", "load_kg": 12, "frequency_per_h": 60, "coupling": "fair"},
    ],
    # the simulated worker reaches overhead: left hand at about (0.38, 2.13, 0.30) m
    "target_points": [{"name": "antenna mount", "x_m": 0.4, "y_m": 2.1, "z_m": 0.3}],
}


def imported(client: TestClient, path: Path) -> dict[str, Any]:
    sid = client.post("/api/stations", json=ROOF).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    response = upload(client, path, sid, wid)
    assert response.status_code == 201, response.text  # type: ignore[attr-defined]
    return response.json()  # type: ignore[attr-defined,no-any-return]


def test_an_import_is_fused_analysed_and_fills_the_sheet(
    expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    a = expert.get(f"/api/sessions/{row['id']}/analysis").json()
    assert a["status"] == "done", a["error"]
    # Fused with the rig's accepted registration, named; never with the simulation's truth.
    assert a["skeleton"].startswith("fused from kinect-1, kinect-2 with registration ")
    assert a["result"]["frames"] > 200 and a["result"]["station"]["cycle_time_s"] == 60
    assert a["result"]["lifts"][0]["name"] == "battery module"  # > 3 kg: screened as a lift
    assert a["key_frames"] and all(len(k["positions"]) == 25 for k in a["key_frames"])

    sheet = expert.post("/api/assessments", json={"session_id": row["id"]}).json()
    f = sheet["fields"]
    assert 1 <= f["rula.score"]["value"] <= 7 and f["rula.score"]["provenance"] == "derived"
    assert "entered or assumed: wrist, wrist twist" in f["rula.score"]["note"]  # wrist: default
    # mount antenna: 0.4 kg but 30 N, the weight of 3.06 kg: the force is scored
    assert "force/load (derived from entered force)" in f["rula.score"]["note"]
    assert "load (derived from entered force)" in f["reba.score"]["note"]
    rula_load = a["result"]["provenance"]["rula"]["force_load"]
    assert "derived from entered force (N / g) in: mount antenna" in rula_load
    assert any(
        n.startswith("mount antenna: the force 30 N is scored as 3.06 kg")
        for n in a["result"]["mapping_notes"]
    )
    assert 1 <= f["reba.score"]["value"] <= 15 and 1 <= f["owas.class"]["value"] <= 4
    assert f["reach.result"]["value"] == "1 of 1", f["reach.result"]
    assert f["eaws.force_points"] == {  # a default is named a default, never "entered"
        "value": 0.0,
        "provenance": "default",
        "note": "not entered at the station: the method's default, to check",
    }
    assert f["station.tasks"]["provenance"] == "entered"
    assert f["station.tasks"]["value"] == (
        "mount antenna: 0.4 kg, 30 N, 60/h; battery module: 12 kg, 0 N, 60/h, coupling fair"
    )
    assert f["expert.rating"]["value"] is None and "traffic light" in f["expert.rating"]["note"]

    page = expert.get(f"/assessments/{sheet['id']}").text
    assert page.count('class="plot skeleton"') == len(a["key_frames"])
    assert (
        "Joint angles" in page
        and "RULA grand score per frame" in page
        and "Critical postures" in page
    )
    for name in ("tracking", "angles", "rula", "reba", "owas"):
        svg = expert.get(f"/api/sessions/{row['id']}/plots/{name}.svg")
        assert svg.status_code == 200 and svg.text.startswith("<svg"), name
    assert expert.get(f"/api/sessions/{row['id']}/plots/nope.svg").status_code == 404
    assert expert.get(f"/api/sessions/{row['id']}/key-frames/0.svg").text.startswith("<svg")
    assert expert.get(f"/api/sessions/{row['id']}/key-frames/99.svg").status_code == 404


def test_task_marks_reanalyse_until_a_sheet_is_final(
    expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    bad = expert.put(
        f"/api/sessions/{row['id']}/task-marks",
        json={"version": 1, "marks": [{"name": "x", "start_s": 3, "end_s": 1}]},
    )
    assert bad.status_code == 422 and "must be after" in bad.text
    marks = [
        {"name": "mount antenna", "start_s": 0.0, "end_s": 4.0},
        {"name": "screwing", "start_s": 4.0, "end_s": 8.0},
    ]
    ok = expert.put(f"/api/sessions/{row['id']}/task-marks", json={"version": 1, "marks": marks})
    assert ok.status_code == 200, ok.text
    names = [s["task"]["name"] for s in ok.json()["result"]["summaries"]]
    assert names == ["mount antenna", "screwing"]
    stale = expert.put(f"/api/sessions/{row['id']}/task-marks", json={"version": 1, "marks": []})
    assert stale.status_code == 409

    sheet = expert.post("/api/assessments", json={"session_id": row["id"]}).json()
    assert expert.post(f"/api/assessments/{sheet['id']}/finalize", json={"version": 1}).is_success
    frozen = expert.post(f"/api/sessions/{row['id']}/analysis")
    assert frozen.status_code == 409 and "final" in frozen.json()["error"]


def test_cameras_without_poses_are_not_fused_and_no_skeleton_fails_but_keeps_the_session(
    expert: TestClient, recording_file: Path, tmp_path: Path
) -> None:
    row = imported(expert, recording_file)  # two cameras, no poses known
    a = expert.get(f"/api/sessions/{row['id']}/analysis").json()
    assert a["status"] == "done" and "not fused: no accepted registration" in a["skeleton"]

    path = write_bodiless_recording(tmp_path / "nobody.etrec")
    wid = expert.post("/api/workers", json=WORKER | {"code": "W-2"}).json()["id"]
    response = upload(expert, path, row["station_id"], wid)
    assert response.status_code == 201, response.text  # type: ignore[attr-defined]
    sid = response.json()["id"]  # type: ignore[attr-defined]
    failed = expert.get(f"/api/sessions/{sid}/analysis").json()
    assert failed["status"] == "failed" and "no body frames" in failed["error"]
    assert (
        "The analysis failed: the recording holds no body frames"
        in expert.get(f"/sessions/{sid}").text
    )
    sheet = expert.post("/api/assessments", json={"session_id": sid}).json()
    assert sheet["fields"]["rula.score"] == {
        "value": None,
        "provenance": "missing",
        "note": "not analysed yet",
    }


def test_station_records_become_entered_engine_input(app: FastAPI) -> None:
    station = Station(
        plant="P",
        line="L",
        name="S",
        cycle_time_s=58,
        room_transform=[1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
        target_points=[{"name": "t", "x_m": 1.0, "y_m": 1.4, "z_m": 0.0}],
        tasks=[
            Task(name="screw", load_kg=1.5),
            Task(name="battery", load_kg=12, frequency_per_h=90),
        ],
    )
    worker = Worker(code="W", stature_mm=1650, mass_kg=60, sex="female")
    with Session(app.state.engine):
        st, notes = station_input(station, worker)
    assert st.cycle_time_s == 58 and st.gender == "f" and st.body_height_m == 1.65
    assert st.defaults.load_kg == 1.5 and "screw" in notes[0]
    assert [(x.name, x.weight_kg, x.frequency_per_min) for x in st.lifts] == [("battery", 12, 1.5)]
    assert st.targets[0].position_m == (0.5, 1.4, 0.0)  # scene → room: minus the 0.5 m shift


def test_a_task_force_is_scored_as_its_load_where_it_outweighs_it(app: FastAPI) -> None:
    from web.analysis.engine import TaskMark

    push = Task(name="push", load_kg=1.0, force_n=120.0)  # 12.24 kg as weight
    hold = Task(name="hold", load_kg=2.0, force_n=19.0)  # 1.94 kg: the load decides
    station = Station(plant="P", line="L", name="S", cycle_time_s=60, tasks=[push, hold])
    worker = Worker(code="W", stature_mm=1750, mass_kg=75, sex="male")
    marks = [TaskMark("push", 0.0, 2.0), TaskMark("hold", 2.0, 4.0)]
    with Session(app.state.engine):
        st, notes = station_input(station, worker, marks)
    by_name = {t.name: t for t in st.tasks}
    assert by_name["push"].scored_load_kg == 120.0 / 9.80665 and by_name["push"].force_decides
    assert by_name["push"].scored_load().provenance == "derived"
    assert by_name["hold"].scored_load_kg == 2.0 and not by_name["hold"].force_decides
    assert by_name["hold"].scored_load().provenance == "entered"
    assert [n for n in notes if "derived from entered force" in n] == [
        "push: the force 120 N is scored as 12.24 kg (force / 9.80665 m/s², more than its "
        "1 kg load): RULA force/load, REBA load/force and OWAS load derived from entered force"
    ]
    assert st.lifts == ()  # a force is no lift


def test_seed_demo_makes_the_paper_stations_and_analysed_sessions(tmp_path: Path) -> None:
    from tests.web.conftest import simulate_workshop
    from web.demo_seed import STATION_NAMES, seed_demo
    from web.settings import Settings

    settings = Settings(data_dir=tmp_path / "demo")
    out = seed_demo(settings, {"Roof antenna": simulate_workshop(6.0)})
    assert list(out["stations"]) == list(STATION_NAMES) and set(out["workers"]) == {
        "W-101",
        "W-102",
    }
    assert out["analysis"] == {"Roof antenna": "done"}
    # The demo rig has an accepted registration (its notes say what it is); the session is
    # fused with it, and the analysis names it.
    from web import db
    from web.analysis.service import get_analysis
    from web.rig.service import history

    engine = db.make_engine(settings)
    with Session(engine) as session:
        regs = history(session)
        assert len(regs) == 1 and "demo rig" in regs[0].notes
        a = get_analysis(session, out["sessions"]["Roof antenna"])
        assert a is not None and a.skeleton.startswith(
            f"fused from kinect-1, kinect-2 with registration {regs[0].id}"
        )
    engine.dispose()
    again = seed_demo(settings, {"Battery assembly": simulate_workshop(6.0)})
    assert again["stations"] == out["stations"] and again["workers"] == out["workers"]
    assert again["sessions"]["Battery assembly"] != out["sessions"]["Roof antenna"]
    try:
        seed_demo(settings, {"Paint shop": simulate_workshop(2.0)})
    except ValueError as exc:
        assert "unknown demo station" in str(exc)
    else:
        raise AssertionError("an unknown station must be refused")


def test_a_tasks_expert_inputs_reach_the_engine_and_say_entered_or_default(app: FastAPI) -> None:
    from web.analysis.engine import TaskMark

    screw = Task(name="screw", load_kg=1.0, wrist_bend_deg=25.0, load_pattern="repeated")
    sit = Task(
        name="sit",
        load_kg=0.5,
        seated=True,
        back_support=True,
        arm_supported=True,
        coupling="poor",
        wrist_deviated=True,
        shock=True,
        muscle_use=False,
    )
    lift = Task(name="battery", load_kg=12.0, coupling="unacceptable")
    station = Station(plant="P", line="L", name="S", cycle_time_s=60, tasks=[screw, sit, lift])
    worker = Worker(code="W", stature_mm=1750, mass_kg=75, sex="male")
    marks = [TaskMark("screw", 0.0, 2.0), TaskMark("sit", 2.0, 4.0)]
    with Session(app.state.engine):
        st, _ = station_input(station, worker, marks)
    by_name = {t.name: t for t in st.tasks}
    s, t = by_name["screw"], by_name["sit"]
    assert (s.wrist_bend_deg, s.load_pattern, s.coupling, s.seated) == (
        25.0,
        "repeated",
        "good",
        False,
    )
    assert s.sourced("wrist_bend_deg").provenance == "entered"
    assert s.sourced("coupling").note == "default"  # left empty: the engine's default, said so
    assert (t.seated, t.back_support, t.arm_supported, t.coupling) == (True, True, True, "poor")
    assert (t.wrist_deviated, t.shock, t.muscle_use, t.rapid_changes) == (True, True, False, False)
    assert t.sourced("muscle_use").provenance == "entered"
    assert s.muscle_use is None  # not entered: derived from the motion
    assert (by_name["screw"].start_s, by_name["screw"].end_s) == (0.0, 2.0)
    (battery,) = st.lifts
    assert battery.coupling == "poor"  # REBA's "unacceptable" is NIOSH's worst, "poor"
    assert "coupling" in battery.entered_fields


def test_the_engine_fuses_with_the_registration_clocks_and_never_the_truth(
    sim_recording_path: Path,
) -> None:
    """The sensors' clocks run seconds apart: fused with the accepted registration's clocks,
    the worker is one track over the whole recording; the recording's own ground truth (here
    only to build the registration a surveyed rig would have) changes nothing."""
    from dataclasses import replace

    from tracking.recording import read_recording
    from tracking.sync import ClockModel
    from web.analysis.engine import worker_skeleton

    rec = read_recording(sim_recording_path)
    truth = rec.truth
    assert truth is not None
    ids = list(rec.streams)
    ref = truth.sensors[ids[0]]
    poses = {s: truth.sensors[s].cam_to_world for s in ids}
    clocks = {
        s: ClockModel(
            (truth.sensors[s].clock_offset_ns + truth.sensors[s].latency_ns)
            - (ref.clock_offset_ns + ref.latency_ns)
        )
        for s in ids
    }
    with_clocks = worker_skeleton(rec, poses, "registration 7", clocks)
    blind = worker_skeleton(replace(rec, truth=None), poses, "registration 7", clocks)
    assert with_clocks.description.startswith("fused from kinect-1, kinect-2 with registration 7")
    assert len(with_clocks.series) == len(blind.series)
    span_s = (
        int(with_clocks.series.timestamp_ns[-1]) - int(with_clocks.series.timestamp_ns[0])
    ) / 1e9
    assert span_s > 7.0  # the 8 s recording, one track
    assert not [i for i in with_clocks.issues if i["kind"] == "sensor_silent"]
    # Without an accepted registration nothing is fused, truth or not.
    alone = worker_skeleton(rec)
    assert "not fused: no accepted registration" in alone.description
