"""``building_rows``: the cyclic garbage collector paused while many small containers are made.

A month's schedule and windows are some 25,000 dicts. Each few hundred new containers start a
collection of the youngest generation, and every so often of all of them, which walks every
object of the process (a worker holds several hundred thousand): half of the rows' time went
there (schedule 35 ms without, 40–95 ms with). The rows hold plain numbers and strings, so
they make no reference cycles and the collector has nothing to find in them; it runs again as
soon as the block ends.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["building_rows"]


@contextmanager
def building_rows() -> Iterator[None]:
    """Pause the cyclic collector for the block (and restore it only if this block paused it,
    so that nested or concurrent blocks leave it as they found it)."""
    paused = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if paused:
            gc.enable()
