"""Login throttling: per user name and per client address, growing delays after a few failed
logins, and a lockout that only an admin lifts (``/api/auth/throttles``, or
``python -m web users unlock``); lockouts and their lifting are in the audit log.

The policy (:class:`ThrottlePolicy`): the first ``free_failures`` failed logins in a row cost
nothing; each further one makes the next attempt wait ``base_delay_s`` doubled per failure,
up to ``max_delay_s`` (1, 2, 4, ... s). An attempt during the wait is refused (429 with
``Retry-After``) without the password being checked, so guessing is no faster than the delays
allow. A user name is locked after ``lock_user_after`` failures in a row, an address after
``lock_address_after``. A success clears the user name's count (not the address's: one
known account must not reset the counter for guessing others); counts older than
``forget_after_s`` without a further failure are forgotten (a lockout is not).

User names are throttled as typed, whether the user exists or not, so the answers do not
tell which names exist. The state is in the database, shared by every server process.
The clock is passed in (:class:`LoginThrottle`), so tests drive it without waiting.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta
from types import SimpleNamespace
from typing import Literal

from sqlalchemy import delete
from sqlmodel import Session, col, select

from web.audit.service import record
from web.auth.models import LoginThrottle as ThrottleRow
from web.auth.models import User
from web.db import as_utc, utcnow
from web.errors import AppError, NotFound
from web.i18n.catalog import gettext as _

Kind = Literal["user", "address"]
#: Who the audit log names for a lockout: no user did it.
THROTTLE_ACTOR = SimpleNamespace(id=None, username="(login throttle)")


class TooManyAttempts(AppError):
    """429: wait (``Retry-After``), or ask an admin to lift a lockout."""

    status = 429

    def __init__(self, message: str, retry_after_s: int | None) -> None:
        super().__init__(message)
        self.headers = {} if retry_after_s is None else {"Retry-After": str(retry_after_s)}


@dataclass(frozen=True)
class ThrottlePolicy:
    free_failures: int = 3
    base_delay_s: float = 1.0
    max_delay_s: float = 300.0
    lock_user_after: int = 10
    lock_address_after: int = 50
    forget_after_s: float = 3600.0

    def delay_s(self, failures: int) -> float:
        """Seconds the next attempt waits after ``failures`` failed logins in a row."""
        extra = failures - self.free_failures
        if extra <= 0:
            return 0.0
        return min(self.max_delay_s, self.base_delay_s * 2.0 ** min(extra - 1, 60))

    def locks(self, kind: Kind, failures: int) -> bool:
        limit = self.lock_user_after if kind == "user" else self.lock_address_after
        return failures >= limit


def _user_key(username: str) -> str:
    return username.strip()[:200]


class LoginThrottle:
    """The throttle of one app: ``policy`` and ``clock`` (aware UTC ``datetime``) passed in."""

    def __init__(
        self, policy: ThrottlePolicy | None = None, clock: Callable[[], datetime] = utcnow
    ) -> None:
        self.policy = policy or ThrottlePolicy()
        self.clock = clock

    def _rows(self, session: Session, username: str, address: str) -> list[ThrottleRow]:
        keys = [("user", _user_key(username)), ("address", address[:200])]
        rows = []
        for kind, key in keys:
            row = session.exec(
                select(ThrottleRow).where(ThrottleRow.kind == kind, ThrottleRow.key == key)
            ).first()
            if row is not None:
                rows.append(row)
        return rows

    def check(self, session: Session, username: str, address: str) -> None:
        """Raise :class:`TooManyAttempts` when this user name or address may not try now."""
        now = self.clock()
        for row in self._rows(session, username, address):
            if row.locked_at is not None:
                raise TooManyAttempts(
                    (
                        _(
                            "this user name is locked after %(n)s failed logins: an "
                            "administrator must unlock it"
                        )
                        if row.kind == "user"
                        else _(
                            "logins from your address are locked after %(n)s failed logins: "
                            "an administrator must unlock them"
                        )
                    )
                    % {"n": row.failures},
                    None,
                )
            wait = (as_utc(row.blocked_until) - now).total_seconds()
            if wait > 0:
                raise TooManyAttempts(
                    (
                        _("too many failed logins for this user name: try again in %(s)s s")
                        if row.kind == "user"
                        else _("too many failed logins from your address: try again in %(s)s s")
                    )
                    % {"s": math.ceil(wait)},
                    math.ceil(wait),
                )

    def failed(self, session: Session, username: str, address: str) -> None:
        """Count a failed login for both keys (committed); lockouts go to the audit log."""
        now = self.clock()
        # Counts long forgotten are dropped here, so guessing from many addresses or names
        # does not grow the table without bound (lockouts stay until lifted).
        stale = now - timedelta(seconds=self.policy.forget_after_s)
        session.execute(
            delete(ThrottleRow).where(
                col(ThrottleRow.locked_at).is_(None), col(ThrottleRow.last_failure_at) < stale
            )
        )
        keys: tuple[tuple[Kind, str], ...] = (
            ("user", _user_key(username)),
            ("address", address[:200]),
        )
        for kind, key in keys:
            row = session.exec(
                select(ThrottleRow)
                .where(ThrottleRow.kind == kind, ThrottleRow.key == key)
                .with_for_update()
            ).first()
            if row is None:
                row = ThrottleRow(kind=kind, key=key, last_failure_at=now, blocked_until=now)
                session.add(row)
            elif (
                row.locked_at is None
                and (now - as_utc(row.last_failure_at)).total_seconds() > self.policy.forget_after_s
            ):
                row.failures = 0
            row.failures += 1
            row.last_failure_at = now
            row.blocked_until = now + timedelta(seconds=self.policy.delay_s(row.failures))
            if row.locked_at is None and self.policy.locks(kind, row.failures):
                row.locked_at = now
                session.flush()
                record(
                    session,
                    THROTTLE_ACTOR,
                    "lock",
                    row,
                    summary=f"{kind} {key!r} locked after {row.failures} failed logins",
                    changes={"locked": [False, True], "failures": [None, row.failures]},
                )
        session.commit()

    def succeeded(self, session: Session, username: str) -> None:
        """A good login clears its user name's count (never a lockout: checked before)."""
        row = session.exec(
            select(ThrottleRow).where(
                ThrottleRow.kind == "user", ThrottleRow.key == _user_key(username)
            )
        ).first()
        if row is not None and row.locked_at is None:
            session.delete(row)
            session.commit()


def throttles(session: Session) -> list[ThrottleRow]:
    """Every counted user name and address, locked ones first."""
    return list(
        session.exec(
            select(ThrottleRow).order_by(
                col(ThrottleRow.locked_at).is_(None), col(ThrottleRow.last_failure_at).desc()
            )
        ).all()
    )


def lift(session: Session, kind: Kind, key: str, *, by: User | SimpleNamespace) -> ThrottleRow:
    """Lift the lockout and the delays of a user name or address (audited, committed)."""
    row = session.exec(
        select(ThrottleRow).where(ThrottleRow.kind == kind, ThrottleRow.key == key)
    ).first()
    if row is None:
        raise NotFound(f"no failed logins are counted for {kind} {key!r}")
    record(
        session,
        by,
        "unlock",
        row,
        summary=f"{kind} {key!r} unlocked after {row.failures} failed logins",
        changes={"locked": [row.locked_at is not None, False], "failures": [row.failures, 0]},
    )
    session.delete(row)
    session.commit()
    return row
