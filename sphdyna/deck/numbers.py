"""Number syntax of keyword fields, including Fortran exponents (1.0+3, 2.5-4, 1.0D3)."""

from __future__ import annotations

import math
import re

# mantissa, then an exponent with a letter (E/D) or a bare sign (Fortran's 1.0+3)
# ASCII digits only: Python's \d and float() also take other scripts' digits (full-width
# '１'), which no keyword deck means
_FLOAT = re.compile(
    r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eEdD][+-]?[0-9]+|[+-][0-9]+)?"
)
_FORTRAN_EXP = re.compile(r"(?<=[0-9.])([+-][0-9]+)$")
_INT = re.compile(r"[+-]?[0-9]+")


def parse_float(text: str) -> float:
    """Parse a real field; raise ValueError with a short reason."""
    s = text.strip()
    if not _FLOAT.fullmatch(s):
        raise ValueError(f"{s!r} is not a number")
    s = s.replace("d", "e").replace("D", "e")
    if "e" not in s and "E" not in s:
        s = _FORTRAN_EXP.sub(r"e\1", s)
    value = float(s)
    if not math.isfinite(value):
        raise ValueError(f"{text.strip()!r} overflows a double")
    check_magnitude(value, text)
    return value


def parse_point(text: str) -> tuple[float, float, float]:
    """'x, y' or 'x, y, z' (commas or blanks between): a point; z is 0 when left out."""
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    if len(parts) not in (2, 3):
        raise ValueError(f"{text.strip()!r}: expected x, y or x, y, z")
    xyz = [parse_float(p) for p in parts] + [0.0] * (3 - len(parts))
    return xyz[0], xyz[1], xyz[2]


# Reals beyond this are refused: products of a few deck values must stay finite (LS-DYNA's
# common single-precision build stops at 3.4e38; 1e20 is the usual "never" of its decks).
MAX_REAL = 1e100


def check_magnitude(value, text):
    if abs(value) > MAX_REAL:
        raise ValueError(f"{str(text).strip()!r} is beyond {MAX_REAL:g} in magnitude, the "
                         "largest value sphdyna reads")


def parse_int(text: str) -> int:
    """Parse an integer field; an integral real such as '3.' or '1.0+2' is accepted."""
    s = text.strip()
    if _INT.fullmatch(s):
        return int(s)
    try:
        value = parse_float(s)
    except ValueError:
        raise ValueError(f"{s!r} is not an integer") from None
    if value != int(value):
        raise ValueError(f"{s!r} is not an integer")
    return int(value)
