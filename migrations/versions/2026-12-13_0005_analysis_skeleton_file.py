"""Session analysis: the stored analysed skeleton (file and SHA-256) for playback.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-13 14:00:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0005"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    # Analyses stored before have no file: playback computes their skeleton from the recording.
    with op.batch_alter_table("session_analysis") as batch:
        batch.add_column(
            sa.Column("skeleton_file", sa.String(length=255), nullable=False, server_default="")
        )
        batch.add_column(
            sa.Column("skeleton_sha256", sa.String(length=64), nullable=False, server_default="")
        )


def downgrade() -> None:
    with op.batch_alter_table("session_analysis") as batch:
        batch.drop_column("skeleton_sha256")
        batch.drop_column("skeleton_file")
