"""The steps every domain service shares: find or 404, versioned edit, audited save."""

from __future__ import annotations

from typing import Any, TypeVar

from sqlalchemy.exc import IntegrityError
from sqlmodel import Session, SQLModel

from web.audit.service import diff, record
from web.auth.models import User
from web.db import claim_version, utcnow
from web.errors import Conflict, NotFound
from web.i18n.catalog import gettext as _

M = TypeVar("M", bound=SQLModel)


def get_or_404(session: Session, model: type[M], row_id: int, what: str | None = None) -> M:
    row = session.get(model, row_id)
    if row is None:
        raise NotFound(
            _("no %(what)s with id %(id)s")
            % {"what": _(what or model.__name__.lower()), "id": row_id}
        )
    return row


def edit(
    session: Session,
    row: M,
    expected_version: int,
    apply: dict[str, Any],
    *,
    user: User,
    snapshot: Any,
    summary: str,
    action: str = "update",
) -> M:
    """Apply ``apply`` to ``row`` if it is still at ``expected_version`` (else 409), audited.

    ``snapshot(row) -> dict`` gives the audited view before and after.
    """
    before = snapshot(row)
    row.version = claim_version(session, type(row), row.id, expected_version)  # type: ignore[attr-defined]
    for key, value in apply.items():
        setattr(row, key, value)
    if hasattr(row, "updated_at"):
        row.updated_at = utcnow()
    session.add(row)
    session.flush()
    changes = diff(before, snapshot(row))
    record(session, user, action, row, summary=summary, changes=changes)
    commit(session)
    session.refresh(row)
    return row


def create(session: Session, row: M, *, user: User, snapshot: Any, summary: str) -> M:
    """Insert ``row`` and its audit entry in one transaction."""
    session.add(row)
    session.flush()
    record(session, user, "create", row, summary=summary, changes=diff({}, snapshot(row)))
    commit(session)
    session.refresh(row)
    return row


def remove(session: Session, row: M, expected_version: int, *, user: User, summary: str) -> None:
    """Delete ``row`` if still at ``expected_version``; 409 when something refers to it."""
    claim_version(session, type(row), row.id, expected_version)  # type: ignore[attr-defined]
    record(session, user, "delete", row, summary=summary)
    session.delete(row)
    from web.audit.sentences import summary_words  # the audit's words, which import this

    commit(
        session,
        referenced=_("%(what)s is still referred to (by a session or sheet)")
        % {"what": summary_words(summary)},
    )


def commit(session: Session, *, referenced: str | None = None) -> None:
    """Commit; a constraint violation rolls back everything and becomes a 409."""
    try:
        session.commit()
    except IntegrityError as exc:
        session.rollback()
        raise Conflict(
            referenced or _("the change conflicts with stored data: %(why)s") % {"why": exc.orig}
        ) from None
