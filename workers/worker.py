"""The worker loop: claim a task, run it with a heartbeat, record the outcome, repeat.

A heartbeat thread renews the lease and publishes progress every ``worker_heartbeat_s``; when
the store says the lease is lost (the scenario was cancelled, or another worker took over) the
next progress report raises and the task stops between chunks. SIGTERM/SIGINT finish the
current chunk, give the task back untouched and exit. A task running past ``task_timeout_s``
fails (checked between chunks). Database errors (restart, dropped connection) are retried with
exponential backoff; the lease protects the task meanwhile.
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import threading
import time
import uuid

from sqlalchemy.exc import OperationalError

from service.settings import Settings
from service.store import Claim, LeaseLost, Store
from workers.astro.propagation import PropagationCancelled
from workers.tasks import run_task

__all__ = ["Worker"]

log = logging.getLogger("lunarbeam.worker")


class _Shutdown(Exception):
    pass


class TaskTimeout(Exception):
    """A task ran longer than ``task_timeout_s``."""


class Worker:
    def __init__(self, settings: Settings) -> None:
        self.settings = settings
        self.store = Store(settings)
        self.worker_id = f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:6]}"
        self.stopping = threading.Event()

    def install_signal_handlers(self) -> None:
        for sig in (signal.SIGTERM, signal.SIGINT):
            signal.signal(sig, lambda *_: self.stopping.set())

    def run(self, max_tasks: int | None = None) -> int:
        """Loop until stopped (or ``max_tasks`` done); returns the number of tasks run."""
        done = 0
        backoff = 0.5
        while not self.stopping.is_set() and (max_tasks is None or done < max_tasks):
            try:
                claim = self.store.queue.claim(self.worker_id)
                backoff = 0.5
            except OperationalError as exc:
                log.warning("database unavailable, retrying in %.1f s: %s", backoff, exc)
                self.stopping.wait(backoff)
                backoff = min(backoff * 2, 15.0)
                continue
            if claim is None:
                self.stopping.wait(self.settings.worker_poll_s)
                continue
            self._execute(claim)
            done += 1
        self.store.close()
        return done

    def _execute(self, claim: Claim) -> None:
        state = {"progress": 0.0, "lost": False}
        beat_stop = threading.Event()

        def beat() -> None:
            while not beat_stop.wait(self.settings.worker_heartbeat_s):
                try:
                    self.store.queue.heartbeat(claim, self.worker_id, state["progress"])
                except LeaseLost:
                    state["lost"] = True
                    return
                except OperationalError as exc:
                    log.warning("heartbeat failed: %s", exc)

        def progress(fraction: float) -> None:
            state["progress"] = fraction
            if state["lost"]:
                raise PropagationCancelled("lease lost or scenario cancelled")
            if self.stopping.is_set():
                raise _Shutdown
            if time.monotonic() - started > self.settings.task_timeout_s:
                raise TaskTimeout(f"timed out after {self.settings.task_timeout_s:g} s")

        started = time.monotonic()
        thread = threading.Thread(target=beat, daemon=True)
        thread.start()
        try:
            run_task(self.store, claim, self.worker_id, progress, self.settings.worker_threads)
            log.info(
                "task done",
                extra={
                    "scenario_id": claim.scenario_id,
                    "task": claim.task_id,
                    "seconds": round(time.monotonic() - started, 3),
                },
            )
        except (PropagationCancelled, LeaseLost):
            log.info(
                "task abandoned", extra={"scenario_id": claim.scenario_id, "task": claim.task_id}
            )
        except _Shutdown:
            self.store.queue.release(claim, self.worker_id)
        except OperationalError as exc:
            log.warning("database error during task %s: %s", claim.task_id, exc)
            self._retry_fail(claim, f"database error: {exc}", retry=True)
        except (ValueError, ArithmeticError, TaskTimeout) as exc:
            self._retry_fail(claim, str(exc), retry=False)
        except Exception as exc:
            log.exception("task %s failed", claim.task_id)
            self._retry_fail(claim, f"{type(exc).__name__}: {exc}", retry=True)
        finally:
            beat_stop.set()
            thread.join(timeout=5)

    def _retry_fail(self, claim: Claim, message: str, retry: bool) -> None:
        backoff = 0.5
        while True:
            try:
                self.store.queue.fail(claim, self.worker_id, message, retry)
                return
            except OperationalError:
                if self.stopping.wait(backoff):
                    return  # the lease will expire and the task be re-claimed
                backoff = min(backoff * 2, 15.0)
