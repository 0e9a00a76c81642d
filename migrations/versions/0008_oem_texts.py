"""uploaded OEM texts stored once by content hash

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-16 17:00:00
"""

import sqlalchemy as sa
from alembic import op

import service.store.tables

revision = "0008"
down_revision = "0007"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "oem_texts",
        sa.Column("sha256", sa.String(length=64), nullable=False),
        sa.Column("text", sa.Text(), nullable=False),
        sa.Column("created_at", service.store.tables.UTCDateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("sha256"),
    )


def downgrade() -> None:
    op.drop_table("oem_texts")
