"""idempotency records for sweeps and designs: sweep_id, and scenario_id optional

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-16 16:50:00
"""

import sqlalchemy as sa
from alembic import op

revision = "0006"
down_revision = "0005"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("idempotency_keys", schema=None) as batch_op:
        batch_op.add_column(sa.Column("sweep_id", sa.String(length=36), nullable=True))
        batch_op.alter_column("scenario_id", existing_type=sa.String(length=36), nullable=True)
        batch_op.create_foreign_key(
            "fk_idempotency_keys_sweep_id", "sweeps", ["sweep_id"], ["id"], ondelete="CASCADE"
        )


def downgrade() -> None:
    op.execute("DELETE FROM idempotency_keys WHERE scenario_id IS NULL")
    with op.batch_alter_table("idempotency_keys", schema=None) as batch_op:
        batch_op.drop_constraint("fk_idempotency_keys_sweep_id", type_="foreignkey")
        batch_op.alter_column("scenario_id", existing_type=sa.String(length=36), nullable=False)
        batch_op.drop_column("sweep_id")
