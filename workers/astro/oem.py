"""Reading CCSDS OEM 2.0 KVN ephemerides and interpolating them onto a sample grid.

Supported: ``CENTER_NAME = MOON``; ``REF_FRAME`` ICRF (Moon-centred ICRF axes = MOON_ICRF),
MOON_PA or MOON_ME (rotated to MOON_ICRF: r = R r_b, v = R v_b + Ṙ r_b, Ṙ by a ±1 s central
difference of R); ``TIME_SYSTEM`` UTC or TDB; ``INTERPOLATION`` LAGRANGE (degree d: the d + 1
nearest records, positions and velocities separately) or HERMITE (degree d: the (d + 1)/2
nearest records with their velocities), of degree 1 to 15 (CCSDS practice; beyond, the
polynomial rings). Epochs carry no zone: the time scale is TIME_SYSTEM's (a trailing Z is
read as that scale's designator, an offset such as +05:00 is refused). A file holds at most
``MAX_RECORDS`` state lines. Every refusal names the line or the keyword.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from functools import lru_cache

import numpy as np

from workers.astro.time import tdb_s_from_utc

__all__ = ["OemError", "OemSegment", "objects", "parse_oem", "states_on_grid"]

_J2000_TDB = datetime(2000, 1, 1, 12, 0, 0)
MAX_DEGREE = 15
MAX_RECORDS = 400_000
PROGRESS_EVERY = 2048
# Frame names of workers.astro.frames.Frame (kept as strings: parsing needs no compiled code).
_FRAMES = {"ICRF": "MOON_ICRF", "MOON_PA": "MOON_PA", "MOON_ME": "MOON_ME"}
_REQUIRED = (
    "OBJECT_NAME",
    "OBJECT_ID",
    "CENTER_NAME",
    "REF_FRAME",
    "TIME_SYSTEM",
    "START_TIME",
    "STOP_TIME",
)


class OemError(ValueError):
    """A refused OEM, with the line or keyword in its message."""


@dataclass
class OemSegment:
    object_id: str
    frame: str
    interpolation: str
    degree: int
    t_tdb_s: np.ndarray  # (n,)
    states: np.ndarray  # (n, 6) km, km/s in ``frame``
    start_tdb_s: float
    stop_tdb_s: float
    first_line: int = 0
    meta: dict[str, str] = field(default_factory=dict)


def _epoch(text: str, system: str, where: str) -> float:
    text = text.strip().rstrip("Z")
    try:
        if re.fullmatch(r"\d{4}-\d{3}T.*", text):  # day-of-year form
            year, rest = text.split("-", 1)
            doy, clock = rest.split("T", 1)
            value = datetime.fromisoformat(f"{year}-01-01T{clock}") + timedelta(days=int(doy) - 1)
        else:
            value = datetime.fromisoformat(text)
    except ValueError:
        raise OemError(f"{where}: {text!r} is not an epoch (YYYY-MM-DDThh:mm:ss.s)") from None
    if value.tzinfo is not None:
        raise OemError(
            f"{where}: epoch {text!r} carries a zone offset; OEM epochs are in TIME_SYSTEM "
            f"({system}) without one"
        )
    if system == "TDB":
        return (value - _J2000_TDB) / timedelta(seconds=1)
    return tdb_s_from_utc(value.replace(tzinfo=UTC))


def parse_oem(text: str, label: str = "OEM") -> list[OemSegment]:
    """The segments of one OEM KVN text (``label`` prefixes every error message)."""
    lines = text.splitlines()
    if not lines or not lines[0].strip().startswith("CCSDS_OEM_VERS"):
        raise OemError(f"{label} line 1: expected CCSDS_OEM_VERS = 2.0")
    segments: list[OemSegment] = []
    records = 0
    k = 1
    while k < len(lines):
        line = lines[k].strip()
        if line != "META_START":
            k += 1
            continue
        start_line = k + 1
        meta: dict[str, str] = {}
        k += 1
        while k < len(lines) and lines[k].strip() != "META_STOP":
            raw = lines[k].strip()
            if raw and not raw.startswith("COMMENT"):
                if "=" not in raw:
                    raise OemError(f"{label} line {k + 1}: expected KEY = VALUE, got {raw!r}")
                key, value = (x.strip() for x in raw.split("=", 1))
                meta[key] = value
            k += 1
        if k >= len(lines):
            raise OemError(f"{label} line {start_line}: META_START without META_STOP")
        for key in _REQUIRED:
            if key not in meta:
                raise OemError(f"{label} segment at line {start_line}: {key} is missing")
        if meta["CENTER_NAME"].upper() != "MOON":
            raise OemError(
                f"{label} segment at line {start_line}: CENTER_NAME "
                f"{meta['CENTER_NAME']!r} is not supported (only MOON)"
            )
        frame = _FRAMES.get(meta["REF_FRAME"].upper())
        if frame is None:
            raise OemError(
                f"{label} segment at line {start_line}: REF_FRAME "
                f"{meta['REF_FRAME']!r} is not supported (ICRF, MOON_PA, MOON_ME)"
            )
        system = meta["TIME_SYSTEM"].upper()
        if system not in ("UTC", "TDB"):
            raise OemError(
                f"{label} segment at line {start_line}: TIME_SYSTEM {system!r} is "
                "not supported (UTC, TDB)"
            )
        method = meta.get("INTERPOLATION", "LAGRANGE").upper()
        if method not in ("LAGRANGE", "HERMITE"):
            raise OemError(
                f"{label} segment at line {start_line}: INTERPOLATION {method!r} "
                "is not supported (LAGRANGE, HERMITE)"
            )
        try:
            degree = int(meta.get("INTERPOLATION_DEGREE", "7"))
        except ValueError:
            raise OemError(
                f"{label} segment at line {start_line}: INTERPOLATION_DEGREE must be an integer"
            ) from None
        if not 1 <= degree <= MAX_DEGREE:
            raise OemError(
                f"{label} segment at line {start_line}: INTERPOLATION_DEGREE must be within "
                f"[1, {MAX_DEGREE}], got {degree}"
            )
        k += 1
        epochs, states = [], []
        while k < len(lines) and lines[k].strip() not in ("META_START", "COVARIANCE_START"):
            raw = lines[k].strip()
            if raw and not raw.startswith("COMMENT"):
                parts = raw.split()
                if len(parts) not in (7, 10):
                    raise OemError(
                        f"{label} line {k + 1}: a state line has an epoch and 6 (or "
                        f"9) numbers, got {len(parts)} fields"
                    )
                records += 1
                if records > MAX_RECORDS:
                    raise OemError(
                        f"{label} line {k + 1}: more than {MAX_RECORDS} state lines in one file"
                    )
                epochs.append(_epoch(parts[0], system, f"{label} line {k + 1}"))
                try:
                    states.append([float(x) for x in parts[1:7]])
                except ValueError:
                    raise OemError(f"{label} line {k + 1}: not a number in {raw!r}") from None
                if not np.all(np.isfinite(states[-1])):
                    raise OemError(f"{label} line {k + 1}: NaN or infinite value")
            k += 1
        if len(epochs) < 2:
            raise OemError(f"{label} segment at line {start_line}: fewer than two states")
        t = np.array(epochs)
        if np.any(np.diff(t) <= 0):
            raise OemError(f"{label} segment at line {start_line}: epochs must increase")
        start = _epoch(
            meta.get("USEABLE_START_TIME", meta["START_TIME"]),
            system,
            f"{label} segment at line {start_line}",
        )
        stop = _epoch(
            meta.get("USEABLE_STOP_TIME", meta["STOP_TIME"]),
            system,
            f"{label} segment at line {start_line}",
        )
        segments.append(
            OemSegment(
                meta["OBJECT_ID"],
                frame,
                method,
                degree,
                t,
                np.array(states),
                max(start, t[0]),
                min(stop, t[-1]),
                start_line,
                meta,
            )
        )
    if not segments:
        raise OemError(f"{label}: no META_START … META_STOP segment")
    return segments


def _lagrange(t_nodes: np.ndarray, y: np.ndarray, t: float) -> np.ndarray:
    weights = np.ones(t_nodes.size)
    for j in range(t_nodes.size):
        others = np.delete(t_nodes, j)
        weights[j] = np.prod((t - others) / (t_nodes[j] - others))
    return weights @ y


def _hermite(t_nodes: np.ndarray, r: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    """Hermite interpolation of positions with their derivatives (degree 2n − 1)."""
    n = t_nodes.size
    out = np.zeros(3)
    for j in range(n):
        others = np.delete(t_nodes, j)
        ell = np.prod((t - others) / (t_nodes[j] - others))
        dell = np.sum(1.0 / (t_nodes[j] - others))
        out += ((1.0 - 2.0 * (t - t_nodes[j]) * dell) * r[j] + (t - t_nodes[j]) * v[j]) * ell**2
    return out


def _interpolate(seg: OemSegment, t: float) -> np.ndarray:
    count = seg.degree + 1 if seg.interpolation == "LAGRANGE" else max(2, (seg.degree + 1) // 2)
    count = min(count, seg.t_tdb_s.size)
    k = int(np.searchsorted(seg.t_tdb_s, t))
    lo = min(max(0, k - count // 2), seg.t_tdb_s.size - count)
    nodes = seg.t_tdb_s[lo : lo + count]
    exact = np.flatnonzero(nodes == t)
    if exact.size:
        return seg.states[lo + exact[0]]
    block = seg.states[lo : lo + count]
    if seg.interpolation == "LAGRANGE":
        return _lagrange(nodes, block, t)
    r = _hermite(nodes, block[:, :3], block[:, 3:], t)
    h = 1e-3 * np.min(np.diff(nodes))
    v = (
        _hermite(nodes, block[:, :3], block[:, 3:], t + h)
        - _hermite(nodes, block[:, :3], block[:, 3:], t - h)
    ) / (2 * h)
    return np.concatenate([r, v])


def states_on_grid(
    segments: list[OemSegment],
    t_tdb_s: np.ndarray,
    object_id: str,
    label: str = "OEM",
    progress: Callable[[float], None] | None = None,
) -> np.ndarray:
    """(N, 6) MOON_ICRF states of one object at every grid instant (km, km/s).
    ``progress(fraction)`` is called every ``PROGRESS_EVERY`` instants; it may raise to stop
    (a cancellation or a timeout), as the propagator's does."""
    from workers.astro.frames import Frame, rotation_to_icrf

    mine = [s for s in segments if s.object_id == object_id]
    out = np.empty((t_tdb_s.size, 6))
    for n, t in enumerate(t_tdb_s):
        if progress is not None and n % PROGRESS_EVERY == 0:
            progress(n / t_tdb_s.size)
        seg = next((s for s in mine if s.start_tdb_s - 1e-6 <= t <= s.stop_tdb_s + 1e-6), None)
        if seg is None:
            raise OemError(
                f"{label} OBJECT_ID {object_id}: no segment covers the grid instant "
                f"TDB {t:.3f} s past J2000 (the grid must lie inside the file)"
            )
        out[n] = _interpolate(seg, float(t))
    frames = {s.frame for s in mine}
    for name in frames - {"MOON_ICRF"}:
        frame = Frame(name)
        rows = np.array(
            [
                next(s for s in mine if s.start_tdb_s - 1e-6 <= t <= s.stop_tdb_s + 1e-6).frame
                == frame
                for t in t_tdb_s
            ]
        )
        t = t_tdb_s[rows]
        rot = rotation_to_icrf(frame, t).matrix
        rate = (
            rotation_to_icrf(frame, t + 1.0).matrix - rotation_to_icrf(frame, t - 1.0).matrix
        ) / 2.0
        r_b, v_b = out[rows, :3], out[rows, 3:]
        out[rows, :3] = np.einsum("nij,nj->ni", rot, r_b)
        out[rows, 3:] = np.einsum("nij,nj->ni", rot, v_b) + np.einsum("nij,nj->ni", rate, r_b)
    return out


def objects(texts: list[str]) -> list[tuple[str, list[OemSegment]]]:
    """(OBJECT_ID, its segments) in order of first appearance over the files. The last few
    parses are remembered (validation, the satellite count and the cache keys of one request
    all ask for the same texts; the result is not to be modified)."""
    return _objects(tuple(texts))


@lru_cache(maxsize=4)
def _objects(texts: tuple[str, ...]) -> list[tuple[str, list[OemSegment]]]:
    found: dict[str, list[OemSegment]] = {}
    for k, text in enumerate(texts):
        for seg in parse_oem(text, f"satellites.oem[{k}]"):
            found.setdefault(seg.object_id, []).append(seg)
    return list(found.items())
