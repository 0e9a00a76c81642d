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

from workers.astro.time import tdb_s_from_utc_array

__all__ = ["OemError", "OemSegment", "objects", "parse_oem", "states_on_grid"]

_J2000_TDB = datetime(2000, 1, 1, 12, 0, 0)
_SECOND = timedelta(seconds=1)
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


def _epoch(text: str, system: str, where: str) -> datetime:
    """An OEM epoch (calendar or day-of-year form) as a naive datetime in ``system``."""
    text = text.strip().rstrip("Z")
    try:
        if text[8:9] == "T":  # day-of-year form YYYY-DDDThh:mm:ss
            doy, clock = text[5:8], text[9:]
            value = datetime.fromisoformat(f"{text[:4]}-01-01T{clock}") + timedelta(
                days=int(doy) - 1
            )
        else:
            value = datetime.fromisoformat(text)
    except ValueError:
        raise OemError(f"{where}: {text!r} is not an epoch (YYYY-MM-DDThh:mm:ss.s)") from None
    if value.tzinfo is not None:
        raise OemError(
            f"{where}: epoch {text!r} carries a zone offset; OEM epochs are in TIME_SYSTEM "
            f"({system}) without one"
        )
    return value


def _tdb_seconds(epochs: list[datetime], system: str) -> np.ndarray:
    """TDB seconds past J2000 of naive epochs in ``system`` (TDB or UTC)."""
    if system == "TDB":
        return np.fromiter(((e - _J2000_TDB) / _SECOND for e in epochs), float, len(epochs))
    return tdb_s_from_utc_array([e.replace(tzinfo=UTC) for e in epochs])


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
        epochs, states, numbers = [], [], []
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
                numbers.append(k + 1)
            k += 1
        if len(epochs) < 2:
            raise OemError(f"{label} segment at line {start_line}: fewer than two states")
        values = np.array(states)
        finite = np.isfinite(values).all(axis=1)
        if not finite.all():
            raise OemError(f"{label} line {numbers[int(np.argmin(finite))]}: NaN or infinite value")
        t = _tdb_seconds(epochs, system)
        if np.any(np.diff(t) <= 0):
            raise OemError(f"{label} segment at line {start_line}: epochs must increase")
        where = f"{label} segment at line {start_line}"
        start, stop = _tdb_seconds(
            [
                _epoch(meta.get("USEABLE_START_TIME", meta["START_TIME"]), system, where),
                _epoch(meta.get("USEABLE_STOP_TIME", meta["STOP_TIME"]), system, where),
            ],
            system,
        )
        segments.append(
            OemSegment(
                meta["OBJECT_ID"],
                frame,
                method,
                degree,
                t,
                values,
                max(start, t[0]),
                min(stop, t[-1]),
                start_line,
                meta,
            )
        )
    if not segments:
        raise OemError(f"{label}: no META_START … META_STOP segment")
    return segments


def _node_weights(nodes: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lagrange basis ℓⱼ(t) = Πᵢ≠ⱼ (t − tᵢ)/(tⱼ − tᵢ) at each instant, and Σᵢ≠ⱼ 1/(tⱼ − tᵢ)
    (Hermite's ℓⱼ′(tⱼ)), for (M, n) nodes and (M,) instants: two (M, n) arrays."""
    diff = nodes[:, :, None] - nodes[:, None, :]  # [m, j, i] = t_j − t_i
    same = np.eye(nodes.shape[1], dtype=bool)[None]
    safe = np.where(same, 1.0, diff)
    ratio = np.where(same, 1.0, (t[:, None, None] - nodes[:, None, :]) / safe)
    return np.prod(ratio, axis=2), np.sum(np.where(same, 0.0, 1.0 / safe), axis=2)


def _hermite(nodes: np.ndarray, r: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Hermite interpolation of positions with their derivatives (degree 2n − 1):
    Σⱼ [(1 − 2(t − tⱼ)ℓⱼ′(tⱼ)) rⱼ + (t − tⱼ) vⱼ] ℓⱼ(t)², for (M, n) nodes, (M, n, 3) r and v."""
    ell, dell = _node_weights(nodes, t)
    dt = (t[:, None] - nodes)[..., None]
    terms = ((1.0 - 2.0 * dt * dell[..., None]) * r + dt * v) * (ell**2)[..., None]
    return terms.sum(axis=1)


def _interpolate(seg: OemSegment, t: np.ndarray) -> np.ndarray:
    """(M, 6) states of ``seg`` at the (M,) instants ``t``: each from its ``count`` nearest
    records (a record's own epoch gives the record itself)."""
    count = seg.degree + 1 if seg.interpolation == "LAGRANGE" else max(2, (seg.degree + 1) // 2)
    count = min(count, seg.t_tdb_s.size)
    k = np.searchsorted(seg.t_tdb_s, t)
    lo = np.clip(k - count // 2, 0, seg.t_tdb_s.size - count)
    window = lo[:, None] + np.arange(count)[None, :]
    nodes, block = seg.t_tdb_s[window], seg.states[window]
    if seg.interpolation == "LAGRANGE":
        ell, _ = _node_weights(nodes, t)
        out = np.einsum("mj,mjk->mk", ell, block)
    else:
        r, v = block[..., :3], block[..., 3:]
        h = 1e-3 * np.min(np.diff(nodes, axis=1), axis=1)
        velocity = (_hermite(nodes, r, v, t + h) - _hermite(nodes, r, v, t - h)) / (2 * h)[:, None]
        out = np.concatenate([_hermite(nodes, r, v, t), velocity], axis=1)
    exact = nodes == t[:, None]
    hit = exact.any(axis=1)
    out[hit] = block[hit, np.argmax(exact[hit], axis=1)]
    return out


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
    owner = np.full(t_tdb_s.size, -1)  # the first segment that covers each instant
    for j, seg in reversed(list(enumerate(mine))):
        owner[(seg.start_tdb_s - 1e-6 <= t_tdb_s) & (t_tdb_s <= seg.stop_tdb_s + 1e-6)] = j
    if (owner < 0).any():
        t = t_tdb_s[np.argmax(owner < 0)]
        raise OemError(
            f"{label} OBJECT_ID {object_id}: no segment covers the grid instant "
            f"TDB {t:.3f} s past J2000 (the grid must lie inside the file)"
        )
    out = np.empty((t_tdb_s.size, 6))
    for start in range(0, t_tdb_s.size, PROGRESS_EVERY):
        if progress is not None:
            progress(start / t_tdb_s.size)
        part = slice(start, start + PROGRESS_EVERY)
        for j in np.unique(owner[part]):
            rows = np.flatnonzero(owner[part] == j) + start
            out[rows] = _interpolate(mine[j], t_tdb_s[rows])
    frames = {s.frame for s in mine}
    for name in frames - {"MOON_ICRF"}:
        frame = Frame(name)
        rows = np.array([mine[j].frame == frame for j in owner])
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


_OBJECT_ID = re.compile(r"^[ \t]*OBJECT_ID[ \t]*=[ \t]*(.*?)[ \t]*$", re.MULTILINE)


def object_count(texts: list[str]) -> int:
    """How many distinct OBJECT_IDs the files name, read off their metadata lines without
    parsing a record (so an over-large upload is refused before its states are read)."""
    return len({found for text in texts for found in _OBJECT_ID.findall(text)})


@lru_cache(maxsize=4)
def _objects(texts: tuple[str, ...]) -> list[tuple[str, list[OemSegment]]]:
    found: dict[str, list[OemSegment]] = {}
    for k, text in enumerate(texts):
        for seg in parse_oem(text, f"satellites.oem[{k}]"):
            found.setdefault(seg.object_id, []).append(seg)
    return list(found.items())
