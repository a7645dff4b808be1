"""Users and logins: create, authenticate, start and end a login, find it from the cookie."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy import delete
from sqlmodel import Session, select

from web.audit.service import record
from web.auth.models import LoginSession, User
from web.auth.schemas import UserCreate
from web.auth.security import hash_password, new_token, token_digest, verify_password
from web.db import as_utc, utcnow
from web.errors import Conflict
from web.i18n.catalog import gettext as _


@dataclass(frozen=True)
class Login:
    """The user behind a request and their login (for its CSRF token)."""

    user: User
    login: LoginSession


def create_user(session: Session, data: UserCreate, *, by: User | None = None) -> User:
    """Add a user (committed); 409 when the name is taken."""
    if session.exec(select(User).where(User.username == data.username)).first() is not None:
        raise Conflict(_("user '%(name)s' exists already") % {"name": data.username})
    user = User(
        username=data.username,
        full_name=data.full_name,
        role=data.role,
        password_hash=hash_password(data.password),
    )
    session.add(user)
    session.flush()
    record(
        session,
        by or user,
        "create",
        user,
        summary=f"user {user.username} ({user.role})",
        changes={"username": [None, user.username], "role": [None, str(user.role)]},
    )
    session.commit()
    return user


def authenticate(session: Session, username: str, password: str) -> User | None:
    """The active user with this name and password, else ``None`` (same time either way)."""
    user = session.exec(select(User).where(User.username == username)).first()
    ok = verify_password(password, user.password_hash if user else None)
    return user if ok and user is not None and user.is_active else None


#: A login's end is moved on at most this often (a write per request would cost every read).
RENEW_EVERY = timedelta(minutes=1)


def start_login(
    session: Session, user: User, hours: float, max_hours: float | None = None
) -> tuple[str, LoginSession]:
    """A new login for ``user`` ending after ``hours`` without activity (and after
    ``max_hours`` at most): returns the cookie token (stored only hashed) and the row."""
    token = new_token()
    now = utcnow()
    end = now + timedelta(hours=hours)
    if max_hours is not None:
        end = min(end, now + timedelta(hours=max_hours))
    login = LoginSession(
        token_hash=token_digest(token),
        csrf_token=new_token(),
        user_id=user.id,  # type: ignore[arg-type]
        created_at=now,
        expires_at=end,
    )
    session.add(login)
    # Expired logins of anyone are dropped here, so the table does not grow without bound.
    session.execute(delete(LoginSession).where(LoginSession.expires_at < now))  # type: ignore[arg-type]
    session.commit()
    return token, login


def find_login(session: Session, token: str | None) -> Login | None:
    """The live login for a cookie token, or ``None`` (unknown, expired, user disabled)."""
    if not token:
        return None
    row = session.exec(
        select(LoginSession, User)
        .join(User, User.id == LoginSession.user_id)  # type: ignore[arg-type]
        .where(LoginSession.token_hash == token_digest(token))
    ).first()
    if row is None:
        return None
    login, user = row
    if as_utc(login.expires_at) < utcnow() or not user.is_active:
        return None
    return Login(user=user, login=login)


def renew_login(
    session: Session,
    login: LoginSession,
    hours: float,
    max_hours: float,
    now: datetime | None = None,
) -> bool:
    """Activity: move the login's end to ``hours`` from now (never past ``max_hours`` after
    it began); written at most every :data:`RENEW_EVERY`. Whether it was written."""
    now = now or utcnow()
    end = min(now + timedelta(hours=hours), as_utc(login.created_at) + timedelta(hours=max_hours))
    if end - as_utc(login.expires_at) < RENEW_EVERY:
        return False
    login.expires_at = end
    session.add(login)
    session.commit()
    return True


def end_login(session: Session, login: LoginSession) -> None:
    session.delete(login)
    session.commit()
