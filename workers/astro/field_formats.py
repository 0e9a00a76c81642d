"""Spherical-harmonic gravity fields in the three file formats of the field's tools: read,
checked, and written.

* ``shadr`` — PDS3 SHADR ASCII (``.tab``, the GRAIL products): a header record
  ``R [km], GM [km³/s²], σGM, degree, order, normalisation (1 = fully normalised), ref. lon,
  ref. lat``, then ``n, m, Cnm, Snm, σCnm, σSnm`` records, comma-separated.
* ``cof`` — GMAT (``.cof``, e.g. LP165P): fixed columns. ``C…`` lines are comments;
  ``POTFIELD`` carries the degree (columns 9–11) and order (12–14), then a flag, GM [m³/s²],
  R [m] and a last value; ``RECOEF`` lines n (9–11), m (12–14) and Cnm, Snm from column 18 on
  (the two may run together, ``-2.7e-09-7.5e-10``; Snm blank when m = 0); ``END``.
* ``grv`` — STK (``.grv``): ``keyword value`` lines (``Model``, ``Degree``, ``Order``, ``Gm``
  [m³/s²], ``RefDistance`` [m], ``Normalized`` Yes/No, ``CentralBody``), then
  ``BEGIN Coefficients`` … ``n m Cnm Snm`` … ``END Coefficients``.

Coefficients are returned fully normalised (unnormalised files are converted:
C̄nm = Cnm / N̄nm, N̄nm = √((2 − δ₀ₘ)(2n + 1)(n − m)! / (n + m)!)). GM and R in metres are
scaled to kilometres in decimal arithmetic, so a value written by ``write_field`` reads back
as the very same double (a field round-trips bit for bit through every format). Anything
malformed is a :class:`FieldFormatError` naming the line.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator
from decimal import Decimal, InvalidOperation

import numpy as np

from workers.astro.frame_names import Frame
from workers.astro.gravity_field import GravityField

__all__ = [
    "FORMATS",
    "FieldFormatError",
    "check_lunar",
    "format_of",
    "parse_field",
    "write_field",
]

FORMATS = ("shadr", "cof", "grv")
_SUFFIXES = {".tab": "shadr", ".sha": "shadr", ".cof": "cof", ".grv": "grv"}
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?")
MOON_GM_KM3_S2 = 4902.800  # GRAIL; LP fields 4902.801
MOON_RADIUS_RANGE_KM = (1700.0, 1800.0)


class FieldFormatError(ValueError):
    """A gravity-field file that cannot be read, at ``line`` (1-based; 0 = the whole file)."""

    def __init__(self, line: int, message: str) -> None:
        super().__init__(f"line {line}: {message}" if line else message)
        self.line = line


def format_of(filename: str) -> str:
    """The format a file name's suffix says (``.tab`` SHADR, ``.cof`` GMAT, ``.grv`` STK)."""
    for suffix, fmt in _SUFFIXES.items():
        if filename.lower().endswith(suffix):
            return fmt
    raise FieldFormatError(0, f"cannot tell the format of {filename!r}: name it .tab, .cof or .grv")


def _float(text: str, line: int, what: str) -> float:
    try:
        value = float(text.strip().replace("D", "E").replace("d", "e"))
    except ValueError:
        raise FieldFormatError(line, f"{what}: {text.strip()[:40]!r} is not a number") from None
    if not math.isfinite(value):
        raise FieldFormatError(line, f"{what} is not finite")
    return value


def _int(text: str, line: int, what: str) -> int:
    try:
        return int(text.strip())
    except ValueError:
        raise FieldFormatError(line, f"{what}: {text.strip()[:40]!r} is not an integer") from None


def _km(text: str, line: int, what: str, power: int = 1) -> float:
    """A value in mᵖ (p = 1 for a length, 3 for GM in m³/s²) as kmᵖ, scaled exactly in
    decimal by 10⁻³ᵖ."""
    _float(text, line, what)  # refuses what is not a finite number, with the line
    try:
        value = Decimal(text.strip().replace("D", "E").replace("d", "e"))
    except InvalidOperation:
        raise FieldFormatError(line, f"{what}: {text.strip()[:40]!r} is not a number") from None
    return float(value.scaleb(-3 * power))


def _metres(value_km: float, power: int = 1) -> str:
    """The exact decimal of a kmᵖ value in mᵖ (p = 3 for GM)."""
    return str(Decimal(repr(value_km)).scaleb(3 * power))


class _Coefficients:
    """Cnm, Snm as they are read, with the checks every format shares."""

    def __init__(self, degree: int, max_degree: int) -> None:
        self.degree = min(degree, max_degree)
        self.file_degree = degree
        self.c = np.zeros((self.degree + 1, self.degree + 1))
        self.s = np.zeros((self.degree + 1, self.degree + 1))
        self.c[0, 0] = 1.0
        self.highest = 0

    def add(self, line: int, n: int, m: int, c: float, s: float) -> None:
        if n < 0 or m < 0 or m > n:
            raise FieldFormatError(line, f"degree {n}, order {m}: the order must be in 0…degree")
        if n > self.file_degree:
            raise FieldFormatError(
                line, f"degree {n} beyond the {self.file_degree} the header declares"
            )
        if n == 0 and c != 1.0:
            raise FieldFormatError(line, f"C00 = {c!r}: a normalised field has C00 = 1")
        self.highest = max(self.highest, n)
        if n <= self.degree:
            self.c[n, m], self.s[n, m] = c, s if m else 0.0  # S(n, 0) multiplies sin 0

    def field(
        self, name: str, gm_km3_s2: float, radius_km: float, normalised: bool
    ) -> GravityField:
        c, s = (self.c, self.s) if normalised else _normalised(self.c, self.s)
        return GravityField(name, gm_km3_s2, radius_km, c, s, self.degree, True, Frame.MOON_PA)


def _normalised(c: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unnormalised Cnm, Snm → fully normalised: divided by N̄nm (module docstring)."""
    n, m = np.indices(c.shape)
    valid = m <= n
    log_norm = 0.5 * (
        np.log(np.where(m == 0, 1.0, 2.0))
        + np.log(2 * n + 1.0)
        + np.vectorize(math.lgamma)(np.maximum(n - m, 0) + 1.0)
        - np.vectorize(math.lgamma)(n + m + 1.0)
    )
    factor = np.where(valid, np.exp(-log_norm), 0.0)
    return c * factor, s * factor


def check_lunar(field: GravityField) -> None:
    """Refuse a field that is not the Moon's: GM within 0.1 % of 4902.8 km³/s², reference
    radius within 1700–1800 km (an Earth or Mars file uploaded by mistake stops here)."""
    if abs(field.gm_km3_s2 / MOON_GM_KM3_S2 - 1.0) > 1e-3:
        raise FieldFormatError(
            0, f"GM {field.gm_km3_s2:.6g} km³/s² is not the Moon's (4902.8 km³/s² ± 0.1 %)"
        )
    low, high = MOON_RADIUS_RANGE_KM
    if not low <= field.ref_radius_km <= high:
        raise FieldFormatError(
            0, f"reference radius {field.ref_radius_km:.6g} km is outside {low:g}–{high:g} km"
        )


def parse_field(lines: Iterable[str], fmt: str, name: str, max_degree: int = 200) -> GravityField:
    """The field in ``lines`` (a file's text split into lines, or an open file) in format
    ``fmt``, to at most ``max_degree``; the records beyond it are checked but not kept only as
    far as reading needs (a SHADR file stops being read there)."""
    numbered = enumerate(lines, start=1)
    if fmt == "shadr":
        return _parse_shadr(numbered, name, max_degree)
    if fmt == "cof":
        return _parse_cof(numbered, name, max_degree)
    if fmt == "grv":
        return _parse_grv(numbered, name, max_degree)
    raise FieldFormatError(0, f"unknown format {fmt!r}; known: {', '.join(FORMATS)}")


def _parse_shadr(numbered: Iterator[tuple[int, str]], name: str, max_degree: int) -> GravityField:
    try:
        _, header = next(numbered)
    except StopIteration:
        raise FieldFormatError(1, "the file is empty") from None
    parts = header.split(",")
    if len(parts) < 6:
        raise FieldFormatError(1, "the header needs R, GM, σGM, degree, order, normalisation")
    radius, gm = _float(parts[0], 1, "reference radius"), _float(parts[1], 1, "GM")
    degree, flag = _int(parts[3], 1, "degree"), _int(parts[5], 1, "normalisation")
    if flag not in (0, 1):
        raise FieldFormatError(1, f"normalisation flag {flag}: 1 (normalised) or 0 (not)")
    table = _Coefficients(degree, max_degree)
    wanted = (table.degree + 1) * (table.degree + 2) // 2 - 1  # n = 1…degree, m = 0…n
    seen = 0
    for number, text in numbered:
        if not text.strip():
            continue
        cells = text.split(",")
        if len(cells) < 4:
            raise FieldFormatError(number, "a record needs n, m, C, S")
        n, m = _int(cells[0], number, "degree"), _int(cells[1], number, "order")
        table.add(number, n, m, _float(cells[2], number, "C"), _float(cells[3], number, "S"))
        seen += 1
        if seen >= wanted and n >= table.degree and m >= n:
            break  # the rest of a larger file is not needed
    return table.field(name, gm, radius, flag == 1)


def _parse_cof(numbered: Iterator[tuple[int, str]], name: str, max_degree: int) -> GravityField:
    table: _Coefficients | None = None
    gm = radius = 0.0
    for number, raw in numbered:
        text = raw.rstrip("\r\n")
        if not text.strip() or text.startswith("C"):
            continue
        if text.startswith("END"):
            break
        if text.startswith("POTFIELD"):
            degree = _int(text[8:11], number, "degree")
            rest = text[14:].split()
            if len(rest) < 3:
                raise FieldFormatError(number, "POTFIELD needs a flag, GM [m³/s²] and R [m]")
            gm = _km(rest[1], number, "GM", power=3)
            radius = _km(rest[2], number, "reference radius")
            table = _Coefficients(degree, max_degree)
        elif text.startswith("RECOEF"):
            if table is None:
                raise FieldFormatError(number, "RECOEF before the POTFIELD line")
            n, m = _int(text[8:11], number, "degree"), _int(text[11:14], number, "order")
            values = _NUMBER.findall(text[14:])
            if not 1 <= len(values) <= 2 or (m > 0 and len(values) != 2):
                raise FieldFormatError(number, "RECOEF needs C (and S when the order is not 0)")
            c = _float(values[0], number, "C")
            s = _float(values[1], number, "S") if len(values) == 2 else 0.0
            table.add(number, n, m, c, s)
        else:
            raise FieldFormatError(number, f"unknown record {text.split()[0][:20]!r}")
    if table is None:
        raise FieldFormatError(0, "no POTFIELD line: not a GMAT .cof file")
    return table.field(name, gm, radius, True)


def _parse_grv(numbered: Iterator[tuple[int, str]], name: str, max_degree: int) -> GravityField:
    keys: dict[str, tuple[int, str]] = {}
    table: _Coefficients | None = None
    for number, raw in numbered:
        words = raw.split()
        if not words or words[0].startswith("#") or words[0].lower().startswith("stk.v."):
            continue
        key = words[0].lower()
        if key == "begin" and len(words) > 1 and words[1].lower() == "coefficients":
            table = _grv_table(keys, max_degree, number)
        elif key in ("begin", "end") and table is None:
            continue
        elif key == "end":
            if len(words) > 1 and words[1].lower() == "coefficients":
                break
        elif table is not None:
            if len(words) < 4:
                raise FieldFormatError(number, "a coefficient line needs n, m, C, S")
            n, m = _int(words[0], number, "degree"), _int(words[1], number, "order")
            table.add(number, n, m, _float(words[2], number, "C"), _float(words[3], number, "S"))
        else:
            keys[key] = (number, " ".join(words[1:]))
    if table is None:
        raise FieldFormatError(0, "no BEGIN Coefficients: not an STK .grv file")
    gm_line, gm_text = keys["gm"]
    radius_line, radius_text = keys["refdistance"]
    normalised = keys.get("normalized", (0, "yes"))[1].lower() in ("yes", "true", "1")
    return table.field(
        name,
        _km(gm_text, gm_line, "GM", power=3),
        _km(radius_text, radius_line, "reference radius"),
        normalised,
    )


def _grv_table(keys: dict[str, tuple[int, str]], max_degree: int, line: int) -> _Coefficients:
    for needed in ("degree", "gm", "refdistance"):
        if needed not in keys:
            raise FieldFormatError(line, f"the header has no {needed.capitalize()} line")
    body = keys.get("centralbody")
    if body is not None and body[1].lower() not in ("moon", "luna"):
        raise FieldFormatError(body[0], f"CentralBody {body[1]!r}: this is not a lunar field")
    return _Coefficients(_int(keys["degree"][1], keys["degree"][0], "degree"), max_degree)


def write_field(field: GravityField, fmt: str) -> str:
    """``field`` (fully normalised) as the text of a file in ``fmt``; every number is written
    with the digits that read back as the same double."""
    d = field.max_degree
    c_nm, s_nm = field.c_nm.tolist(), field.s_nm.tolist()  # Python floats: repr round-trips
    rows = [(n, m, c_nm[n][m], s_nm[n][m]) for n in range(1, d + 1) for m in range(n + 1)]
    gm, radius = field.gm_km3_s2, field.ref_radius_km
    if fmt == "shadr":
        head = f"{radius!r}, {gm!r}, 0.0, {d}, {d}, 1, 0.0, 0.0"
        return (
            "\n".join([head, *(f"{n}, {m}, {c!r}, {s!r}, 0.0, 0.0" for n, m, c, s in rows)]) + "\n"
        )
    if fmt == "cof":
        lines = [
            "COMMENT",
            f"C  {field.name}: written by LunarBeam (fully normalised, principal-axis frame)",
            f"POTFIELD{d:3d}{d:3d}  0 {_metres(gm, power=3)} {_metres(radius)} 1.0",
        ]
        lines += [
            f"RECOEF  {n:3d}{m:3d}   {c:.16e}" + (f" {s:.16e}" if m else "") for n, m, c, s in rows
        ]
        return "\n".join([*lines, "END"]) + "\n"
    if fmt == "grv":
        lines = [
            "stk.v.11.0",
            "BEGIN Gravity",
            f"    Model        {field.name}",
            "    CentralBody  Moon",
            f"    Degree       {d}",
            f"    Order        {d}",
            f"    Gm           {_metres(gm, power=3)}",
            f"    RefDistance  {_metres(radius)}",
            "    Normalized   Yes",
            "    BEGIN Coefficients",
            *(f"        {n} {m} {c:.16e} {s:.16e}" for n, m, c, s in rows),
            "    END Coefficients",
            "END Gravity",
        ]
        return "\n".join(lines) + "\n"
    raise FieldFormatError(0, f"unknown format {fmt!r}; known: {', '.join(FORMATS)}")
