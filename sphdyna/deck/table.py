"""Table cards (*NODE, *ELEMENT_SPH, curve points, set lists) read into whole arrays.

Rows are padded to the card width and viewed as one (rows x columns) byte
matrix; each field is a column slice that numpy converts in one call. Rows
numpy cannot convert (comma format, &parameters, Fortran exponents such as
1.0+3 or 1.0D3) take the per-row path, which is the same code ordinary cards use.
"""

from __future__ import annotations

import numpy as np

from .numbers import MAX_REAL

_DIGITS = b"0123456789"


def _table(chars: bytes) -> np.ndarray:
    t = np.zeros(256, dtype=bool)
    t[np.frombuffer(chars, dtype=np.uint8)] = True
    return t


_FLOAT_OK = _table(_DIGITS + b".+-eE \n")
_INT_OK = _table(_DIGITS + b"+- ")
_DIGIT_DOT = _table(_DIGITS + b".")
_SPACE, _PLUS, _MINUS = 32, 43, 45
_D_TO_E = np.arange(256, dtype=np.uint8)
_D_TO_E[[ord("d"), ord("D")]] = ord("e")



_FLOAT_CHARS = _DIGITS + b".+-eE \n"


def _byte_matrix(rows, width):
    """Rows as an (n, width) uint8 matrix, cut or padded with blanks to the card width."""
    n = len(rows)
    lengths = set(map(len, rows))
    if len(lengths) == 1:
        # machine-written tables have rows of one length: one join, one reshape
        length = lengths.pop()
        buf = ("\n".join(rows) + "\n").encode("ascii", "replace")
        mat = np.frombuffer(buf, dtype=np.uint8).reshape(n, length + 1)[:, :min(length, width)]
        if length < width:
            pad = np.full((n, width - length), 32, dtype=np.uint8)
            mat = np.hstack([mat, pad])
        return np.ascontiguousarray(mat), buf
    buf = "".join([r[:width].ljust(width) for r in rows]).encode("ascii", "replace")
    return np.frombuffer(buf, dtype=np.uint8).reshape(n, width), buf


def read_table(fields, widths, rows, rowlines, slow_field, slow_row, defaults):
    """Convert table rows to arrays.

    fields/widths: the declared fields and their effective widths.
    slow_field(text, field, i) -> value: one field of row i the careful way (raises InputError).
    slow_row(i) -> dict: a whole row the careful way (comma format, &parameters).
    defaults: name -> blank value.
    Returns (dict name -> array, kept row indices).
    """
    n = len(rows)
    width = sum(widths)
    dtypes = {int: np.int64, float: np.float64, str: object}
    out = {f.name: np.empty(n, dtype=dtypes[f.type]) for f in fields if f.name}
    if n == 0:
        return out, np.zeros(0, dtype=np.int64)

    joined = "\n".join(rows)
    if "," in joined or "&" in joined:
        special = np.array([("," in r) or ("&" in r) for r in rows], dtype=bool)
    else:
        special = np.zeros(n, dtype=bool)
    del joined

    mat, buf = _byte_matrix(rows, width)
    # letters, '_' and the like: numpy would accept "nan", "inf" or "1_0", the deck syntax does not
    if buf.translate(None, _FLOAT_CHARS):
        odd = (~_FLOAT_OK[mat]).any(axis=1)
    else:
        odd = None
    del buf
    blank_row = (mat.view(f"S{width}").ravel() == b" " * width) & ~special
    skip = blank_row | special

    a = 0
    for f, w in zip(fields, widths):
        b = a + w
        if f.name is None:
            a = b
            continue
        arr = out[f.name]
        cells = np.ascontiguousarray(mat[:, a:b]).view(f"S{w}").ravel()
        blank = (cells == b" " * w) & ~skip
        if f.type is str:
            for i in np.flatnonzero(~skip):
                arr[i] = rows[i][a:b].strip()
        else:
            _convert_column(cells, arr, f, a, b, rows, skip | blank, odd, slow_field)
        if blank.any():
            if f.required:
                slow_field("", f, int(np.flatnonzero(blank)[0]))  # raises: required field blank
            arr[blank] = defaults[f.name]
        if f.zero and f.type is not str:
            arr[(arr == 0) & ~skip] = defaults[f.name]
        a = b

    for i in np.flatnonzero(special):
        values = slow_row(int(i))
        for name, arr in out.items():
            arr[i] = values[name]

    keep = np.flatnonzero(~blank_row)
    if len(keep) < n:
        out = {k: v[keep] for k, v in out.items()}
    return out, keep


def _convert_column(cells, arr, f, a, b, rows, skip, odd, slow_field):
    """Fill ``arr`` from the byte cells of one column, except the rows in ``skip``."""
    slow = np.zeros(len(cells), dtype=bool)
    if odd is not None:
        rows_odd = np.flatnonzero(odd & ~skip)
        if len(rows_odd):
            col = cells[rows_odd].view(np.uint8).reshape(len(rows_odd), -1)
            slow[rows_odd[(~_FLOAT_OK[col]).any(axis=1)]] = True
    fast = ~(skip | slow)
    if fast.all():
        try:
            arr[:] = cells.astype(arr.dtype)
            # numpy reads 1.0E5001 as inf: then the careful parser names the line
            if f.type is not float or (np.abs(arr) <= MAX_REAL).all():
                return
            fast = None
        except (ValueError, OverflowError):
            pass
    else:
        trial = cells.copy()
        trial[~fast] = b"0"
        try:
            arr[fast] = trial.astype(arr.dtype)[fast]
            fast = None
        except (ValueError, OverflowError):
            pass
    if fast is not None:
        # some cells need the careful parser (Fortran exponents, '1.', bad text): find them
        col = cells.view(np.uint8).reshape(len(cells), -1)
        ok = _FLOAT_OK if f.type is float else _INT_OK
        need = (~ok[col]).any(axis=1)
        if f.type is float and col.shape[1] > 1:
            sign = (col[:, 1:] == _PLUS) | (col[:, 1:] == _MINUS)
            need |= (sign & _DIGIT_DOT[col[:, :-1]]).any(axis=1)
        slow |= need & ~skip
        fast = ~(skip | slow)
        trial = cells.copy()
        trial[~fast] = b"0"
        try:
            arr[fast] = trial.astype(arr.dtype)[fast]
        except (ValueError, OverflowError):
            slow |= fast
    if f.type is float:
        # overflowed to inf, beyond MAX_REAL (or not converted yet): the careful parser decides
        slow |= ~skip & ~(np.abs(arr) <= MAX_REAL)
    if f.type is float and slow.any():
        slow = _fortran_column(cells, arr, slow)
    for i in np.flatnonzero(slow):
        arr[i] = slow_field(rows[i][a:b], f, int(i))


def _fortran_column(cells, arr, slow):
    """Convert cells with Fortran exponents (1.0+3, 1.0D3) in bulk; return what is left.

    The exponent letter is inserted by index arithmetic on the byte matrix, so a table
    written entirely in Fortran style still converts in a few numpy calls.
    """
    idx = np.flatnonzero(slow)
    w = cells.dtype.itemsize
    col = _D_TO_E[cells[idx].view(np.uint8).reshape(len(idx), w)]
    if (~_FLOAT_OK[col]).any():
        return slow  # letters or other junk somewhere: the careful parser names the line
    fort = ((col[:, 1:] == _PLUS) | (col[:, 1:] == _MINUS)) & _DIGIT_DOT[col[:, :-1]]
    has = fort.any(axis=1)
    at = np.where(has, fort.argmax(axis=1) + 1, w)
    k = np.arange(w + 1)[None, :]
    src = np.minimum(k - (k > at[:, None]), w - 1)
    out = np.take_along_axis(col, src, axis=1)
    out[k == at[:, None]] = ord("e")
    out[~has, w] = _SPACE
    try:
        values = np.ascontiguousarray(out).view(f"S{w + 1}").ravel().astype(np.float64)
    except (ValueError, OverflowError):
        return slow
    if not (np.abs(values) <= MAX_REAL).all():
        return slow
    arr[idx] = values
    return np.zeros_like(slow)
