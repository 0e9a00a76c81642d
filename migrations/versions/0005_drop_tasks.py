"""drop the tasks table: scenarios run on Dask distributed

Live scenarios (queued or running) need nothing else: the dispatcher plans their work from the
scenario rows, so a database upgraded mid-run finishes its scenarios on the new engine.

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-16 15:40:00
"""

import sqlalchemy as sa
from alembic import op

import service.store.tables

revision = "0005"
down_revision = "0004"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.drop_index("ix_tasks_status_id")
        batch_op.drop_index("ix_tasks_scenario")
    op.drop_table("tasks")


def downgrade() -> None:
    utc = service.store.tables.UTCDateTime(timezone=True)
    op.create_table(
        "tasks",
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("scenario_id", sa.String(length=36), nullable=False),
        sa.Column("kind", sa.String(length=16), nullable=False),
        sa.Column("satellites", sa.JSON(), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("attempts", sa.Integer(), nullable=False),
        sa.Column("progress", sa.Float(), nullable=False),
        sa.Column("worker_id", sa.String(length=64), nullable=True),
        sa.Column("lease_expires_at", utc, nullable=True),
        sa.Column("error", sa.Text(), nullable=True),
        sa.Column("created_at", utc, nullable=False),
        sa.Column("started_at", utc, nullable=True),
        sa.Column("finished_at", utc, nullable=True),
        sa.ForeignKeyConstraint(["scenario_id"], ["scenarios.id"], ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id"),
    )
    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.create_index("ix_tasks_scenario", ["scenario_id"], unique=False)
        batch_op.create_index("ix_tasks_status_id", ["status", "id"], unique=False)
