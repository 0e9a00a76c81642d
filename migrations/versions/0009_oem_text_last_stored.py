"""an OEM text's time is when a scenario last stored it (retention deletes unused texts)

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-16 18:20:00
"""

from alembic import op

revision = "0009"
down_revision = "0008"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("oem_texts") as batch:
        batch.alter_column("created_at", new_column_name="last_stored_at")


def downgrade() -> None:
    with op.batch_alter_table("oem_texts") as batch:
        batch.alter_column("last_stored_at", new_column_name="created_at")
