"""initial schema

Revision ID: 0001
Revises:
Create Date: 2026-12-13 23:48:30.736363
"""

import sqlalchemy as sa
from alembic import op

import service.store.tables

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:

    op.create_table(
        "ephemerides",
        sa.Column("key", sa.String(length=64), nullable=False),
        sa.Column("samples", sa.Integer(), nullable=False),
        sa.Column("impact_index", sa.Integer(), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.Column("size_bytes", sa.Integer(), nullable=False),
        sa.Column("created_at", service.store.tables.UTCDateTime(timezone=True), nullable=False),
        sa.Column("last_used_at", service.store.tables.UTCDateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("key"),
    )
    with op.batch_alter_table("ephemerides", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_ephemerides_last_used_at"), ["last_used_at"], unique=False
        )

    op.create_table(
        "scenarios",
        sa.Column("id", sa.String(length=36), nullable=False),
        sa.Column("name", sa.String(length=200), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("stage", sa.String(length=32), nullable=False),
        sa.Column("progress", sa.Float(), nullable=False),
        sa.Column("error", sa.Text(), nullable=True),
        sa.Column("spec", sa.JSON(), nullable=False),
        sa.Column("satellite_keys", sa.JSON(), nullable=False),
        sa.Column("software_version", sa.String(length=32), nullable=False),
        sa.Column("data_manifest", sa.JSON(), nullable=False),
        sa.Column("created_at", service.store.tables.UTCDateTime(timezone=True), nullable=False),
        sa.Column("started_at", service.store.tables.UTCDateTime(timezone=True), nullable=True),
        sa.Column("finished_at", service.store.tables.UTCDateTime(timezone=True), nullable=True),
        sa.PrimaryKeyConstraint("id"),
    )
    with op.batch_alter_table("scenarios", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_scenarios_created_at"), ["created_at"], unique=False)
        batch_op.create_index(batch_op.f("ix_scenarios_status"), ["status"], unique=False)

    op.create_table(
        "results",
        sa.Column("scenario_id", sa.String(length=36), nullable=False),
        sa.Column("summary", sa.JSON(), nullable=False),
        sa.Column("windows", sa.JSON(), nullable=False),
        sa.Column("fields", sa.JSON(), nullable=False),
        sa.Column("created_at", service.store.tables.UTCDateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(["scenario_id"], ["scenarios.id"], ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("scenario_id"),
    )
    op.create_table(
        "series_chunks",
        sa.Column("scenario_id", sa.String(length=36), nullable=False),
        sa.Column("field", sa.String(length=64), nullable=False),
        sa.Column("chunk", sa.Integer(), nullable=False),
        sa.Column("start", sa.Integer(), nullable=False),
        sa.Column("count", sa.Integer(), nullable=False),
        sa.Column("dtype", sa.String(length=8), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.ForeignKeyConstraint(["scenario_id"], ["scenarios.id"], ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("scenario_id", "field", "chunk"),
    )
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
        sa.Column(
            "lease_expires_at", service.store.tables.UTCDateTime(timezone=True), nullable=True
        ),
        sa.Column("error", sa.Text(), nullable=True),
        sa.Column("created_at", service.store.tables.UTCDateTime(timezone=True), nullable=False),
        sa.Column("started_at", service.store.tables.UTCDateTime(timezone=True), nullable=True),
        sa.Column("finished_at", service.store.tables.UTCDateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(["scenario_id"], ["scenarios.id"], ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id"),
    )
    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.create_index("ix_tasks_scenario", ["scenario_id"], unique=False)
        batch_op.create_index("ix_tasks_status_id", ["status", "id"], unique=False)


def downgrade() -> None:

    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.drop_index("ix_tasks_status_id")
        batch_op.drop_index("ix_tasks_scenario")

    op.drop_table("tasks")
    op.drop_table("series_chunks")
    op.drop_table("results")
    with op.batch_alter_table("scenarios", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_scenarios_status"))
        batch_op.drop_index(batch_op.f("ix_scenarios_created_at"))

    op.drop_table("scenarios")
    with op.batch_alter_table("ephemerides", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_ephemerides_last_used_at"))

    op.drop_table("ephemerides")
