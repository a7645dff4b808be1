"""Logging in and out (pages and ``/api/auth``) and user management (``/api/users``, admins)."""

from __future__ import annotations

from typing import Annotated
from urllib.parse import urlsplit

from fastapi import APIRouter, Path, Request, Response
from fastapi.responses import HTMLResponse
from sqlmodel import Session, col, select

from web.auth import service
from web.auth import throttle as throttling
from web.auth.models import LoginThrottle as LoginThrottleRow
from web.auth.models import User
from web.auth.schemas import LoginIn, Me, ThrottlePublic, UserCreate, UserPublic
from web.auth.security import new_token, same_token
from web.auth.throttle import LoginThrottle, TooManyAttempts
from web.deps import LOGGED_IN, SESSION_COOKIE, AdminUser, CurrentLogin, SessionDep, SettingsDep
from web.errors import Invalid, NotAuthenticated, NotFound
from web.forms import form_fields, parse
from web.i18n.catalog import N_, browser_language, use
from web.i18n.catalog import gettext as _
from web.pages import redirect, render, submit
from web.schemas import MAX_ID, Page
from web.settings import Settings

#: Login form CSRF (before there is a login): a random cookie echoed by the form.
LOGIN_CSRF_COOKIE = "ergotrack_login_csrf"
BAD_LOGIN = N_("wrong user name or password")
EXPIRED_LOGIN_FORM = N_("the login form expired; please log in again")

public = APIRouter(include_in_schema=False)
api_public = APIRouter(prefix="/api/auth", tags=["auth"])
api = APIRouter(prefix="/api", tags=["auth"], dependencies=LOGGED_IN)
pages = APIRouter(tags=["pages"], dependencies=LOGGED_IN, include_in_schema=False)


def _set_login_cookie(response: Response, token: str, settings: Settings) -> None:
    response.set_cookie(
        SESSION_COOKIE,
        token,
        # The browser keeps it for the login's longest life; the server ends it earlier
        # after ERGOTRACK_SESSION_HOURS without activity.
        max_age=int(settings.session_max_hours * 3600),
        httponly=True,
        samesite="lax",
        secure=settings.cookie_secure,
        path="/",
    )


def _safe_next(target: str | None) -> str:
    """Only a path on this site (no ``//host`` or scheme): no open redirect."""
    if not target:
        return "/"
    parts = urlsplit(target)
    if parts.scheme or parts.netloc or not target.startswith("/") or target.startswith("//"):
        return "/"
    return target


def client_address(request: Request) -> str:
    """The client's address as the server sees it (behind a proxy: the address uvicorn's
    ``--forwarded-allow-ips`` lets it take from ``X-Forwarded-For``)."""
    return request.client.host if request.client is not None else "unknown"


def _authenticate(request: Request, session: Session, username: str, password: str) -> User | None:
    """The user, or ``None`` for a wrong name or password (counted by the throttle); raises
    :class:`TooManyAttempts` while this name or address must wait or is locked."""
    throttle: LoginThrottle = request.app.state.login_throttle
    address = client_address(request)
    throttle.check(session, username, address)
    user = service.authenticate(session, username, password)
    if user is None:
        throttle.failed(session, username, address)
    else:
        throttle.succeeded(session, username)
    return user


@public.get("/login", response_class=HTMLResponse)
def login_form(request: Request, settings: SettingsDep, next: str = "/") -> Response:
    token = new_token()
    response = render(request, "login.html", {"next": _safe_next(next), "login_csrf": token})
    response.set_cookie(
        LOGIN_CSRF_COOKIE, token, httponly=True, samesite="strict", secure=settings.cookie_secure
    )
    return response


@public.post("/login", response_class=HTMLResponse)
async def login_submit(request: Request, session: SessionDep, settings: SettingsDep) -> Response:
    # Nobody is logged in yet: messages (the throttle's too) in the browser's language.
    use(browser_language(request.headers.get("accept-language")))
    form = await request.form()
    values = form_fields(form, skip=("password",))
    next_url = _safe_next(values.get("next"))
    context = {"next": next_url, "login_csrf": request.cookies.get(LOGIN_CSRF_COOKIE, "")}
    if not same_token(values.get("csrf_token"), request.cookies.get(LOGIN_CSRF_COOKIE)):
        message = _(EXPIRED_LOGIN_FORM)
        return render(request, "login.html", {**context, "message": message}, status=403)
    password = form.get("password")
    username = values.get("username", "")
    try:
        user = _authenticate(
            request, session, username, password if isinstance(password, str) else ""
        )
    except TooManyAttempts as exc:
        ctx = {**context, "message": exc.message, "username": username}
        refused = render(request, "login.html", ctx, status=429)
        refused.headers.update(exc.headers)
        return refused
    if user is None:
        ctx = {**context, "message": _(BAD_LOGIN), "username": username}
        return render(request, "login.html", ctx, status=401)
    token, _login = service.start_login(
        session, user, settings.session_hours, settings.session_max_hours
    )
    response = redirect(next_url)
    _set_login_cookie(response, token, settings)
    response.delete_cookie(LOGIN_CSRF_COOKIE)
    return response


@pages.post("/logout")
def logout(login: CurrentLogin, session: SessionDep) -> Response:
    service.end_login(session, login.login)
    response = redirect("/login")
    response.delete_cookie(SESSION_COOKIE)
    return response


@api_public.post("/login", response_model=Me)
def api_login(
    data: LoginIn, request: Request, response: Response, session: SessionDep, settings: SettingsDep
) -> Me:
    """Log in; the cookie is set, and the CSRF token for unsafe requests is returned."""
    if not request.headers.get("content-type", "").startswith("application/json"):
        # A form post from another site cannot set this header: login CSRF is refused.
        raise Invalid(_("send the login as application/json"))
    user = _authenticate(request, session, data.username, data.password)
    if user is None:
        raise NotAuthenticated(BAD_LOGIN)
    token, login = service.start_login(
        session, user, settings.session_hours, settings.session_max_hours
    )
    _set_login_cookie(response, token, settings)
    return Me(user=UserPublic.model_validate(user), csrf_token=login.csrf_token)


@api.get("/auth/me", response_model=Me)
async def me(login: CurrentLogin) -> Me:
    return Me(user=UserPublic.model_validate(login.user), csrf_token=login.login.csrf_token)


@api.post("/auth/logout", status_code=204)
def api_logout(login: CurrentLogin, session: SessionDep) -> Response:
    service.end_login(session, login.login)
    response = Response(status_code=204)
    response.delete_cookie(SESSION_COOKIE)
    return response


@api.get("/users", response_model=Page[UserPublic])
def list_users(session: SessionDep, _admin: AdminUser) -> Page[UserPublic]:
    rows = session.exec(select(User).order_by(col(User.username))).all()
    return Page(data=[UserPublic.model_validate(u) for u in rows], count=len(rows))


@api.post("/users", response_model=UserPublic, status_code=201)
def create_user(data: UserCreate, session: SessionDep, admin: AdminUser) -> User:
    return service.create_user(session, data, by=admin)


@api.get("/auth/throttles", response_model=Page[ThrottlePublic])
def list_throttles(session: SessionDep, _admin: AdminUser) -> Page[ThrottlePublic]:
    """User names and addresses with failed logins counted, locked ones first (admins)."""
    rows = throttling.throttles(session)
    return Page(data=[ThrottlePublic.model_validate(r) for r in rows], count=len(rows))


@api.delete("/auth/throttles/{throttle_id}", status_code=204)
def lift_throttle(
    throttle_id: Annotated[int, Path(ge=1, le=MAX_ID)], session: SessionDep, admin: AdminUser
) -> Response:
    """Lift a lockout (and the delays) of a user name or address; in the audit log."""
    row = session.get(LoginThrottleRow, throttle_id)
    if row is None:
        raise NotFound(
            _("no throttle %(id)s: GET /api/auth/throttles lists them") % {"id": throttle_id}
        )
    throttling.lift(session, row.kind, row.key, by=admin)  # type: ignore[arg-type]
    return Response(status_code=204)


@pages.get("/users", response_class=HTMLResponse)
def users_page(request: Request, session: SessionDep, _admin: AdminUser) -> Response:
    users = session.exec(select(User).order_by(col(User.username))).all()
    return render(request, "users.html", {"users": users, "values": {}, "errors": {}})


@pages.post("/users", response_class=HTMLResponse)
async def users_add(request: Request, session: SessionDep, admin: AdminUser) -> Response:
    values = form_fields(await request.form(), skip=("csrf_token",))
    users = session.exec(select(User).order_by(col(User.username))).all()
    shown = {k: v for k, v in values.items() if k != "password"}

    def action() -> str:
        service.create_user(session, parse(UserCreate, values), by=admin)
        return "/users"

    return submit(request, "users.html", {"users": users, "values": shown}, action)
