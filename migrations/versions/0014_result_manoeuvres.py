"""each result of a scenario with station keeping flown keeps its manoeuvre list

Revision ID: 0014
Revises: 0013
Create Date: 2026-12-17 15:30:00
"""

import sqlalchemy as sa
from alembic import op

revision = "0014"
down_revision = "0013"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column("results", sa.Column("manoeuvres", sa.JSON(), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("results") as batch:
        batch.drop_column("manoeuvres")
