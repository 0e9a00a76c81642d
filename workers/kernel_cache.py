"""Where numba keeps compiled kernels: a folder named after a hash of the kernels' sources.

numba invalidates a cached function only when its own file changes, not when a kernel it calls
does (``accelerations_kernel`` embeds the harmonics kernel): after an upgrade or an edit it
could run stale machine code. Keying the cache folder on every source file of ``workers``
makes any change start from a clean cache. The base folder is numba's ``NUMBA_CACHE_DIR``
when set, else ``~/.cache/lunarbeam/numba``. The folder is handed to numba through its own
``NUMBA_CACHE_DIR`` variable, so that merely importing ``workers`` (as the API does for the
cache keys) does not import numba.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__all__ = ["compiled_marker", "configure_kernel_cache", "kernels_compiled"]


def configure_kernel_cache() -> Path:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(here.rglob("*.py")):
        digest.update(path.relative_to(here).as_posix().encode())
        digest.update(path.read_bytes())
    base = os.environ.get("LUNARBEAM_NUMBA_CACHE_BASE") or os.environ.get("NUMBA_CACHE_DIR")
    base = base or str(Path.home() / ".cache" / "lunarbeam" / "numba")
    folder = Path(base) / digest.hexdigest()[:16]
    os.environ["LUNARBEAM_NUMBA_CACHE_BASE"] = base  # child processes derive the same folder
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    if "numba" in sys.modules:  # imported before us: set its configuration directly
        sys.modules["numba"].config.CACHE_DIR = str(folder)
    return folder


def compiled_marker() -> Path:
    """The file ``workers.warmup.compile_kernels`` writes into the current folder once every
    kernel is in it."""
    return Path(os.environ["NUMBA_CACHE_DIR"]) / "compiled.json"


def kernels_compiled() -> bool:
    """Whether the current kernel cache folder holds every kernel (no numba import)."""
    return compiled_marker().is_file()
