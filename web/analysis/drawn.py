"""Drawn SVG of stored analyses, kept under the content they are drawn from.

Every view of a session page, a sheet page or a plot URL used to draw the same timelines and
key-frame skeletons again (about 5 ms a page, most of its service time). A drawing is kept here
under a key made from exactly the stored data it is drawn from: the SHA-256 of the analysis'
``status``, ``result``, ``timeline``, ``key_frames`` and ``frame`` as the database holds them
(:func:`content_key`), or the recording file's own SHA-256 for a session not analysed. An
analysis that changes (analysed again after new task marks or a station edit) has a new key and
is drawn again, whichever code path or server process changed it; an old drawing can never be
served for it. At most :data:`MAX_DRAWINGS` drawings are kept, the least recently used dropped.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

import sqlalchemy as sa
from sqlalchemy.orm import defer
from sqlmodel import Session, col

from web.analysis.models import SessionAnalysis

T = TypeVar("T")

#: Drawings kept (a session's three plots and its key frames are four; ~10–20 KiB each).
MAX_DRAWINGS = 1024

#: The stored columns the drawings are made from, in key order.
_DRAWN_FROM = ("status", "result", "timeline", "key_frames", "frame")
#: Not needed by pages once drawn: loaded only when a drawing is made (on first access).
_DRAWING_ONLY = ("timeline", "key_frames")


class Drawings:
    """A bounded, thread-safe least-recently-used store of drawings (one per app process)."""

    def __init__(self, max_items: int = MAX_DRAWINGS) -> None:
        self.max_items = max_items
        self._items: OrderedDict[Hashable, Any] = OrderedDict()
        self._lock = threading.Lock()
        #: Drawings made and found (for tests and the benchmark's notes).
        self.misses = 0
        self.hits = 0

    def get(self, key: Hashable, draw: Callable[[], T]) -> T:
        """The drawing under ``key``, made by ``draw()`` if it is not kept (two threads may
        both draw it at once; either result is the same)."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                self.hits += 1
                return self._items[key]
            self.misses += 1
        value = draw()
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.max_items:
                self._items.popitem(last=False)
        return value

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        return len(self._items)


#: The process's drawings (uvicorn workers each have their own; keys are content, so they agree).
DRAWINGS = Drawings()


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
