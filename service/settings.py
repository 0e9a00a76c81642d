"""All configuration, from ``LUNARBEAM_*`` environment variables, in one typed class.

No other module reads ``os.environ``; the app gets :func:`get_settings` through ``Depends``
(tests swap it with ``app.dependency_overrides``) and workers take ``Settings`` as an argument.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Literal

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

__all__ = ["Settings", "get_settings"]


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="LUNARBEAM_", extra="ignore")

    database_url: str = Field(
        "sqlite:///./lunarbeam.db",
        description="sqlite:///FILE, postgresql://… or postgresql+psycopg://…",
    )
    embedded_workers: int = Field(1, ge=0, le=64, description="worker processes `serve` starts")
    worker_lease_s: float = Field(60.0, gt=1.0, description="a task's lease; renewed by heartbeats")
    worker_heartbeat_s: float = Field(10.0, gt=0.1)
    worker_poll_s: float = Field(0.5, gt=0.01, description="idle wait between claims")
    worker_threads: int = Field(2, ge=1, le=64, description="propagation threads per worker")
    task_max_attempts: int = Field(3, ge=1, le=100)
    batch_satellites: int = Field(10, ge=1, le=1000, description="satellites per propagation task")
    max_body_bytes: int = Field(4 * 1024 * 1024, ge=1024)
    max_satellite_samples: int = Field(
        40 * 39360 * 4, ge=1, description="work bound: satellites × samples per scenario"
    )
    max_gravity_degree: int = Field(200, ge=0, le=200)
    ephemeris_cache_bytes: int = Field(
        4 * 1024**3, ge=0, description="cap of stored ephemerides; LRU eviction"
    )
    series_chunk_samples: int = Field(4096, ge=64)
    auth: Literal["off", "required"] = Field(
        "off", description="required: every /v1/scenarios call needs Authorization: Bearer KEY"
    )
    max_active_scenarios_per_key: int = Field(20, ge=1, description="queued + running, per key")
    submissions_per_minute: int = Field(120, ge=1, description="per key; 429 beyond")
    task_timeout_s: float = Field(6 * 3600.0, gt=0.0, description="one task's longest run")
    log_level: str = "INFO"

    @field_validator("database_url")
    @classmethod
    def _normalise_url(cls, value: str) -> str:
        if value.startswith("postgresql://") or value.startswith("postgres://"):
            return "postgresql+psycopg://" + value.split("://", 1)[1]
        if value.startswith(("sqlite://", "postgresql+psycopg://")):
            return value
        raise ValueError(
            "database_url must start with sqlite:///, postgresql:// or postgresql+psycopg://"
        )

    @property
    def is_sqlite(self) -> bool:
        return self.database_url.startswith("sqlite")


@lru_cache
def get_settings() -> Settings:
    return Settings()
