"""The German translation, checked everywhere at once.

Two halves: the catalogue against the code (every message the templates and the Python code
mark for translation has its German, with the same placeholders, and no German entry is left
over without a message), and what a German user reads of a workshop seeded as the demo is
(stations, a worker, two analysed sessions, a draft and a signed-off sheet, an edit after the
sign-off, an accepted rig registration with a failed pair): every page, the form errors of the
station, worker, task-window and sheet forms, the error pages, the API's refusals and the PDFs
of both sheets and of the comparison (pdftotext). Their text must hold no English: no English
function word (:data:`tests.web.test_german_pages.ENGLISH`), no message of the English
catalogue shown as it is, and no word that only the English catalogue uses (its vocabulary
less the German one's).
The English pages stay English.
"""

from __future__ import annotations

import html
import re
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar

import pytest
from babel.messages.catalog import Catalog
from babel.messages.extract import extract_from_dir
from babel.messages.frontend import parse_mapping_cfg
from babel.messages.pofile import read_po
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlmodel import Session, select

from ergonomics.anthropometry import CITATION
from tests.conftest import system_tool
from tests.web.conftest import PASSWORD, login
from tests.web.test_german_pages import (
    ENGLISH,
    PROPER_NAMES,
    STATION,
    WORKER,
    VisibleText,
    choose,
)
from tests.web.test_sessions_assessments import upload
from tests.web.test_sheet_final import pdf_text
from tracking.registration.extrinsics import Extrinsics
from web.analysis.service import PLOTS
from web.auth.models import Role, User
from web.auth.schemas import UserCreate
from web.auth.service import create_user
from web.i18n.catalog import LOCALE_DIR
from web.rig import service as rig_service

ROOT = Path(__file__).resolve().parents[2]
MAPPING = ROOT / "web" / "i18n" / "babel.cfg"
PO = LOCALE_DIR / "de" / "LC_MESSAGES" / "messages.po"


def extracted() -> dict[str, tuple[str, int]]:
    """Every message the code marks (``_``, ``N_``, ``ngettext``; the templates' ``_``), as
    ``pybabel extract -F web/i18n/babel.cfg`` finds them: msgid → (file, line)."""
    with MAPPING.open() as f:
        method_map, options_map = parse_mapping_cfg(f)
    keywords = {"_": None, "gettext": None, "ngettext": (1, 2), "N_": None}
    found: dict[str, tuple[str, int]] = {}
    for path, line, message, _comments, _context in extract_from_dir(
        str(ROOT), method_map, options_map, keywords=keywords
    ):
        msgid = message[0] if isinstance(message, tuple) else message
        if msgid:
            found.setdefault(msgid, (path, line))
    return found


#: A call with one literal message, as the Python code writes them (also inside f-strings,
#: where Babel's extraction does not look).
LITERAL_CALL = re.compile(r"""\b(?:_|N_|gettext)\(\s*(["'])((?:(?!\1)[^\\\n])+)\1\s*\)""")


def literal_calls() -> dict[str, str]:
    """Every one-literal ``_("...")`` of the Python code: message → where."""
    found: dict[str, str] = {}
    for path in sorted((ROOT / "web").rglob("*.py")):
        for n, line in enumerate(path.read_text("utf-8").splitlines(), 1):
            for m in LITERAL_CALL.finditer(line):
                if re.search(r"[A-Za-z]", m[2]):  # not a docstring's ``_("...")``
                    found.setdefault(m[2], f"{path.relative_to(ROOT)}:{n}")
    return found


class AllText(VisibleText):
    """Every text of a page but its scripts, styles, code and what the user typed into the
    text editors: notes in ``<small>``, options and the SVG drawings' ``<title>`` tooltips
    too."""

    SKIP: ClassVar[set[str]] = {"script", "style", "code", "textarea"}


def shown(html: str) -> list[str]:
    parser = AllText()
    parser.feed(html)
    return parser.parts


def german() -> Catalog:
    with PO.open("rb") as f:
        return read_po(f, locale="de")


def test_every_marked_message_has_its_german_with_the_same_placeholders() -> None:
    catalog = german()
    messages = extracted()
    assert len(messages) > 500  # the extraction found the templates and the code
    untranslated = []
    for msgid, (path, line) in messages.items():
        entry = catalog.get(msgid)
        strings = entry.string if entry is not None else ""
        if (
            entry is None
            or entry.fuzzy
            or not (all(strings) if isinstance(strings, tuple) else strings)
        ):
            untranslated.append(f"{path}:{line}: {msgid!r}")
    untranslated += [  # what extraction missed (a call inside an f-string)
        f"{where}: {msgid!r} (not extracted)"
        for msgid, where in literal_calls().items()
        if msgid not in messages
    ]
    assert not untranslated, "no German for:\n" + "\n".join(untranslated)
    # Babel's checks: each translation takes the placeholders its message gets.
    wrong = [
        f"{m.id!r}: {'; '.join(str(e) for e in errors)}" for m, errors in catalog.check() if errors
    ]
    assert not wrong, "\n".join(wrong)
    for m in catalog:
        if m.id and isinstance(m.id, str) and isinstance(m.string, str):
            named = set(re.findall(r"%\((\w+)\)", m.id))
            assert set(re.findall(r"%\((\w+)\)", m.string)) == named, (m.id, m.string)


def test_no_german_entry_is_left_over_without_its_message() -> None:
    used = set(extracted())
    stale = sorted(m.id for m in german() if m.id and isinstance(m.id, str) and m.id not in used)
    assert not stale, "entries no code uses any more:\n" + "\n".join(map(repr, stale))


#: What the German text may hold although the English catalogue uses it: the methods' and
#: standards' names, units and abbreviations, and words German shares.
SHARED = {
    "rula", "reba", "owas", "eaws", "niosh", "iso", "en", "din", "dtrack", "delmia", "vrpn",
    "kinect", "rms", "icp", "svg", "pdf", "csv", "json", "http", "id", "mm", "cm", "kg", "deg",
    "min", "max", "ok", "rwl", "li", "al", "ac", "hm", "vm", "dm", "am", "fm", "lc",
    "p5", "p50", "p95", "mib", "api", "url", "sse", "csrf",
}  # fmt: skip


def vocabulary() -> set[str]:
    """The words the English catalogue uses and the German one never does, lower case."""
    catalog = german()

    def words(text: str) -> set[str]:
        text = re.sub(r"%\(\w+\)[sdfr]|%[sdfr]|\{[^}]*\}", " ", text)
        return {w.lower() for w in re.findall(r"[A-Za-zÄÖÜäöüß]{3,}", text)}

    english: set[str] = set()
    germans: set[str] = set()
    for m in catalog:
        if not m.id:
            continue
        for text in m.id if isinstance(m.id, tuple) else (m.id,):
            english |= words(text)
        for text in m.string if isinstance(m.string, tuple) else (m.string,):
            germans |= words(text)
    return english - germans - SHARED - words(CITATION)


def token(client: TestClient, path: str) -> str:
    page = client.get(path).text
    return re.search(r'name="csrf_token" value="([^"]+)"', page)[1]  # type: ignore[index]


def form(client: TestClient, page: str, action: str, data: dict[str, str]) -> str:
    """Post ``data`` with the CSRF token of ``page`` to ``action``: the refused form's page."""
    r = client.post(action, data={"csrf_token": token(client, page), **data})
    assert r.status_code in (409, 422), (action, r.status_code, r.text[-2000:])
    return r.text


@pytest.fixture
def workshop(
    app: FastAPI, sim_recording_file: Path, tmp_path: Path
) -> Iterator[tuple[TestClient, dict[str, Any]]]:
    """The demo's kind of workshop in German names, its user ``root`` (an admin) logged in.
    Stations, a worker, two analysed sessions of different stations, a draft sheet and a
    signed-off one, a station edited after the sign-off, an erased worker, and besides the
    simulated rig's registration one with a failed pair (too few neck samples)."""
    with Session(app.state.engine) as session:
        create_user(
            session,
            UserCreate(username="root", full_name="Rita Vogt", role=Role.ADMIN, password=PASSWORD),
        )
        create_user(session, UserCreate(username="emil", role=Role.EXPERT, password=PASSWORD))
    client = login(app, "root")
    sid = client.post("/api/stations", json=STATION).json()["id"]
    other = client.post("/api/stations", json={**STATION, "name": "Türdichtung"}).json()["id"]
    wid = client.post("/api/workers", json=WORKER).json()["id"]
    gone = client.post("/api/workers", json={**WORKER, "code": "W-043"}).json()["id"]
    recording = tmp_path / "dachantenne.etrec"  # a file named as a German user names it
    shutil.copyfile(sim_recording_file, recording)
    a = upload(client, recording, sid, wid).json()["id"]  # type: ignore[attr-defined]
    b = upload(client, recording, other, wid).json()["id"]  # type: ignore[attr-defined]
    draft = client.post("/api/assessments", json={"session_id": a}).json()["id"]
    final = client.post("/api/assessments", json={"session_id": b}).json()
    signed = client.post(
        f"/api/assessments/{final['id']}/finalize", json={"version": final["version"]}
    )
    assert signed.status_code == 200, signed.text
    station = client.get(f"/api/stations/{other}").json()
    edited = client.put(f"/api/stations/{other}", json={**station, "name": "Türdichtung (neu)"})
    assert edited.status_code == 200, edited.text
    plan = client.get(f"/api/workers/{gone}/erasure").json()
    erased = client.post(
        f"/api/workers/{gone}/erasure",
        json={"mode": "delete", "token": plan["token"], "version": plan["version"]},
    )
    assert erased.status_code == 200, erased.text
    # The rig: beside the simulated cameras' registration, one with a failed pair.
    with Session(app.state.engine) as session:
        doc = rig_service.history(session)[0].extrinsics  # the one sim_recording_file accepted
        ext = Extrinsics.from_dict(doc)
        pairs = [
            *ext.pairs,
            {
                "sensor_a": "kinect-1",
                "sensor_b": "kinect-3",
                "failed": "too few neck samples (12 and 3; 30 needed)",
                "n_pairs": 0,
                "failed_code": "few_samples",
                "failed_params": {"a": 12, "b": 3, "needed": 30},
            },
        ]
        user = session.exec(select(User).where(User.username == "root")).one()
        failed_pair = rig_service.store(session, {**doc, "pairs": pairs}, user=user)
        session.commit()
        rig_id = failed_pair.id
    ids = {
        "station": sid,
        "other": other,
        "worker": wid,
        "a": a,
        "b": b,
        "draft": draft,
        "final": final["id"],
        "rig": rig_id,
    }
    yield client, ids


def pages(ids: dict[str, Any]) -> list[str]:
    return [
        "/",
        "/stations",
        "/stations/new",
        f"/stations/{ids['station']}",
        f"/stations/{ids['station']}/edit",
        f"/stations/{ids['other']}/delete",
        "/workers",
        "/workers/new",
        f"/workers/{ids['worker']}",
        f"/workers/{ids['worker']}/edit",
        f"/workers/{ids['worker']}/erase",
        "/sessions",
        "/sessions/new",
        f"/sessions/{ids['a']}",
        f"/sessions/{ids['b']}",
        f"/sessions/compare?a={ids['a']}&b={ids['b']}",
        f"/assessments/{ids['draft']}",
        f"/assessments/{ids['final']}",
        "/rig",
        f"/rig/registrations/{ids['rig']}",
        "/live",
        "/users",
        "/audit",
        "/populations",
    ]


def refused_forms(client: TestClient, ids: dict[str, Any]) -> dict[str, str]:
    """Each form sent back with nonsense in it: the page with its errors beside the fields."""
    station = {
        "plant": "Leipzig",
        "line": "Endmontage 2",
        "name": "Neuer Platz",
        "cycle_time_s": "-5",
        "tasks-0-name": "Heben",
        "tasks-0-load_kg": "zwölf",
        "target_points": "Halter 0,4 2,1",
        "reference_postures": "Überkopf: elbow=20",
        "room_transform": "1 0 0",
    }
    out = {
        "station form": form(client, "/stations/new", "/stations", station),
        "station form, the editors' lines": form(
            client,
            "/stations/new",
            "/stations",
            {
                **station,
                "cycle_time_s": "60",
                "tasks-0-load_kg": "12",
                "target_points": "Halter",
                "reference_postures": "Überkopf",
                "room_transform": "1 0 0 x",
            },
        ),
        "station form, postures and numbers": form(
            client,
            "/stations/new",
            "/stations",
            {
                **station,
                "cycle_time_s": "60",
                "tasks-0-load_kg": "12",
                "target_points": "Halter 0,4 zwei 0,3",
                "reference_postures": "Überkopf: 20",
                "room_transform": "",
            },
        ),
        "worker form": form(
            client,
            "/workers/new",
            "/workers",
            {"code": "W-Ü-200", "stature_mm": "60,5", "mass_kg": "-3", "sex": "male"},
        ),
    }
    out["worker form, measured body"] = form(
        client,
        "/workers/new",
        "/workers",
        {
            "code": "W-044",
            "stature_mm": "1780",
            "mass_kg": "81,5",
            "sex": "male",
            "body_basis": "measured",
            "body_population": "bodyspace-gb",
            "body_shoulder_height_mm": "2900",
        },
    )
    out["worker form, no percentile"] = form(
        client,
        "/workers/new",
        "/workers",
        {"code": "W-045", "stature_mm": "1780", "mass_kg": "81", "sex": "male",
         "body_basis": "percentile", "body_population": "bodyspace-gb"},
    )  # fmt: skip
    session_page = f"/sessions/{ids['a']}"
    version = client.get(f"/api/sessions/{ids['a']}").json()["version"]
    out["task windows"] = form(
        client,
        session_page,
        f"/sessions/{ids['a']}/task-marks",
        {
            "version": str(version),
            "marks-0-name": "Antenne montieren",
            "marks-0-start_s": "5",
            "marks-0-end_s": "2",
        },
    )
    sheet = f"/assessments/{ids['draft']}"
    version = client.get(f"/api/assessments/{ids['draft']}").json()["version"]
    out["sheet"] = form(
        client,
        sheet,
        sheet,
        {
            "version": str(version),
            "field:rula.score": "99",
            "field:reba.score": "-3",
            "field:eaws.total_points": "abc",
        },
    )
    return out


#: What is not language: the API's field paths ("entered.rula.score", "cycle_time_s"), an
#: erased worker's pseudonym.
NOT_WORDS = re.compile(r"\b[a-z][a-z0-9]*(?:[._][a-z0-9]+)+\b|\berased-[0-9a-f]{8}\b")


def english_in(text: list[str], vocab: set[str], entries: list[str]) -> list[str]:
    """The parts of ``text`` that read English."""
    hits = []
    for t in text:
        if t in PROPER_NAMES:
            continue
        bare = NOT_WORDS.sub(" ", t)
        words = {w.lower() for w in re.findall(r"[A-Za-zÄÖÜäöüß]{3,}", bare)}
        if ENGLISH.search(bare) or words & vocab or any(e in t for e in entries):
            hits.append(t)
    return hits


def test_a_german_user_reads_no_english_anywhere(
    workshop: tuple[TestClient, dict[str, Any]], tmp_path: Path
) -> None:
    system_tool("pdftotext", "poppler-utils")
    client, ids = workshop
    choose(client, "de")
    catalog = german()
    entries = [  # messages whose German differs: whole texts, and sentences within texts
        m.id for m in catalog if isinstance(m.id, str) and m.id and m.string and m.string != m.id
    ]
    long_entries = [e for e in entries if len(e.split()) >= 3 and "%" not in e]
    vocab = vocabulary()
    found: dict[str, list[str]] = {}

    def look(where: str, text: list[str]) -> None:
        exact = [t for t in text if t in entries and t not in PROPER_NAMES]
        hits = english_in(text, vocab, long_entries) + exact
        if hits:
            found[where] = hits

    for url in pages(ids):
        r = client.get(url)
        assert r.status_code == 200, (url, r.status_code)
        assert '<html lang="de">' in r.text, url
        look(url, shown(r.text))
    for name, page in refused_forms(client, ids).items():
        look(name, shown(page))
    # Error pages and the API's refusals.
    for url, status in (("/stations/99999", 404), ("/assessments/abc", 422)):
        r = client.get(url)
        assert r.status_code == status, (url, r.status_code)
        look(url, shown(r.text))
    emil = login(client.app, "emil")  # type: ignore[arg-type]
    choose(emil, "de")
    r = emil.get("/users")
    assert r.status_code == 403
    look("/users as an expert", shown(r.text))
    for method, url, body in (
        ("get", "/api/stations/99999", None),
        ("post", "/api/stations", {**STATION, "cycle_time_s": "abc", "tasks": "none"}),
        ("post", "/api/workers", {**WORKER, "code": "W-Ü-200", "stature_mm": 10}),
        ("post", "/api/assessments", {"session_id": "x"}),
        ("post", f"/api/assessments/{ids['final']}/finalize", {"version": 1}),
        ("get", f"/api/sessions/{ids['a']}/plots/nope.svg", None),
        ("get", f"/api/sessions/{ids['a']}/key-frames/9999.svg", None),
        ("delete", "/api/auth/throttles/99999", None),
        ("get", f"/api/sessions/{ids['a']}/frames?start_s=99999", None),
        ("get", f"/api/sessions/{ids['a']}/frames?start_s=2&stop_s=1", None),
        ("post", "/api/sessions", {"station_id": 99999}),
    ):
        r = client.request(method, url, json=body)
        assert r.status_code >= 400, (url, r.text)
        said = r.json()
        error = str(said["error"])
        for e in said["errors"]:  # the fields by the API's names ("tasks"): not words
            error = error.replace(f"{e['loc']}: ", "")
        error = error.replace(", ".join(PLOTS), "")  # the plots by their names in the URL
        look(f"{method.upper()} {url}", [error, *(e["msg"] for e in said["errors"])])
    # An import without its file, and one naming a station and a worker that do not exist.
    for data, files in (
        ({"station_id": "1", "worker_id": "1"}, None),
        (
            {"station_id": "99999", "worker_id": "99999"},
            {"file": ("dachantenne.etrec", (tmp_path / "dachantenne.etrec").read_bytes())},
        ),
    ):
        r = client.post("/api/sessions", data=data, files=files or {"x": ("x", b"")})
        assert r.status_code == 422, r.text
        said = r.json()
        look("POST /api/sessions (form)", [said["error"], *(e["msg"] for e in said["errors"])])
    # The sheets' PDFs and the comparison's.
    for name, url in (
        ("draft", f"/api/assessments/{ids['draft']}/pdf"),
        ("final", f"/api/assessments/{ids['final']}/pdf"),
        ("compare", f"/api/sessions/compare.pdf?a={ids['a']}&b={ids['b']}"),
    ):
        r = client.get(url)
        assert r.status_code == 200, r.text
        text = pdf_text(r.content, tmp_path, f"{name}.pdf")
        lines = [ln.strip() for ln in re.split(r"\n|\s{3,}", text) if ln.strip()]
        look(f"PDF: {name}", lines)
    assert not found, "\n".join(f"{where}: {hits}" for where, hits in found.items())


def test_the_same_walk_in_english_shows_the_english(
    workshop: tuple[TestClient, dict[str, Any]],
) -> None:
    client, ids = workshop
    for url in pages(ids):
        r = client.get(url)
        assert r.status_code == 200 and '<html lang="en">' in r.text, url
    # The final sheet was signed off in English; its drawings were kept in both languages.
    final = client.get(f"/assessments/{ids['final']}").text
    assert "RULA grand score per frame, with its action levels" in final
    choose(client, "de")
    assert (
        "RULA-Gesamtwert je Bild, mit Maßnahmenstufen"
        in client.get(f"/assessments/{ids['final']}").text
    )
    choose(client, "en")
    rig = client.get(f"/rig/registrations/{ids['rig']}").text
    assert "failed: too few neck samples (12 and 3; 30 needed)" in rig
    forms = {name: html.unescape(page) for name, page in refused_forms(client, ids).items()}
    editors = forms["station form, the editors' lines"]
    assert "line 1: expected 'name x y z', got 'Halter'" in editors
    assert "value 4: 'x' is not a number" in editors
    assert "tasks.0.load_kg" not in forms["station form"]
