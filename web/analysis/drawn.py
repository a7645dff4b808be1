"""Drawn SVG of stored analyses, kept under the content they are drawn from.

Every view of a session page, a sheet page or a plot URL used to draw the same timelines and
key-frame skeletons again (about 5 ms a page, most of its service time). A drawing is kept here
under a key made from exactly the stored data it is drawn from: the SHA-256 of the analysis'
``status``, ``result``, ``timeline``, ``key_frames`` and ``frame`` as the database holds them
(:func:`content_key`), or the recording file's own SHA-256 for a session not analysed. An
analysis that changes (analysed again after new task marks or a station edit) has a new key and
is drawn again, whichever code path or server process changed it; an old drawing can never be
served for it. At most :data:`MAX_DRAWINGS` drawings are kept (:class:`web.kept.Kept`), the
least recently used dropped.
"""

from __future__ import annotations

import hashlib
from typing import Any

import sqlalchemy as sa
from sqlalchemy.orm import defer
from sqlmodel import Session, col

from web.analysis.models import SessionAnalysis
from web.kept import Kept

#: Drawings kept (a session's three plots and its key frames are four; ~10–20 KiB each).
MAX_DRAWINGS = 1024

#: The stored columns the drawings are made from, in key order.
_DRAWN_FROM = ("status", "result", "timeline", "key_frames", "frame")
#: Not needed by pages once drawn: loaded only when a drawing is made (on first access).
_DRAWING_ONLY = ("timeline", "key_frames")


#: The process's drawings (uvicorn workers each have their own; keys are content, so they agree).
DRAWINGS: Kept[Any] = Kept(MAX_DRAWINGS)


def content_key(texts: tuple[str | None, ...]) -> str:
    """SHA-256 (hex) of the stored texts of :data:`_DRAWN_FROM`, separated unambiguously."""
    h = hashlib.sha256()
    for text in texts:
        data = (text or "").encode()
        h.update(len(data).to_bytes(8, "little"))
        h.update(data)
    return h.hexdigest()


def analysis_for_view(session: Session, session_id: int) -> tuple[SessionAnalysis, str] | None:
    """The session's analysis with ``timeline`` and ``key_frames`` left unloaded (they load when
    a drawing is made), and the :func:`content_key` of what its drawings show; ``None`` if the
    session has no analysis. One query: the columns come back as stored text besides."""
    texts = [sa.cast(getattr(SessionAnalysis, c), sa.Text).label(f"{c}_text") for c in _DRAWN_FROM]
    query = (
        sa.select(SessionAnalysis, *texts)
        .where(col(SessionAnalysis.session_id) == session_id)
        .options(*(defer(getattr(SessionAnalysis, c)) for c in _DRAWING_ONLY))
    )
    row = session.execute(query).first()
    if row is None:
        return None
    return row[0], content_key(tuple(row[1:]))
