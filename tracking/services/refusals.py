"""A service's refusals with a code a client can translate.

Every error answer keeps FastAPI's shape, ``{"detail": "<what went wrong, in English>"}``, which
curl users, scripts and older clients read; a :class:`Refusal` adds ``"code"``, the case for
machines, and where the message has figures or names ``"params"``, so that a client (the web
app) says it in its user's language without reading the English sentence.

Codes: ``no_frame_yet`` (404, the source has not delivered a frame), ``control_disabled``
(403, started without a token), ``capture_running`` and ``no_sensor_online`` (409, a
registration cannot start), ``no_result`` (409, nothing to accept), ``bad_anchor`` (422,
``params.reason``).
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI, HTTPException, Request
from fastapi.responses import JSONResponse, Response


class Refusal(HTTPException):
    """An :class:`~fastapi.HTTPException` with a ``code`` (and ``params``) beside its
    English ``detail``."""

    def __init__(
        self,
        status: int,
        code: str,
        detail: str,
        params: dict[str, Any] | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(status, detail, headers=headers)
        self.code = code
        self.params = dict(params or {})


async def _answer(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, Refusal)
    body: dict[str, Any] = {"detail": exc.detail, "code": exc.code}
    if exc.params:
        body["params"] = exc.params
    return JSONResponse(body, status_code=exc.status_code, headers=exc.headers)


def install_refusals(app: FastAPI) -> None:
    """Answer :class:`Refusal` with its code (other errors as FastAPI does)."""
    app.add_exception_handler(Refusal, _answer)
