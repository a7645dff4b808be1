"""``POST /language``: the logged-in user's language for every page and PDF."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response
from sqlmodel import Session

from web.deps import LOGGED_IN, CurrentUser, SessionDep
from web.errors import Invalid
from web.i18n.catalog import DEFAULT, LANGUAGES
from web.i18n.catalog import gettext as _
from web.i18n.models import UserLanguage
from web.pages import redirect

pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


def language_of(session: Session, user_id: int | None) -> str:
    row = session.get(UserLanguage, user_id) if user_id is not None else None
    return row.language if row is not None else DEFAULT


@pages.post("/language", response_class=HTMLResponse)
async def choose_language(request: Request, session: SessionDep, user: CurrentUser) -> Response:
    form = await request.form()
    language = form.get("language")
    if language not in LANGUAGES:
        raise Invalid(
            _("unknown language '%(language)s'; choose one of %(languages)s")
            % {"language": language, "languages": ", ".join(LANGUAGES)},
            errors=[{"loc": "language", "msg": _("not offered")}],
        )
    row = session.get(UserLanguage, user.id) or UserLanguage(user_id=user.id, language=DEFAULT)  # type: ignore[arg-type]
    row.language = str(language)
    session.add(row)
    session.commit()
    back = form.get("next")
    return redirect(
        back
        if isinstance(back, str) and back.startswith("/") and not back.startswith("//")
        else "/"
    )
