"""Plots render in a process of their own.

matplotlib holds the GIL for the whole of a render (most of a second for a month of
samples), which would stall every other request of the API process; a one-process pool,
started at the first plot, takes that work instead. Results never change, so the route's
cache answers repeats without it.
"""

from __future__ import annotations

import threading
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any

__all__ = ["Renderer"]


def _render(function: str, *args: Any, **kwargs: Any) -> bytes:
    from service import plots  # matplotlib loads in the render process only

    return getattr(plots, function)(*args, **kwargs)


class Renderer:
    def __init__(self) -> None:
        self._pool: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()

    def __call__(self, function: str, *args: Any, **kwargs: Any) -> bytes:
        """``service.plots.<function>(*args, **kwargs)`` in the render process."""
        with self._lock:
            if self._pool is None:
                self._pool = ProcessPoolExecutor(max_workers=1, mp_context=get_context("spawn"))
            pool = self._pool
        return pool.submit(_render, function, *args, **kwargs).result()

    def close(self) -> None:
        with self._lock:
            if self._pool is not None:
                self._pool.shutdown(cancel_futures=True)
                self._pool = None
