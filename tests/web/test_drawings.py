"""Kept drawings (``web.analysis.drawn``) are never stale, and plot URLs revalidate (ETag/304)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import sqlalchemy as sa
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlmodel import Session, col, select

from tests.web.conftest import STATION, WORKER, add_user, login, overwrite_scores
from tests.web.test_sessions_assessments import upload
from web.analysis import service as views
from web.analysis.models import SessionAnalysis
from web.app import create_app
from web.kept import Kept
from web.settings import Settings


def imported(client: TestClient, path: Path) -> dict[str, Any]:
    made = client.post("/api/stations", json=STATION)
    assert made.status_code == 201, made.text
    sid = made.json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    response = upload(client, path, sid, wid)
    assert response.status_code == 201, response.text  # type: ignore[attr-defined]
    return response.json()  # type: ignore[attr-defined,no-any-return]


def stored_analysis(app: FastAPI, session_id: int) -> SessionAnalysis:
    with Session(app.state.engine) as session:
        query = select(SessionAnalysis).where(SessionAnalysis.session_id == session_id)
        return session.exec(query).one()


def test_a_changed_analysis_is_drawn_again_whoever_changed_it(
    app: FastAPI, expert: TestClient, recording_file: Path
) -> None:
    changed_behind_the_apps_back(app, expert, recording_file)


def test_the_same_on_postgresql(postgres_url: str, tmp_path: Path, recording_file: Path) -> None:
    settings = Settings(data_dir=tmp_path / "data", database_url=postgres_url, cookie_secure=False)
    app = create_app(settings)
    add_user(app, "eva")
    changed_behind_the_apps_back(app, login(app, "eva"), recording_file)
    app.state.engine.dispose()


def changed_behind_the_apps_back(app: FastAPI, expert: TestClient, recording_file: Path) -> None:
    """Draw, change the stored analysis outside the app, and see it drawn anew."""
    row = imported(expert, recording_file)
    before = expert.get(f"/api/sessions/{row['id']}/plots/rula.svg").text
    page = expert.get(f"/sessions/{row['id']}").text
    assert before.startswith("<svg") and before in page  # the page shows the kept drawing

    # Another server process (or any code path) changes the stored analysis: the scores become
    # constant. The drawings kept from before must not be served for it.
    with Session(app.state.engine) as session:
        assert overwrite_scores(session, {"rula": 7, "reba": 15, "owas": 4}).session_id == row["id"]
    expected = views.rula_svg(stored_analysis(app, row["id"]))
    assert expected != before
    after = expert.get(f"/api/sessions/{row['id']}/plots/rula.svg").text
    assert after == expected
    page = expert.get(f"/sessions/{row['id']}").text
    assert expected in page and before not in page


def test_task_marks_reanalyse_and_the_pages_show_the_new_analysis(
    app: FastAPI, expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    sheet = expert.post("/api/assessments", json={"session_id": row["id"]}).json()
    old = stored_analysis(app, row["id"])
    first = expert.get(f"/assessments/{sheet['id']}").text
    assert views.angles_svg(old) in first

    marks = [{"name": "overhead only", "start_s": 0.5, "end_s": 3.5}]
    ok = expert.put(f"/api/sessions/{row['id']}/task-marks", json={"version": 1, "marks": marks})
    assert ok.status_code == 200, ok.text
    new = stored_analysis(app, row["id"])
    assert new.result != old.result
    for url in (f"/sessions/{row['id']}", f"/assessments/{sheet['id']}"):
        text = expert.get(url).text
        for draw in (
            views.tracking_svg,
            views.angles_svg,
            views.rula_svg,
            views.reba_svg,
            views.owas_svg,
        ):
            assert draw(new) in text, (url, draw.__name__)
        for k in views.key_frame_views(new):
            assert k["svg"] in text, url
    assert "overhead only" in expert.get(f"/sessions/{row['id']}").text


def test_a_draft_sheet_page_shows_each_edit(expert: TestClient, recording_file: Path) -> None:
    row = imported(expert, recording_file)
    sheet = expert.post("/api/assessments", json={"session_id": row["id"]}).json()
    url = f"/assessments/{sheet['id']}"
    assert "red, redesign the station" not in expert.get(url).text
    for version, measures in ((1, "raise the roof fixture"), (2, "red, redesign the station")):
        edit = {"version": version, "entered": {"expert.measures": measures}, "notes": measures}
        assert expert.patch(f"/api/assessments/{sheet['id']}", json=edit).is_success
        page = expert.get(url).text
        assert measures in page
    assert "raise the roof fixture" not in page


def test_plot_urls_revalidate_with_their_etag(
    app: FastAPI, expert: TestClient, anonymous: TestClient, recording_file: Path
) -> None:
    row = imported(expert, recording_file)
    for url in (
        f"/api/sessions/{row['id']}/plots/rula.svg",
        f"/api/sessions/{row['id']}/plots/tracking.svg",
        f"/api/sessions/{row['id']}/key-frames/0.svg",
    ):
        first = expert.get(url)
        assert first.status_code == 200 and first.text.startswith("<svg"), url
        etag = first.headers["etag"]
        assert etag.startswith('"') and first.headers["cache-control"] == "private, no-cache"
        for header in (etag, f"W/{etag}", f'"other", {etag}', "*"):
            again = expert.get(url, headers={"If-None-Match": header})
            assert again.status_code == 304 and again.content == b"", (url, header)
            assert again.headers["etag"] == etag
        assert expert.get(url, headers={"If-None-Match": '"other"'}).text == first.text
        # revalidating still needs a login, and tells nothing without one
        denied = anonymous.get(url, headers={"If-None-Match": etag})
        assert denied.status_code == 401 and "etag" not in denied.headers
    # pages themselves stay uncached
    assert expert.get(f"/sessions/{row['id']}").headers["cache-control"] == "no-store"


def test_the_etag_follows_the_drawing(
    app: FastAPI, expert: TestClient, recording_file: Path
) -> None:
    row = imported(expert, recording_file)
    url = f"/api/sessions/{row['id']}/plots/tracking.svg"
    first = expert.get(url)
    with Session(app.state.engine) as session:
        a = session.exec(
            select(SessionAnalysis).where(SessionAnalysis.session_id == row["id"])
        ).one()
        tracking = {"k0": {"t_s": [0.0, 1.0, 2.0], "share": [1.0, 0.5, 1.0]}}
        session.execute(
            sa.update(SessionAnalysis)
            .where(col(SessionAnalysis.id) == a.id)
            .values(timeline=a.timeline | {"tracking": tracking})
        )
        session.commit()
    changed = expert.get(url, headers={"If-None-Match": first.headers["etag"]})
    assert changed.status_code == 200 and changed.text != first.text
    assert changed.headers["etag"] != first.headers["etag"]
    assert expert.get(url, headers={"If-None-Match": changed.headers["etag"]}).status_code == 304

    # without its analysis the tracking plot is drawn from the recording file, on the
    # recording's own time axis (the analysed one shares the analysis' axis): another drawing,
    # another ETag, and the same again on the next view
    with Session(app.state.engine) as session:
        session.execute(
            sa.delete(SessionAnalysis).where(col(SessionAnalysis.session_id) == row["id"])
        )
        session.commit()
    unanalysed = expert.get(url)
    assert 'data-time-axis="recording"' in unanalysed.text
    assert 'data-time-axis="analysis"' in first.text
    assert unanalysed.headers["etag"] != first.headers["etag"]
    again = expert.get(url, headers={"If-None-Match": unanalysed.headers["etag"]})
    assert again.status_code == 304
    assert expert.get(f"/api/sessions/{row['id']}/plots/rula.svg").status_code == 404
    assert expert.get(f"/sessions/{row['id']}").text.count("<svg") == 1


def test_sessions_list_names_station_and_worker(expert: TestClient, recording_file: Path) -> None:
    row = imported(expert, recording_file)
    page = expert.get("/sessions").text
    assert f'href="/sessions/{row["id"]}"' in page
    assert STATION["name"] in page and WORKER["code"] in page and "1 sessions" in page


def test_drawings_are_bounded_least_recently_used_first() -> None:
    drawings: Kept[str] = Kept(max_items=2)
    made: list[str] = []

    def draw(key: str) -> str:
        made.append(key)
        return f"<svg>{key}</svg>"

    assert drawings.get("a", lambda: draw("a")) == "<svg>a</svg>"
    drawings.get("b", lambda: draw("b"))
    assert drawings.get("a", lambda: draw("a")) == "<svg>a</svg>"  # kept; now the newest
    drawings.get("c", lambda: draw("c"))  # drops b, the least recently used
    drawings.get("a", lambda: draw("a"))
    drawings.get("b", lambda: draw("b"))
    assert made == ["a", "b", "c", "b"] and len(drawings) == 2
    assert (drawings.hits, drawings.misses) == (2, 4)
