"""The document of a signed-off sheet: what the sheet showed at sign-off, kept with it.

A final sheet must read the same for good, whatever happens to its station, worker, session
or analysis afterwards (a renamed station, an edited worker, new plot drawing code). At
sign-off the page's context (station, worker, session, stored analysis, the drawn plots and
key frames, the critical postures) is written into ``Assessment.frozen``; the page and PDF of
a final sheet are rendered from it and never from the live records. The drawings are kept in
every language the app offers, drawn at the same instant from the same records, so that a
German reader's final sheet has German plots, and an English one English, of the same data.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlmodel import SQLModel

from web._columns import jsonable
from web.i18n.catalog import current

#: The context keys a sheet's templates read, and how each is kept.
ENTITIES = ("row", "station", "worker", "analysis")
KEPT = ("plots", "key_frames", "critical")
#: Columns kept as times (ISO text in the document, ``datetime`` again when read).
TIMES = frozenset({"created_at", "updated_at", "segments_measured_at"})
FORMAT = "ergotrack.frozen-sheet/1"


def _entity(value: Any) -> dict[str, Any] | None:
    if value is None:
        return None
    data = value.model_dump() if isinstance(value, SQLModel) else dict(value)
    if isinstance(value, SQLModel) and hasattr(value, "tasks"):
        data["tasks"] = [t.model_dump() for t in value.tasks]
    for key in ("timeline", "frame", "key_frames"):  # the analysis's raw series: drawn already
        data.pop(key, None)
    return {k: (v.isoformat() if isinstance(v, datetime) else v) for k, v in data.items()}


def freeze(context: dict[str, Any], *, signed_at: datetime) -> dict[str, Any]:
    """The document of ``context`` (``signing_context`` of the draft being signed): the
    entities, the drawings in the signer's language and, where ``context["drawn"]`` holds
    them (language → the :data:`KEPT` keys), the same drawings in each language."""
    doc: dict[str, Any] = {"format": FORMAT, "signed_at": signed_at.isoformat()}
    doc |= {k: _entity(context.get(k)) for k in ENTITIES}
    doc |= {k: context.get(k) for k in KEPT}
    drawn = context.get("drawn") or {}
    if drawn:
        doc["drawn"] = {lang: {k: d.get(k) for k in KEPT} for lang, d in drawn.items()}
    return dict(jsonable(doc))


def _times(data: dict[str, Any] | None) -> dict[str, Any] | None:
    if data is None:
        return None
    return {
        k: (datetime.fromisoformat(v) if k in TIMES and isinstance(v, str) else v)
        for k, v in data.items()
    }


def thaw(doc: dict[str, Any], language: str | None = None) -> dict[str, Any]:
    """The templates' context from a frozen document (entities as mappings), its drawings
    as drawn at sign-off in ``language`` (the current one by default); a document without
    them in that language (signed before sheets kept every language's) has the signer's."""
    drawn = (doc.get("drawn") or {}).get(language or current()) or doc
    return {k: _times(doc.get(k)) for k in ENTITIES} | {k: drawn.get(k) or [] for k in KEPT}
