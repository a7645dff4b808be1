"""Running and storing a session's analysis; the plots and key-frame views made from it.

The analysis runs when a recording is imported and again on request (after the station or the
task marks changed). A recording the engine cannot analyse (no skeleton, damaged joints) gives
a ``failed`` analysis with the reason; the session itself is kept either way.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from sqlmodel import Session, select

from tracking.errors import ErgotrackError
from tracking.recording import Recording
from web import crud
from web._columns import jsonable
from web.analysis import skeleton_file
from web.analysis.drawn import DRAWINGS, analysis_for_view
from web.analysis.engine import (
    AcceptedRegistration,
    Skeleton,
    TaskMark,
    analyse_recording,
    tracked_share,
)
from web.analysis.models import SessionAnalysis
from web.analysis.score_levels import BAND_COLOURS, SCALES
from web.audit.service import record
from web.auth.models import User
from web.db import utcnow
from web.i18n.catalog import current
from web.i18n.catalog import gettext as _
from web.i18n.numbers import written
from web.method_names import item_words, key_frame_words, method_name
from web.plots import Level, line_chart, skeleton_views
from web.sessions.models import RecordingSession
from web.stations.models import Station
from web.workers.models import Worker

log = logging.getLogger(__name__)

#: The rig's accepted registration a session is fused with (poses, label, clocks).
Poses = AcceptedRegistration


def get_analysis(session: Session, session_id: int) -> SessionAnalysis | None:
    query = select(SessionAnalysis).where(SessionAnalysis.session_id == session_id)
    return session.exec(query).first()


def marks_of(row: RecordingSession) -> list[TaskMark]:
    return [
        TaskMark(str(m["name"]), float(m["start_s"]), float(m["end_s"])) for m in row.task_marks
    ]


def lifts_of(row: RecordingSession) -> dict[str, tuple[float, float]]:
    """``{task: (origin_s, destination_s)}``: the lifts marked in the session's recording."""
    return {
        str(m["task"]): (float(m["origin_s"]), float(m["destination_s"])) for m in row.lift_marks
    }


def analyse_session(
    session: Session,
    row: RecordingSession,
    *,
    user: User,
    recording: Recording,
    recordings_dir: Path,
    poses: Poses = AcceptedRegistration(),
) -> SessionAnalysis:
    """(Re-)analyse ``row`` and store the result (replacing an older one), audited.

    ``poses``: the rig's accepted registration of the recording's cameras (poses, a label
    naming it, clocks); without one a recording of several cameras is not fused (ground truth
    is never used).
    The analysed skeleton is stored for playback in ``recordings_dir``
    (``web.analysis.skeleton_file``), replacing the one of an older analysis; a failed
    analysis removes it.
    """
    station = crud.get_or_404(session, Station, row.station_id)
    worker = crud.get_or_404(session, Worker, row.worker_id)
    values: dict[str, Any]
    written: Path | None = None
    try:
        r = analyse_recording(
            recording,
            station,
            worker,
            marks=marks_of(row),
            lifts=lifts_of(row),
            poses=poses.poses,
            poses_label=poses.label,
            clocks=poses.clocks,
        )
        values = {
            "status": "done",
            "error": "",
            "skeleton": r.skeleton.description[:500],
            "result": jsonable(r.result_dict() | {"lift_marks": row.lift_marks}),
            "timeline": jsonable(r.timeline),
            "key_frames": jsonable(r.key_frames),
            "frame": {
                "up": list(r.skeleton.up),
                "floor_offset_m": r.skeleton.floor_offset_m,
                "recording_offset_s": skeleton_file.recording_offset_s(
                    recording, r.skeleton.series
                ),
            },
        }
        written, values = _skeleton_written(recordings_dir, row, r.skeleton, recording, values)
    except ErgotrackError as exc:
        values = _failed(str(exc), recording)
    except Exception as exc:  # an engine bug must not lose the imported session
        log.exception("analysis of session %s failed", row.id)
        values = _failed(f"internal error in the analysis ({type(exc).__name__}: {exc})", recording)
    stored = get_analysis(session, row.id) or SessionAnalysis(session_id=row.id, status="done")  # type: ignore[arg-type]
    for key, value in values.items():
        setattr(stored, key, value)
    stored.station_version = station.version
    stored.created_at = utcnow()
    final = recordings_dir / skeleton_file.relative_path(row.id)  # type: ignore[arg-type]
    # In place before the commit, so another app process reading the new row finds the new
    # file; should the commit fail, the old row's SHA-256 no longer matches and playback
    # falls back to the recording (logged), never a wrong skeleton.
    if written is not None:
        os.replace(written, final)
    else:  # failed, or not written: no stale skeleton of an older analysis stays
        final.unlink(missing_ok=True)
    session.add(stored)
    session.flush()
    record(
        session,
        user,
        "analyse",
        row,
        summary=f"analysis of session {row.id}: {stored.status}",
        changes={"analysis": [None, stored.status], "skeleton": [None, stored.skeleton]},
    )
    crud.commit(session)
    session.refresh(stored)
    return stored


def _skeleton_written(
    recordings_dir: Path,
    row: RecordingSession,
    skeleton: Skeleton,
    recording: Recording,
    values: dict[str, Any],
) -> tuple[Path | None, dict[str, Any]]:
    """Write the analysed skeleton to a temporary file: (its path, ``values`` naming it). A
    file that cannot be written is logged and left out (playback then uses the recording)."""
    offset = skeleton_file.recording_offset_s(recording, skeleton.series)
    name = skeleton_file.relative_path(row.id)  # type: ignore[arg-type]
    folder = (recordings_dir / name).parent
    try:
        path, sha = skeleton_file.write_temporary(folder, skeleton, offset)
    except (OSError, ErgotrackError) as exc:
        log.warning("session %s: analysed skeleton not stored for playback (%s)", row.id, exc)
        return None, values | {"skeleton_file": "", "skeleton_sha256": ""}
    return path, values | {"skeleton_file": name, "skeleton_sha256": sha}


def _failed(reason: str, recording: Recording) -> dict[str, Any]:
    return {
        "skeleton_file": "",
        "skeleton_sha256": "",
        "status": "failed",
        "error": reason,
        "skeleton": "",
        "result": {},
        "timeline": jsonable({"tracking": tracked_share(recording)}),
        "key_frames": [],
        "frame": {},
    }


# --- views ---------------------------------------------------------------------------------


def _nan(v: list[Any]) -> list[float]:
    return [np.nan if x is None else float(x) for x in v]


def critical_bands(a: SessionAnalysis) -> list[tuple[float, float, str]]:
    """Sustained critical intervals (frequent ones span whole recordings and are listed only)."""
    return [
        (
            c["start_s"],
            c["end_s"],
            f"{method_name(c['method'])} {item_words(c['method'], c['item'])}",
        )
        for c in a.result.get("critical", [])
        if c["kind"] == "sustained"
    ]


def recording_offset_s(a: SessionAnalysis) -> float:
    """When the analysed skeleton's first frame is, in seconds from the recording's first
    frame (0 for an analysis stored before the offset was kept)."""
    return float((a.frame or {}).get("recording_offset_s", 0.0))


def _span(values: list[float]) -> tuple[float, float] | None:
    finite = [v for v in values if np.isfinite(v)]
    return (min(finite), max(finite)) if finite else None


def session_time_range(a: SessionAnalysis) -> tuple[float, float] | None:
    """The one time axis of every plot of the session, in seconds from the analysed
    skeleton's first frame (the playback's, the task windows' and the critical postures'
    time): the span of the analysed frames and of every camera's tracked frames together."""
    offset = recording_offset_s(a)
    spans = [_span(_nan(a.timeline.get("t_s", [])))]
    spans += [
        _span([t - offset for t in _nan(d["t_s"])]) for d in a.timeline.get("tracking", {}).values()
    ]
    found = [s for s in spans if s is not None]
    if not found:
        return None
    return min(s[0] for s in found), max(s[1] for s in found)


def tracking_chart(
    data: dict[str, dict[str, list[Any]]],
    *,
    offset_s: float = 0.0,
    x_range: tuple[float, float] | None = None,
    time_axis: str = "recording",
) -> str:
    """Per camera, the share of tracked joints per body frame over time (``tracked_share``),
    its times shifted by ``-offset_s`` (onto the analysis' time axis where one is given)."""
    return line_chart(
        {
            sid: ([t - offset_s for t in _nan(d["t_s"])], _nan(d["share"]))
            for sid, d in data.items()
        },
        title=_("Tracked joints per body and frame"),
        time_axis=time_axis,
        x_label=_("time (s)"),
        y_label=_("share tracked"),
        y_range=(0.0, 1.0),
        x_range=x_range,
    )


def tracking_svg(a: SessionAnalysis) -> str:
    if a.status != "done":
        return tracking_chart(a.timeline.get("tracking", {}))
    return tracking_chart(
        a.timeline.get("tracking", {}),
        offset_s=recording_offset_s(a),
        x_range=session_time_range(a),
        time_axis="analysis",
    )


def angles_svg(a: SessionAnalysis) -> str:
    t = _nan(a.timeline.get("t_s", []))
    return line_chart(
        {_(k): (t, _nan(v)) for k, v in a.timeline.get("angles", {}).items()},
        title=_("Joint angles (sustained critical postures shaded)"),
        time_axis="analysis",
        x_label=_("time (s)"),
        y_label=_("degrees"),
        bands=critical_bands(a),
        x_range=session_time_range(a),
    )


def score_svg(a: SessionAnalysis, method: str) -> str:
    """One method's score per frame on its own scale, its action levels shaded behind
    (:data:`web.analysis.score_levels.SCALES`), the sustained critical postures marked."""
    scale = SCALES[method]
    t = _nan(a.timeline.get("t_s", []))
    values = a.timeline.get("scores", {}).get(method, [])
    return line_chart(
        {method_name(method): (t, _nan(values))},
        title=_(scale.title),
        time_axis="analysis",
        x_label=_("time (s)"),
        y_label=_(scale.y_label),
        y_range=(scale.lo - 0.5, scale.hi + 0.5),
        y_ticks=[float(v) for v in range(scale.lo, scale.hi + 1, 1 if scale.hi <= 7 else 2)],
        levels=[
            Level(first - 0.5, last + 0.5, _(words), BAND_COLOURS[colour])
            for first, last, words, colour in scale.levels
        ],
        bands=critical_bands(a),
        step=True,
        x_range=session_time_range(a),
    )


def rula_svg(a: SessionAnalysis) -> str:
    return score_svg(a, "rula")


def reba_svg(a: SessionAnalysis) -> str:
    return score_svg(a, "reba")


def owas_svg(a: SessionAnalysis) -> str:
    return score_svg(a, "owas")


#: The plots of an analysed session by name (URL ``/api/sessions/{id}/plots/{name}.svg``).
PLOTS: dict[str, Callable[[SessionAnalysis], str]] = {
    "tracking": tracking_svg,
    "angles": angles_svg,
    "rula": rula_svg,
    "reba": reba_svg,
    "owas": owas_svg,
}


def drawn_plot(name: str, a: SessionAnalysis, key: str) -> str:
    """Plot ``name`` of ``a`` (see :data:`PLOTS`) in the current language, kept under ``a``'s
    content ``key`` (``web.analysis.drawn``): drawn once per content and language."""
    return DRAWINGS.get((name, key, current()), lambda: PLOTS[name](a))


def plots(a: SessionAnalysis, key: str) -> list[str]:
    """The session's plots: tracking share, and angles and each method's scores if analysed
    (kept under ``a``'s content ``key``; ``a.timeline`` is read only when they are drawn)."""

    def draw() -> list[str]:
        names = ["tracking"] if a.timeline.get("tracking") else []
        if a.status == "done":
            names += ["angles"] + [m for m in SCALES if m in a.timeline.get("scores", {})]
        return [drawn_plot(n, a, key) for n in names]

    return DRAWINGS.get(("plots", key, current()), draw)


def key_frame_views(a: SessionAnalysis) -> list[dict[str, Any]]:
    """Each key frame with its skeleton drawn from the side and the front (SVG), titled by
    what it shows in words (the method's name, the item) and when."""
    up = a.frame.get("up", (0.0, 1.0, 0.0))
    out = []
    for k in a.key_frames:
        pos = np.array([[np.nan] * 3 if p is None else p for p in k["positions"]], dtype=float)
        title = _("%(what)s at %(time)s s") % {
            "what": key_frame_words(k),
            "time": written(f"{k['time_s']:.1f}"),
        }
        out.append(k | {"svg": skeleton_views(pos, title=title, up=up, target=k.get("target"))})
    return out


def drawn_key_frames(a: SessionAnalysis, key: str) -> list[dict[str, Any]]:
    """:func:`key_frame_views` kept under ``a``'s content ``key`` (read only: shared)."""
    return DRAWINGS.get(("key_frames", key, current()), lambda: key_frame_views(a))


def recording_tracking_svg(row: RecordingSession, read: Callable[[], Recording]) -> str:
    """The tracking plot of a session never analysed, from its recording (``read`` loads it),
    kept under the file's SHA-256 (a stored recording never changes)."""
    return DRAWINGS.get(
        ("tracking-recording", row.file_sha256, current()),
        lambda: tracking_chart(tracked_share(read())),
    )


def page_context(
    session: Session, row: RecordingSession, read: Callable[[], Recording]
) -> dict[str, Any]:
    """What session pages and sheets show of the analysis: ``analysis`` (or ``None``),
    ``plots`` (SVG), ``key_frames`` (with their SVG) and ``critical`` (intervals).
    ``read`` loads the recording, needed only for a session never analysed (and drawn once)."""
    found = analysis_for_view(session, row.id)  # type: ignore[arg-type]
    if found is None:
        return {
            "analysis": None,
            "plots": [recording_tracking_svg(row, read)],
            "key_frames": [],
            "critical": [],
        }
    a, key = found
    return {
        "analysis": a,
        "plots": plots(a, key),
        "key_frames": drawn_key_frames(a, key),
        "critical": a.result.get("critical", []),
    }
