"""The README's demo command, end to end: simulated rig, fusion service, registration over
HTTP, three tasks recorded live, analysed and seeded into the workshop app's database."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
from sqlmodel import Session, create_engine, select

from tracking.recording import read_recording
from tracking.registration.extrinsics import load_extrinsics

#: A bound for a hung demo, not a guess at its speed (about 3 minutes on a quiet machine).
DEMO_LIMIT_S = 1800


def test_demo_builds_the_workshop_with_filled_sheets(tmp_path: Path) -> None:
    folder = tmp_path / "demo"
    result = subprocess.run(
        [sys.executable, "-m", "tracking.cli", "demo", "--dir", str(folder), "--no-serve",
         "--dtrack", "off"],
        capture_output=True,
        text=True,
        timeout=DEMO_LIMIT_S,
        env={"COLUMNS": "200", "PATH": "/usr/bin:/bin"},
    )  # fmt: skip
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    out = result.stdout
    assert "registration accepted" in out
    # The registration, anchored in the car body's frame, against the simulator's truth.
    ext = load_extrinsics(folder / "extrinsics.json")
    assert len(ext.sensors) == 6 and ext.to_dict()["world_frame"].startswith("anchored")
    # One fused recording per task, each some seconds of one tracked person. How many frames
    # the live fusion service fuses a second depends on the machine (a loaded one skips
    # instants); that the recording covers the task does not.
    for name in ("roof-antenna", "screwing", "battery-assembly"):
        rec = read_recording(folder / f"{name}.etrec")
        stream = rec.streams["fusion"]
        assert stream.n_frames >= 30, name
        window_s = rec.meta["window_s"][1] - rec.meta["window_s"][0]
        covered_s = (stream.timestamp_ns[-1] - stream.timestamp_ns[0]) / 1e9
        assert covered_s > window_s / 2, (name, covered_s, window_s)
        neck_height = np.nanmedian(stream.positions[:, 2, 1])
        assert 1.2 < neck_height < 1.8, name
    # The web app's database holds the stations, the analysed sessions and draft sheets.
    from web.analysis.models import SessionAnalysis
    from web.assessments.models import Assessment
    from web.rig.models import RigRegistration
    from web.stations.models import Station

    dbs = list((folder / "web").glob("*.db")) + list((folder / "web").glob("*.sqlite*"))
    assert dbs, f"no database in {folder / 'web'}: {list((folder / 'web').iterdir())}"
    engine = create_engine(f"sqlite:///{dbs[0]}")
    with Session(engine) as session:
        names = {s.name for s in session.exec(select(Station)).all()}
        assert {"Roof antenna", "Screwing", "Battery assembly"} <= names
        analyses = session.exec(select(SessionAnalysis)).all()
        assert len(analyses) == 3 and all(a.status == "done" for a in analyses)
        # The findings the stations are set up for (web/demo_seed.py): the roof's antenna
        # mount out of the hands' reach, the screw point and the module seat reached.
        reached = {r["target"]: r["reached"] for a in analyses for r in a.result["reach"]}
        assert reached == {"antenna mount": False, "screw point": True, "module seat": True}
        (lift,) = next(a.result["lifts"] for a in analyses if a.result["lifts"])
        assert lift["rnle"]["li"] > 0.5 and lift["events"], lift
        assert len(session.exec(select(Assessment)).all()) == 3
        assert len(session.exec(select(RigRegistration)).all()) == 1
    engine.dispose()
    assert out.count(" done ") >= 3
