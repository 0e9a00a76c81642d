"""uploaded gravity fields

Revision ID: 0013
Revises: 0012
Create Date: 2026-12-17 14:00:00
"""

import sqlalchemy as sa
from alembic import op

from service.store.tables import UTCDateTime

revision = "0013"
down_revision = "0012"
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "gravity_fields",
        sa.Column("id", sa.String(length=36), primary_key=True),
        sa.Column("owner", sa.String(length=32), nullable=True),
        sa.Column("owner_key", sa.String(length=32), nullable=False),
        sa.Column("name", sa.String(length=64), nullable=False),
        sa.Column("format", sa.String(length=8), nullable=False),
        sa.Column("file_sha256", sa.String(length=64), nullable=False),
        sa.Column("sha256", sa.String(length=64), nullable=False),
        sa.Column("degree", sa.Integer(), nullable=False),
        sa.Column("gm_km3_s2", sa.Float(), nullable=False),
        sa.Column("ref_radius_km", sa.Float(), nullable=False),
        sa.Column("normalised_in_file", sa.Boolean(), nullable=False),
        sa.Column("frame", sa.String(length=16), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.Column("created_at", UTCDateTime(timezone=True), nullable=False),
        sa.UniqueConstraint("owner_key", "name", name="uq_gravity_fields_owner_name"),
    )
    op.create_index("ix_gravity_fields_sha256", "gravity_fields", ["sha256"])


def downgrade() -> None:
    op.drop_table("gravity_fields")
