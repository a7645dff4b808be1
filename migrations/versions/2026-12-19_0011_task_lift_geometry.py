"""Station tasks: the lift's geometry as measured at the workplace (NIOSH H and V at the origin
and the destination, the asymmetry angle A), for lifts the hand trajectory does not show.

Revision ID: 0011
Revises: 0010
Create Date: 2026-12-19 23:15:00
"""

from __future__ import annotations

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0011"
down_revision: str | None = "0010"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

COLUMNS = ("h_origin_cm", "v_origin_cm", "h_destination_cm", "v_destination_cm", "a_deg")


def upgrade() -> None:
    with op.batch_alter_table("station_task") as batch:
        for name in COLUMNS:
            batch.add_column(sa.Column(f"lift_{name}", sa.Float(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("station_task") as batch:
        for name in reversed(COLUMNS):
            batch.drop_column(f"lift_{name}")
