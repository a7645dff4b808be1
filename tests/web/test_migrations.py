"""Migrations up and down on SQLite and on a real PostgreSQL; the models match the DDL."""

from __future__ import annotations

from pathlib import Path

import pytest
import sqlalchemy as sa
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlmodel import SQLModel

import web.models  # noqa: F401
from web import db
from web.settings import Settings

TABLES = {
    "app_user",
    "login_session",
    "station",
    "station_task",
    "worker",
    "recording_session",
    "assessment",
    "audit_entry",
    "session_analysis",
    "rig_registration",
    "login_throttle",
    "user_language",
    "population_table",
}


@pytest.fixture(params=["sqlite", "postgresql"])
def database(request: pytest.FixtureRequest, tmp_path: Path) -> Settings:
    if request.param == "sqlite":
        return Settings(data_dir=tmp_path)
    return Settings(data_dir=tmp_path, database_url=request.getfixturevalue("postgres_url"))


def tables(engine: sa.Engine) -> set[str]:
    return set(sa.inspect(engine).get_table_names()) - {"alembic_version"}


def test_single_head(tmp_path: Path) -> None:
    script = ScriptDirectory.from_config(db.alembic_config(Settings(data_dir=tmp_path)))
    assert len(script.get_heads()) == 1


def test_up_down_up(database: Settings) -> None:
    engine = db.make_engine(database)
    db.upgrade(database, engine)
    assert tables(engine) == TABLES
    db.downgrade(database, engine, "base")
    assert tables(engine) == set()
    db.upgrade(database, engine)
    assert tables(engine) == TABLES
    engine.dispose()


def test_models_match_migrations(database: Settings) -> None:
    engine = db.make_engine(database)
    db.upgrade(database, engine)
    with engine.connect() as conn:
        context = MigrationContext.configure(conn, opts={"compare_type": True})
        assert compare_metadata(context, SQLModel.metadata) == []
    engine.dispose()


def test_every_revision_steps_down_and_up(database: Settings) -> None:
    engine = db.make_engine(database)
    script = ScriptDirectory.from_config(db.alembic_config(database))
    revisions = list(reversed(list(script.walk_revisions())))
    for rev in revisions:
        db.upgrade(database, engine, rev.revision)
        db.downgrade(database, engine, rev.down_revision or "base")
        db.upgrade(database, engine, rev.revision)
    assert tables(engine) == TABLES
    engine.dispose()
