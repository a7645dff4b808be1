"""Workers: erasure (pseudonymised or deleted, when) and anthropometry with its population;
sessions: when their recording was erased.

An erased worker keeps no body facts (stature, mass and sex become nullable); a session kept
only because a signed-off sheet stands on it records when its recording was erased.

Revision ID: 0010
Revises: 0009
Create Date: 2026-12-19 23:00:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0010"
down_revision: str | None = "0009"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("worker") as batch:
        batch.alter_column("stature_mm", existing_type=sa.Integer(), nullable=True)
        batch.alter_column("mass_kg", existing_type=sa.Float(), nullable=True)
        batch.alter_column("sex", existing_type=sa.String(length=8), nullable=True)
        batch.add_column(sa.Column("anthropometry", sa.JSON(), nullable=True))
        batch.add_column(
            sa.Column("erasure", sa.String(length=16), nullable=False, server_default="")
        )
        batch.add_column(sa.Column("erased_at", sa.DateTime(timezone=True), nullable=True))
        batch.create_check_constraint(
            op.f("worker_erasure_check"), "erasure IN ('', 'pseudonymised', 'deleted')"
        )
    with op.batch_alter_table("recording_session") as batch:
        batch.add_column(sa.Column("erased_at", sa.DateTime(timezone=True), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("recording_session") as batch:
        batch.drop_column("erased_at")
    # Erased workers have no body facts: they cannot go back under the NOT NULL columns.
    op.execute("DELETE FROM worker WHERE stature_mm IS NULL OR mass_kg IS NULL OR sex IS NULL")
    with op.batch_alter_table("worker") as batch:
        batch.drop_constraint(op.f("worker_erasure_check"), type_="check")
        batch.drop_column("erased_at")
        batch.drop_column("erasure")
        batch.drop_column("anthropometry")
        batch.alter_column("sex", existing_type=sa.String(length=8), nullable=False)
        batch.alter_column("mass_kg", existing_type=sa.Float(), nullable=False)
        batch.alter_column("stature_mm", existing_type=sa.Integer(), nullable=False)
