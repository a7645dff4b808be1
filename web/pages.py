"""Rendering pages: Jinja2 from ``templates/``, with the user and CSRF token in every page."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from datetime import datetime
from pathlib import Path
from typing import Any

from fastapi import Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from fastapi.templating import Jinja2Templates
from markupsafe import Markup
from sqlmodel import Session

from web.db import as_utc
from web.errors import Conflict, Invalid
from web.forms import FormInvalid
from web.i18n import catalog
from web.i18n.catalog import N_
from web.i18n.models import UserLanguage
from web.i18n.notes import field_note, stored_words
from web.i18n.numbers import number
from web.method_names import (
    ANGLE_WORDS,
    item_words,
    method_name,
    skeleton_words,
    value_words,
    vertical_words,
)
from web.populations.words import source_words


def make_templates(directory: Path) -> Jinja2Templates:
    templates = Jinja2Templates(directory=str(directory))
    env = templates.env
    env.autoescape = True
    env.filters["when"] = _when
    env.filters["num"] = number  # the figures in the reader's locale (decimal comma)
    env.filters["when_iso"] = _when_iso
    env.filters["method_name"] = method_name
    env.globals["item_words"] = item_words
    env.filters["first_upper"] = _first_upper
    env.filters["value_words"] = value_words
    env.filters["skeleton_words"] = skeleton_words
    env.filters["vertical_words"] = vertical_words
    env.filters["field_note"] = field_note
    env.filters["engine_words"] = stored_words
    env.filters["source_words"] = source_words
    env.globals["angle_words"] = ANGLE_WORDS
    env.globals["page_counter"] = _page_counter
    catalog.install(env)
    return templates


def _when(value: datetime | None) -> str:
    return "" if value is None else as_utc(value).strftime("%Y-%m-%d %H:%M UTC")


#: The PDF's page footer, placeholders for CSS's page counters.
PAGE_COUNTER = N_("page %(page)s of %(pages)s")


def _page_counter() -> Markup:
    """The CSS ``content`` of the PDF's page footer in the reader's language: ``"page "
    counter(page) " of " counter(pages)`` in English."""

    def text(part: str) -> str:
        return '"' + part.replace("\\", "\\\\").replace('"', '\\"') + '"'

    pieces = re.split(r"(%\((?:page|pages)\)s)", catalog.gettext(PAGE_COUNTER))
    css = [
        f"counter({p[2:-2]})" if p in ("%(page)s", "%(pages)s") else text(p) for p in pieces if p
    ]
    return Markup(" ".join(css))


def _first_upper(text: str) -> str:
    """The first letter upper case, the rest as it is (``capitalize`` would lower German nouns)."""
    return text[:1].upper() + text[1:]


def _when_iso(value: str | None) -> str:
    """An ISO time kept in a JSON document (a sheet field's ``at``), as ``_when`` shows it."""
    return _when(datetime.fromisoformat(value)) if value else ""


def render(
    request: Request, name: str, context: Mapping[str, Any] | None = None, status: int = 200
) -> HTMLResponse:
    """``templates/<name>`` with ``user`` and ``csrf_token`` of the login (if any) added."""
    login = getattr(request.state, "login", None)
    ctx = {
        "user": login.user if login else None,
        "csrf_token": login.login.csrf_token if login else "",
        **(context or {}),
    }
    with catalog.speaking(user_language(request)):
        response: HTMLResponse = request.app.state.templates.TemplateResponse(
            request, name, ctx, status_code=status
        )
    return response


def user_language(request: Request) -> str | None:
    """The logged-in user's language (``None``: none chosen); before a login (the login page)
    the one the browser asks for (``Accept-Language``)."""
    login = getattr(request.state, "login", None)
    if login is None:
        return catalog.browser_language(request.headers.get("accept-language"))
    with Session(request.app.state.engine) as session:
        row = session.get(UserLanguage, login.user.id)
    return row.language if row is not None else None


def redirect(url: str) -> RedirectResponse:
    """After a successful POST: see other (the browser GETs ``url``)."""
    return RedirectResponse(url, status_code=303)


def submit(
    request: Request,
    template: str,
    context: Mapping[str, Any],
    action: Callable[[], str],
) -> Response:
    """Run a form's ``action`` (returns where to go next) or show the form again with errors.

    Validation errors give 422 with each message beside its field; a conflict (a name in use,
    an edit from an old version) gives 409 with the message on top. Nothing is saved then.
    """
    try:
        with catalog.speaking(user_language(request)):  # errors in the user's language
            url = action()
    except FormInvalid as exc:
        return render(request, template, {**context, "errors": exc.errors}, status=422)
    except (Conflict, Invalid) as exc:
        errors = {e["loc"]: e["msg"] for e in exc.errors}
        ctx = {**context, "errors": errors, "message": exc.message}
        return render(request, template, ctx, status=exc.status)
    return redirect(url)
