"""Database engine, the per-request session, migrations, and optimistic locking.

The schema is made and changed only by the Alembic scripts in ``migrations/``;
:func:`upgrade` runs them up to ``head`` when the app starts.
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Any

import sqlalchemy as sa
from alembic import command
from alembic.config import Config
from sqlalchemy import event
from sqlalchemy.engine import Engine
from sqlmodel import Session, SQLModel

from web.errors import Conflict
from web.i18n.catalog import gettext as _
from web.settings import Settings

#: Constraint names that Alembic can find again (fastapi-best-practices' convention).
NAMING_CONVENTION: dict[str, str] = {
    "ix": "%(column_0_label)s_idx",
    "uq": "%(table_name)s_%(column_0_name)s_key",
    "ck": "%(table_name)s_%(constraint_name)s_check",
    "fk": "%(table_name)s_%(column_0_name)s_fkey",
    "pk": "%(table_name)s_pkey",
}
SQLModel.metadata.naming_convention = NAMING_CONVENTION


def utcnow() -> datetime:
    """Now, in UTC, timezone-aware (every stored time is UTC)."""
    return datetime.now(UTC)


def as_utc(value: datetime) -> datetime:
    """A stored time as aware UTC (SQLite hands them back naive)."""
    return value if value.tzinfo is not None else value.replace(tzinfo=UTC)


def make_engine(settings: Settings) -> Engine:
    """An engine for ``settings``; SQLite gets foreign keys on and its folder made."""
    url = settings.sqlalchemy_url
    if url.startswith("sqlite"):
        settings.data_dir.mkdir(parents=True, exist_ok=True)
        engine = sa.create_engine(url, connect_args={"check_same_thread": False})
        event.listen(engine, "connect", _sqlite_pragmas)
        return engine
    return sa.create_engine(url, pool_pre_ping=True)


def _sqlite_pragmas(dbapi_connection: Any, _record: Any) -> None:
    cursor = dbapi_connection.cursor()
    cursor.execute("PRAGMA foreign_keys=ON")
    cursor.execute("PRAGMA busy_timeout=5000")
    cursor.close()


def use_wal(engine: Engine) -> None:
    """SQLite: switch the database file to write-ahead logging (kept in the file), so several
    server processes read while one writes. Other databases: nothing to do."""
    if engine.dialect.name == "sqlite":
        with engine.connect() as conn:
            conn.exec_driver_sql("PRAGMA journal_mode=WAL")


def alembic_config(settings: Settings, engine: Engine | None = None) -> Config:
    """Alembic's configuration for this app; ``engine`` (if given) is the one it migrates."""
    config = Config()
    config.set_main_option("script_location", str(settings.migrations_dir))
    config.set_main_option("sqlalchemy.url", settings.sqlalchemy_url.replace("%", "%%"))
    if engine is not None:
        config.attributes["engine"] = engine
    return config


def upgrade(settings: Settings, engine: Engine, revision: str = "head") -> None:
    """Bring the database schema up to ``revision`` (default: the newest)."""
    command.upgrade(alembic_config(settings, engine), revision)


def downgrade(settings: Settings, engine: Engine, revision: str) -> None:
    """Take the database schema down to ``revision`` (``"base"``: empty)."""
    command.downgrade(alembic_config(settings, engine), revision)


def open_session(engine: Engine) -> Session:
    """A session as requests get it (objects stay readable after a commit); use it in
    ``with``. Making it does no I/O: it connects on first use."""
    return Session(engine, expire_on_commit=False)


def claim_version(session: Session, model: type[SQLModel], row_id: int, expected: int) -> int:
    """Move row ``row_id`` of ``model`` from ``expected`` to the next version, or raise 409.

    The conditional UPDATE is the lock: of two edits made from the same version, the second
    finds the version already moved (PostgreSQL makes it wait for the first's commit) and gets
    :class:`~web.errors.Conflict` instead of overwriting the first.
    """
    table = model.__table__  # type: ignore[attr-defined]
    result = session.execute(
        sa.update(table)
        .where(table.c.id == row_id, table.c.version == expected)
        .values(version=expected + 1)
    )
    if result.rowcount != 1:  # type: ignore[attr-defined]
        current = session.execute(
            sa.select(table.c.version).where(table.c.id == row_id)
        ).scalar_one_or_none()
        raise Conflict(
            _(
                "this %(what)s was changed by someone else (version %(current)s, your copy is "
                "version %(expected)s); reload it and apply your change again"
            )
            % {"what": _(model.__name__.lower()), "current": current, "expected": expected},
            current_version=current,
        )
    return expected + 1
