"""The sheet says which vertical its angles were measured against, and warns when it is wrong.

A real Azure Kinect recording (no floor estimate, camera tilted down at the person): the
analysis measures against the skeleton's standing vertical and the sheet says so; the same
recording turned upside down under a floor plane that says "+y is up" is warned about.
"""

from __future__ import annotations

import html
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from tests.conftest import shared_data
from tests.web.test_analysis import imported
from tracking.recording import Recording, write_recording
from tracking.sources.azure_csv import read_azure_csv

SET = "azure-kinect-two-view/471EF1/azure/02_master/positions_3d.csv"


def _one_camera(tmp_path: Path, *, upside_down: bool) -> Path:
    rec = read_azure_csv([shared_data(SET)])
    sid, stream = next(iter(rec.streams.items()))
    if upside_down:
        # 180 deg about the optical axis; a floor plane that calls the camera's +y up.
        flip = np.array([-1.0, -1.0, 1.0], dtype=np.float32)
        floor = np.tile([0.0, 1.0, 0.0, 1.5], (stream.n_frames, 1))
        stream = replace(stream, positions=stream.positions * flip, floor_plane=floor)
    out = tmp_path / ("flipped.etrec" if upside_down else "azure.etrec")
    write_recording(out, Recording(rec.sensors[:1], {sid: stream}, meta=dict(rec.meta)))
    return out


def _sheet_page(client: TestClient, path: Path) -> tuple[dict[str, object], str]:
    row = imported(client, path)
    a = client.get(f"/api/sessions/{row['id']}/analysis").json()
    assert a["status"] == "done", a["error"]
    sheet = client.post("/api/assessments", json={"session_id": row["id"]}).json()
    return a["result"]["vertical"], html.unescape(client.get(f"/assessments/{sheet['id']}").text)


def test_no_floor_plane_the_sheet_names_the_skeletons_vertical(
    expert: TestClient, tmp_path: Path
) -> None:
    vertical, page = _sheet_page(expert, _one_camera(tmp_path, upside_down=False))
    source = str(vertical["source"])
    assert source.startswith("the skeleton's standing vertical (camera ")
    assert "has no floor plane" in source and "standing frames" in source
    # The camera's own +y is 9-14 deg off there: the up used is not it.
    up = np.array(vertical["up"], dtype=float)
    assert np.degrees(np.arccos(abs(up[1]))) > 5.0
    assert vertical["warnings"] == [] and not vertical["upside_down"]
    # The page words the stored source for people (± and ° instead of +- and deg).
    shown = source.replace("+-", "±").replace(" deg at", "° at")
    assert f"Vertical: {shown}" in page, source
    assert re.search(r"standing vertical is 0(\.\d)?° from it", page)
    assert "stands on its head" not in page


def test_an_upside_down_skeleton_is_warned_about_on_the_sheet(
    expert: TestClient, tmp_path: Path
) -> None:
    vertical, page = _sheet_page(expert, _one_camera(tmp_path, upside_down=True))
    assert vertical["upside_down"] is True
    assert str(vertical["source"]).startswith("the floor clip plane of camera ")
    warnings = [str(w) for w in vertical["warnings"]]  # type: ignore[attr-defined]
    assert len(warnings) == 1 and "stands on its head" in warnings[0]
    assert f"Warning: {warnings[0]}" in page
