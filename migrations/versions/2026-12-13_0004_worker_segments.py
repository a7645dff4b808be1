"""Workers: the source session and per-bone statistics of measured segment lengths.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-13 13:00:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0004"
down_revision: str | None = "0003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("worker") as batch:
        batch.add_column(sa.Column("segments_session_id", sa.Integer(), nullable=True))
        batch.add_column(sa.Column("segment_stats", sa.JSON(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("worker") as batch:
        batch.drop_column("segment_stats")
        batch.drop_column("segments_session_id")
