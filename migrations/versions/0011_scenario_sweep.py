"""each scenario names the sweep or design it is a point of

Revision ID: 0011
Revises: 0010
Create Date: 2026-12-17 11:00:00
"""

import sqlalchemy as sa
from alembic import op

revision = "0011"
down_revision = "0010"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.add_column("scenarios", sa.Column("sweep_id", sa.String(length=36), nullable=True))
    op.create_index(op.f("ix_scenarios_sweep_id"), "scenarios", ["sweep_id"], unique=False)


def downgrade() -> None:
    op.drop_index(op.f("ix_scenarios_sweep_id"), table_name="scenarios")
    with op.batch_alter_table("scenarios") as batch:
        batch.drop_column("sweep_id")
