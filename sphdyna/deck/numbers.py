"""Number syntax of keyword fields, including Fortran exponents (1.0+3, 2.5-4, 1.0D3)."""

from __future__ import annotations

import math
import re

# mantissa, then an exponent with a letter (E/D) or a bare sign (Fortran's 1.0+3)
_FLOAT = re.compile(
    r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+|[+-]\d+)?"
)
_FORTRAN_EXP = re.compile(r"(?<=[\d.])([+-]\d+)$")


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
    return value


def parse_int(text: str) -> int:
    """Parse an integer field; an integral real such as '3.' or '1.0+2' is accepted."""
    s = text.strip()
    try:
        return int(s)
    except ValueError:
        pass
    try:
        value = parse_float(s)
    except ValueError:
        raise ValueError(f"{s!r} is not an integer") from None
    if value != int(value):
        raise ValueError(f"{s!r} is not an integer")
    return int(value)
