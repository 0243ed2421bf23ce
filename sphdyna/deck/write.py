"""Writing cards back as text, in any of the layouts the reader accepts (tests, tools)."""

from __future__ import annotations


def format_number(value, width: int) -> str:
    """The shortest exact text of ``value`` that fits ``width`` columns, if any."""
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool,)) or isinstance(value, int):
        return str(int(value))
    text = repr(float(value))
    if len(text) <= width:
        return text
    for digits in range(17, 0, -1):
        text = f"{value:.{digits}g}"
        if len(text) <= width and float(text) == value:
            return text
    raise ValueError(f"{value!r} does not fit {width} columns exactly")


def format_card(values, widths, style: str = "fixed") -> str:
    """One card. style: fixed (right-justified), left, free (commas), long (20-wide)."""
    if style == "free":
        return ",".join(format_number(v, 40) for v in values).rstrip(",")
    out = []
    for v, w in zip(values, widths):
        if style == "long" and w < 20:
            w = 20
        text = format_number(v, w)
        if len(text) > w:
            raise ValueError(f"{text!r} is wider than {w} columns")
        out.append(text.ljust(w) if style == "left" else text.rjust(w))
    return "".join(out).rstrip()
