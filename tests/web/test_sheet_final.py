"""A signed-off sheet is a frozen document: later edits of its station or worker change
neither its page nor its PDF; a revision is a new draft with the records as they are now."""

from __future__ import annotations

import re
import subprocess
from datetime import UTC, datetime
from pathlib import Path

from fastapi import FastAPI

from tests.conftest import system_tool
from tests.web.conftest import WORKER, add_user, login
from tests.web.test_analysis import ROOF, imported
from web.assessments.frozen import freeze, thaw
from web.auth.models import Role


def main_of(html: str) -> str:
    """The page's ``<main>`` without the per-login CSRF token."""
    body = html[html.index("<main>") : html.index("</main>")]
    return re.sub(r'name="csrf_token" value="[^"]*"', "", body)


def pdf_text(pdf: bytes, tmp_path: Path, name: str) -> str:
    path = tmp_path / name
    path.write_bytes(pdf)
    return subprocess.run(
        ["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True
    ).stdout


def test_a_final_sheet_does_not_change_after_a_station_edit(
    app: FastAPI, sim_recording_file: Path, tmp_path: Path
) -> None:
    system_tool("pdftotext", "poppler-utils")
    add_user(app, "root", Role.ADMIN)
    admin = login(app, "root")
    row = imported(admin, sim_recording_file)
    sheet = admin.post("/api/assessments", json={"session_id": row["id"]}).json()
    aid = sheet["id"]
    signed = admin.post(f"/api/assessments/{aid}/finalize", json={"version": 1})
    assert signed.status_code == 200, signed.text
    page_before = main_of(admin.get(f"/assessments/{aid}").text)
    assert "Roof antenna" in page_before and "Critical postures" in page_before
    pdf_before = pdf_text(admin.get(f"/api/assessments/{aid}/pdf").content, tmp_path, "a.pdf")

    station = admin.get(f"/api/stations/{row['station_id']}").json()
    edit = {**ROOF, "name": "Renamed station", "cycle_time_s": 90, "version": station["version"]}
    assert admin.put(f"/api/stations/{row['station_id']}", json=edit).status_code == 200
    worker = admin.get(f"/api/workers/{row['worker_id']}").json()
    wedit = {**WORKER, "code": "W-999", "version": worker["version"]}
    assert admin.put(f"/api/workers/{row['worker_id']}", json=wedit).status_code == 200

    page_after = main_of(admin.get(f"/assessments/{aid}").text)
    assert page_after == page_before  # heading, tables, plots, key frames: all as signed
    assert "Renamed station" not in page_after and "W-999" not in page_after
    pdf_after = pdf_text(admin.get(f"/api/assessments/{aid}/pdf").content, tmp_path, "b.pdf")
    assert "Renamed station" not in pdf_after and "Roof antenna" in pdf_after
    assert pdf_after.replace(" ", "") == pdf_before.replace(" ", "")

    revision = admin.post(f"/api/assessments/{aid}/revisions")
    assert revision.status_code == 201
    draft = admin.get(f"/assessments/{revision.json()['id']}").text
    assert "Roof antenna" in draft  # the revision starts from the signed values ...
    final_again = admin.get(f"/api/assessments/{aid}").json()
    assert final_again["status"] == "final" and final_again["version"] == 2  # ... the final stays


def test_a_frozen_document_reads_its_drawings_in_the_readers_language() -> None:
    """Drawn at sign-off in each language, read back in the reader's; a document signed
    before drawings were kept per language gives every reader its signer's."""
    signed = datetime(2026, 1, 2, tzinfo=UTC)
    context = {
        "row": {"id": 1},
        "plots": {"rula": "<svg>RULA grand score</svg>"},
        "key_frames": [],
        "critical": [],
        "drawn": {
            "en": {"plots": {"rula": "<svg>RULA grand score</svg>"}},
            "de": {"plots": {"rula": "<svg>RULA-Gesamtwert</svg>"}},
        },
    }
    doc = freeze(context, signed_at=signed)
    assert thaw(doc, "de")["plots"] == {"rula": "<svg>RULA-Gesamtwert</svg>"}
    assert thaw(doc, "en")["plots"] == {"rula": "<svg>RULA grand score</svg>"}
    older = {k: v for k, v in doc.items() if k != "drawn"}
    assert thaw(older, "de")["plots"] == {"rula": "<svg>RULA grand score</svg>"}
    assert thaw(older, "de")["row"] == {"id": 1}
