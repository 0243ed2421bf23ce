"""Deck files as text: decoding checks, comment and keyword lines, *INCLUDE expansion."""

from __future__ import annotations

import bisect
import os
import re
from dataclasses import dataclass

from sphdyna.model.errors import InputError

_END = re.compile(rb"\*END[ \t\r]*(?:\n|$)", re.I)


def _line_starts_with(buf, mark):
    """Offsets of the lines of ``buf`` that begin with ``mark`` (str.find is far faster
    than a multi-line regex on a 100 MB deck)."""
    out = [0] if buf[:1] == mark else []
    nl = "\n" if isinstance(buf, str) else b"\n"
    pat = nl + mark
    pos = buf.find(pat)
    while pos >= 0:
        out.append(pos + 1)
        pos = buf.find(pat, pos + 1)
    return out


@dataclass(slots=True)
class Block:
    """One keyword line and its data lines (comments removed)."""
    name: str            # upper case, suffix (+ - %) removed
    suffix: str          # "+", "-", "%" or ""
    options: list[str]   # further tokens on the keyword line
    file: str
    line: int
    rows: list[str]
    rowlines: object     # range or list of 1-based line numbers, parallel to rows


@dataclass(slots=True)
class Directive:
    text: str
    file: str
    line: int


def load_text(path: str, at: tuple | None = None) -> str:
    """Read a deck file; ``at`` = (file, line, keyword) to blame when it cannot be opened."""
    blame = dict(file=at[0], line=at[1], keyword=at[2], field="filename") if at else \
        dict(file=path, line=1)
    if not os.path.exists(path):
        raise InputError(f"file {path!r} does not exist", **blame)
    if os.path.isdir(path):
        raise InputError(f"{path!r} is a folder, not a deck file", **blame)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise InputError(f"cannot read {path!r}: {exc.strerror}", **blame) from None
    # *END ends the file; what follows may be anything, even binary, so cut it off before decoding
    for pos in _line_starts_with(data, b"*"):
        if _END.match(data, pos):
            data = data[:pos]
            break
    nul = data.find(b"\0")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise InputError("binary file (NUL byte): not a keyword deck", file=path, line=line)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = _decode_lines(data, path)
    if text.startswith("\ufeff"):
        text = text[1:]
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text


def _decode_lines(data: bytes, path: str) -> str:
    """A deck that is not all UTF-8: comment lines may hold anything (a name in latin-1, a
    pre-processor's banner) and are read as latin-1; any other line must be UTF-8."""
    out = []
    for i, raw in enumerate(data.split(b"\n")):
        try:
            out.append(raw.decode("utf-8"))
        except UnicodeDecodeError:
            if raw[:1] != b"$":
                raise InputError("bytes that are not UTF-8 text outside a comment: not a "
                                 "keyword deck (or save it as UTF-8)", file=path,
                                 line=i + 1) from None
            out.append(raw.decode("latin-1"))
    return "\n".join(out)


def split_blocks(text: str, path: str):
    """Cut a file's text into keyword blocks; also return the `$ sphdyna:` directives."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    keyword_idx = []
    comment_idx = []
    # finding the few marked lines by offset avoids a Python loop over a million lines
    marks = sorted([(p, "*") for p in _line_starts_with(text, "*")]
                   + [(p, "$") for p in _line_starts_with(text, "$")])
    lineno = 0
    last = 0
    for pos, kind in marks:
        lineno += text.count("\n", last, pos)
        last = pos
        (keyword_idx if kind == "*" else comment_idx).append(lineno)
    directives = [Directive(lines[i], path, i + 1) for i in comment_idx
                  if "sphdyna:" in lines[i].lower()]

    first = keyword_idx[0] if keyword_idx else len(lines)
    comments_before = set(comment_idx[:bisect.bisect_left(comment_idx, first)])
    for i in range(first):
        if i not in comments_before and lines[i].strip():
            raise InputError("data line before any keyword (a keyword line starts with '*')",
                             file=path, line=i + 1)

    blocks = []
    for k, start in enumerate(keyword_idx):
        stop = keyword_idx[k + 1] if k + 1 < len(keyword_idx) else len(lines)
        lo = bisect.bisect_right(comment_idx, start)
        hi = bisect.bisect_left(comment_idx, stop)
        if lo == hi:
            rows = lines[start + 1:stop]
            rowlines = range(start + 2, stop + 1)
        else:
            skip = set(comment_idx[lo:hi])
            keep = [i for i in range(start + 1, stop) if i not in skip]
            rows = [lines[i] for i in keep]
            rowlines = [i + 1 for i in keep]
        tokens = lines[start][1:].split()
        raw = tokens[0] if tokens else ""
        suffix = ""
        if raw and raw[-1] in "+-%":
            raw, suffix = raw[:-1], raw[-1]
        elif len(tokens) > 1 and tokens[1] in ("+", "-", "%"):
            suffix = tokens.pop(1)
        blocks.append(Block(raw.upper(), suffix, tokens[1:], path, start + 1, rows, rowlines))
    return blocks, directives


def include_names(block: Block) -> list[tuple[str, int]]:
    """File names under *INCLUDE; a name ending in ' +' continues on the next line."""
    names = []
    pending = ""
    pending_line = None
    for row, ln in zip(block.rows, block.rowlines):
        text = row.rstrip()
        if not text and not pending:
            continue
        if pending_line is None:
            pending_line = ln
        if text.endswith(" +"):
            pending += text[:-2].strip()
            continue
        pending += text.strip()
        names.append((pending, pending_line))
        pending, pending_line = "", None
    if pending:
        names.append((pending, pending_line))
    return names
