"""/readyz says whether this machine's kernel cache holds the compiled kernels."""

from __future__ import annotations

from workers.kernel_cache import compiled_marker, kernels_compiled


def test_readyz_says_whether_the_kernels_are_compiled(client, monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert not kernels_compiled()
    assert client.get("/readyz").json() == {"status": "ready", "kernels": "compiling"}
    compiled_marker().write_text("{}")
    assert client.get("/readyz").json() == {"status": "ready", "kernels": "compiled"}
