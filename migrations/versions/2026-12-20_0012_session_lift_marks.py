"""Sessions: the lifts marked in the recording (NIOSH origin and destination instants per lift
task, with who marked them and when).

Revision ID: 0012
Revises: 0011
Create Date: 2026-12-20 02:10:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0012"
down_revision: str | None = "0011"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("recording_session") as batch:
        batch.add_column(sa.Column("lift_marks", sa.JSON(), nullable=False, server_default="[]"))


def downgrade() -> None:
    with op.batch_alter_table("recording_session") as batch:
        batch.drop_column("lift_marks")
