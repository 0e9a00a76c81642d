"""Plots and 3-D scenes render in a process of their own.

matplotlib holds the GIL for the whole of a render (most of a second for a month of
samples), which would stall every other request of the API process, and a CZML scene needs
the Moon's orientation (DE440 and compiled kernels, which the API process never loads); a
one-process pool, started at the first render, takes that work instead. Results never
change, so the plot route's cache answers repeats without it.
"""

from __future__ import annotations

import threading
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any

__all__ = ["Renderer"]


_MODULES = {"plots": "service.plots", "czml": "service.exports.czml"}


def _render(function: str, *args: Any, **kwargs: Any) -> Any:
    import importlib

    module, _, name = function.rpartition(".")  # matplotlib, DE440 load here only
    return getattr(importlib.import_module(_MODULES[module]), name)(*args, **kwargs)


class Renderer:
    def __init__(self) -> None:
        self._pool: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()

    def __call__(self, function: str, *args: Any, **kwargs: Any) -> Any:
        """``plots.<name>`` (``service.plots``) or ``czml.<name>`` (``service.exports.czml``)
        called with ``*args, **kwargs`` in the render process."""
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
