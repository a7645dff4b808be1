"""Dependencies as types: the DB session, the logged-in user, roles and the CSRF check."""

from __future__ import annotations

from collections.abc import AsyncIterator, Awaitable, Callable
from typing import Annotated

from fastapi import Depends, Request
from sqlmodel import Session

from web.auth.models import Role, User
from web.auth.security import same_token
from web.auth.service import Login, find_login, renew_login
from web.body_limit import UPLOAD_ROUTES
from web.db import open_session
from web.errors import Forbidden, NotAuthenticated
from web.i18n import catalog
from web.i18n.catalog import gettext as _
from web.i18n.models import UserLanguage
from web.settings import Settings

#: The login cookie: a random token, HttpOnly, SameSite=Lax, Secure unless configured off.
SESSION_COOKIE = "ergotrack_session"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
CSRF_HEADER = "x-csrf-token"
CSRF_FIELD = "csrf_token"


# Dependencies are ``async def``, and so are the endpoints that only read the database and
# render (see docs/benchmarks.md, "Web app"): FastAPI runs a plain ``def`` dependency or
# endpoint in its thread pool, a hand-over to another thread and back for each on every
# request. The work itself is Python holding the GIL around short local database reads, so the
# threads gave no parallelism (the server processes give it), only that cost: under the
# benchmark's 8 clients it was about a third of the servers' CPU. Endpoints that write, render
# PDFs, analyse, read recording files or call the fusion service stay ``def`` (thread pool), so
# a long request or a lock wait never holds up the event loop.


async def get_db(request: Request) -> AsyncIterator[Session]:
    """One session per request: committed by the service code, rolled back on error."""
    with open_session(request.app.state.engine) as session:
        yield session


async def get_settings(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


SessionDep = Annotated[Session, Depends(get_db)]
SettingsDep = Annotated[Settings, Depends(get_settings)]


async def current_login(request: Request, session: SessionDep) -> Login:
    """The request's login; 401 (pages: a redirect to the login page) without one (one
    unique-index lookup, on the event loop; and at most once a minute a write that moves the
    login's end on)."""
    login = find_login(session, request.cookies.get(SESSION_COOKIE))
    if login is None:
        raise NotAuthenticated(_("log in first: this needs a logged-in user"))
    settings: Settings = request.app.state.settings
    # The login lasts ERGOTRACK_SESSION_HOURS without activity: this request is activity.
    renew_login(session, login.login, settings.session_hours, settings.session_max_hours)
    request.state.login = login
    chosen = session.get(UserLanguage, login.user.id)
    catalog.use(chosen.language if chosen is not None else None)
    return login


CurrentLogin = Annotated[Login, Depends(current_login)]


async def current_user(login: CurrentLogin) -> User:
    return login.user


CurrentUser = Annotated[User, Depends(current_user)]


async def check_csrf(request: Request, login: CurrentLogin) -> None:
    """Every state-changing request carries the login's CSRF token (header or form field)."""
    if request.method in SAFE_METHODS:
        return
    token = request.headers.get(CSRF_HEADER)
    if token is None and request.headers.get("content-type", "").startswith(
        ("application/x-www-form-urlencoded", "multipart/form-data")
    ):
        streamed = (request.method, request.scope["path"]) in UPLOAD_ROUTES
        if streamed and request.headers["content-type"].startswith("multipart/form-data"):
            # An import is streamed, not parsed here (that would spool it whole): its
            # stream checks the form's token before any of the file is written.
            request.state.csrf_in_stream = login.login.csrf_token
            return
        value = (await request.form()).get(CSRF_FIELD)
        token = value if isinstance(value, str) else None
    if not same_token(token, login.login.csrf_token):
        raise Forbidden(
            _(
                "missing or wrong CSRF token: reload the page and send the form again "
                "(API clients: the %(header)s header from GET /api/auth/me)"
            )
            % {"header": CSRF_HEADER}
        )


#: Put on every router that needs a login: authentication, then CSRF for unsafe methods.
LOGGED_IN = [Depends(check_csrf)]


def require_role(*roles: Role) -> Callable[[User], Awaitable[User]]:
    """A dependency that lets only ``roles`` through (403 for the others)."""

    async def dependency(user: CurrentUser) -> User:
        if user.role not in roles:
            names = _(" or ").join(_(str(r)) for r in roles)
            raise Forbidden(
                _("this needs the %(names)s role; you are %(role)s")
                % {"names": names, "role": _(str(user.role))}
            )
        return user

    return dependency


AdminUser = Annotated[User, Depends(require_role(Role.ADMIN))]
ExpertUser = Annotated[User, Depends(require_role(Role.EXPERT))]
