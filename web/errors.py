"""Errors at the web edge: one exception family, one JSON shape, one HTML page.

::

    AppError (400)
    ├── NotAuthenticated (401)   no valid login; pages redirect to /login instead
    ├── Forbidden (403)          logged in, but the role or the CSRF token does not allow it
    ├── NotFound (404)
    ├── Conflict (409)           an edit from an old version, or a final sheet
    ├── TooLarge (413)           an upload past its limit (refused while it arrives)
    ├── Invalid (422)            input that fails validation; ``errors`` says what and where
    └── TooManyAttempts (429)    failed logins: wait (``Retry-After``) or ask an admin
                                 (``web.auth.throttle``)

Every JSON error (under ``/api``) has the shape
``{"ok": false, "error": "...", "errors": [{"loc": "...", "msg": "..."}], "status": 422}``;
pages render ``templates/error.html``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any
from urllib.parse import quote

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, RedirectResponse, Response
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.middleware.body_limit import MAX_BODY_SIZE_SCOPE_KEY
from starlette.routing import Match, Router
from starlette.types import Scope

from web.error_words import in_words
from web.i18n.catalog import gettext as _


class AppError(Exception):
    """An error whose message is meant for the user."""

    status = 400

    def __init__(self, message: str, *, errors: Sequence[dict[str, str]] = (), **extra: Any):
        super().__init__(message)
        self.message = message
        self.errors = list(errors)
        self.extra = extra


class NotAuthenticated(AppError):
    status = 401


class Forbidden(AppError):
    status = 403


class NotFound(AppError):
    status = 404


class Conflict(AppError):
    status = 409


class TooLarge(AppError):
    status = 413


class Invalid(AppError):
    status = 422


def loc_text(loc: Sequence[int | str]) -> str:
    """``("body", "tasks", 0, "name")`` as ``"tasks.0.name"`` (the request part dropped)."""
    parts = [str(p) for p in loc]
    if parts and parts[0] in {"body", "query", "path", "form"}:
        parts = parts[1:]
    return ".".join(parts) or "request"


def validation_errors(errors: Sequence[Any]) -> list[dict[str, str]]:
    """pydantic's error dicts as ``[{"loc": "tasks.0.name", "msg": "..."}]``."""
    return [{"loc": loc_text(e.get("loc", ())), "msg": in_words(e)} for e in errors]


def is_api(request: Request) -> bool:
    return request.url.path.startswith("/api")


def error_body(status: int, message: str, errors: Sequence[dict[str, str]] = ()) -> dict[str, Any]:
    return {"ok": False, "error": message, "errors": list(errors), "status": status}


def install_error_handlers(app: FastAPI) -> None:
    """Register the one renderer for :class:`AppError`, validation and routing errors."""

    async def on_app_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, AppError)
        if isinstance(exc, NotAuthenticated) and not is_api(request):
            target = request.url.path + (f"?{request.url.query}" if request.url.query else "")
            return RedirectResponse(f"/login?next={quote(target)}", status_code=303)
        response = render_error(request, exc.status, exc.message, exc.errors, exc.extra)
        response.headers.update(getattr(exc, "headers", None) or {})
        return response

    async def on_validation_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, RequestValidationError)
        errors = validation_errors(exc.errors())
        message = "; ".join(f"{e['loc']}: {e['msg']}" for e in errors)
        return render_error(
            request, 422, _("invalid input: %(errors)s") % {"errors": message}, errors
        )

    async def on_http_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, StarletteHTTPException)
        message = str(exc.detail)
        limit = request.scope.get(MAX_BODY_SIZE_SCOPE_KEY)
        if exc.status_code == 413 and isinstance(limit, int):
            message = _(
                "the request is larger than its limit of %(mib)s MiB (recording imports: "
                "ERGOTRACK_UPLOAD_MAX_MB); nothing was received or stored"
            ) % {"mib": f"{limit / (1 << 20):.0f}"}
        response = render_error(request, exc.status_code, message)
        # 405 carries ``Allow``, 401 ``WWW-Authenticate``: kept (RFC 9110).
        response.headers.update(exc.headers or {})
        if exc.status_code == 405:
            allowed = allowed_methods(request.app.router, request.scope)
            response.headers["Allow"] = ", ".join(allowed)
        return response

    app.add_exception_handler(AppError, on_app_error)
    app.add_exception_handler(RequestValidationError, on_validation_error)
    app.add_exception_handler(StarletteHTTPException, on_http_error)


#: The methods ``Allow`` may list (RFC 9110's, less CONNECT and TRACE, which no route takes).
METHODS = ("DELETE", "GET", "HEAD", "OPTIONS", "PATCH", "POST", "PUT")


def allowed_methods(router: Router, scope: Scope) -> list[str]:
    """Every method some route of ``router`` answers at the scope's path, sorted.

    Starlette's router answers 405 with the methods of the first route whose path matches,
    but a path is often served by several routes (``GET`` and ``PUT`` of one resource are
    two endpoints); ``Allow`` must list them all (RFC 9110, section 15.5.6). Each method is
    asked of the routes as they match requests (included routers and mounts alike)."""
    probe = {"type": "http", "path": scope["path"], "root_path": scope.get("root_path", "")}
    return [
        method
        for method in METHODS
        if any(r.matches({**probe, "method": method})[0] is Match.FULL for r in router.routes)
    ]


def render_error(
    request: Request,
    status: int,
    message: str,
    errors: Sequence[dict[str, str]] = (),
    extra: dict[str, Any] | None = None,
) -> Response:
    if is_api(request):
        return JSONResponse(error_body(status, message, errors) | (extra or {}), status_code=status)
    templates = request.app.state.templates
    return templates.TemplateResponse(
        request,
        "error.html",
        {"status": status, "message": message, "errors": errors},
        status_code=status,
    )
