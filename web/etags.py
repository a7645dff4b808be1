"""Responses a browser may keep and revalidate: a strong ``ETag`` and ``304 Not Modified``.

For server-drawn images (plots, key frames) shown on their own URL. The ETag is the SHA-256 of
the body itself, so it changes exactly when the drawing does (new data or new drawing code).
``Cache-Control: private, no-cache`` lets only the user's own browser keep a copy and makes it
ask every time; the question still needs the login (the routers' dependencies run first), and a
matching ``If-None-Match`` gets 304 with no body instead of the image again.
"""

from __future__ import annotations

import hashlib

from fastapi import Request
from fastapi.responses import Response

#: Kept only by the user's browser, revalidated on every use (pages themselves are no-store).
REVALIDATE = "private, no-cache"


def etag_of(body: str | bytes) -> str:
    """The strong ETag (quoted) of ``body``."""
    data = body.encode() if isinstance(body, str) else body
    return f'"{hashlib.sha256(data).hexdigest()[:40]}"'


def not_modified(request: Request, etag: str) -> bool:
    """Whether the request's ``If-None-Match`` lists ``etag`` (weak or strong) or is ``*``."""
    header = request.headers.get("if-none-match")
    if not header:
        return False
    tags = {t.strip().removeprefix("W/") for t in header.split(",")}
    return "*" in tags or etag in tags


def revalidated(request: Request, body: str | bytes, media_type: str) -> Response:
    """``body`` as a response with its ETag, or 304 when the browser has it already."""
    etag = etag_of(body)
    headers = {"ETag": etag, "Cache-Control": REVALIDATE}
    if not_modified(request, etag):
        return Response(status_code=304, headers=headers)
    return Response(body, media_type=media_type, headers=headers)
