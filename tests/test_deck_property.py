"""Property: random valid cards written in any accepted layout read back the same values."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sphdyna.deck.reader import DeckReader


@st.composite
def real(draw):
    """(text written in some number syntax, the value it denotes) that fits 10 columns."""
    sign = draw(st.sampled_from(["", "-"]))
    whole = draw(st.integers(0, 999))
    frac = draw(st.text("0123456789", min_size=0, max_size=3))
    mant = f"{sign}{whole}.{frac}"
    exp = draw(st.one_of(st.none(), st.integers(-30, 30)))
    if exp is None:
        return mant, float(mant)
    value = float(f"{mant}e{exp}")
    style = draw(st.sampled_from(["E", "e", "D", "fortran"]))
    if style == "fortran":
        text = f"{mant}{exp:+d}"
    else:
        text = f"{mant}{style}{exp}"
    if len(text) > 10:
        return mant, float(mant)
    return text, value


@st.composite
def integer(draw, digits=8):
    v = draw(st.integers(1, 10 ** digits - 1))
    return str(v), v


def layout(values, widths, style):
    """values: list of text or None (blank)."""
    if style == "comma":
        return ",".join("" if v is None else v for v in values)
    out = []
    for v, w in zip(values, widths):
        w = 20 if style == "long" and w < 20 else w
        v = "" if v is None else v
        assert len(v) <= w
        out.append(v.ljust(w) if style == "left" else v.rjust(w))
    return "".join(out)


SECTION = ["cslh", "hmin", "hmax", "sphini", "death", "start"]
SECTION_DEFAULT = {"cslh": 1.2, "hmin": 0.2, "hmax": 2.0, "sphini": 0.0, "death": 1e20,
                   "start": 0.0}
GRUN = ["c", "s1", "s2", "s3", "gamao", "a", "e0"]


@st.composite
def deck_case(draw):
    style = draw(st.sampled_from(["right", "left", "comma", "long", "plus"]))
    maybe = st.one_of(st.none(), real())
    sec = {n: draw(maybe) for n in SECTION}
    mat = {n: draw(maybe) for n in ("ro", "pc", "mu")}
    eos = {n: draw(maybe) for n in GRUN}
    nodes = draw(st.lists(st.tuples(integer(), real(), real(), real()), min_size=1,
                          max_size=6, unique_by=lambda r: r[0][1]))
    kernel = draw(st.integers(0, 3))
    return style, sec, mat, eos, nodes, kernel


def txt(pair):
    return None if pair is None else pair[0]


def val(pair, default):
    return default if pair is None else pair[1]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(case=deck_case())
def test_cards_round_trip(tmp_path, case):
    style, sec, mat, eos, nodes, kernel = case
    row_style = {"right": "right", "left": "left", "comma": "comma", "long": "long",
                 "plus": "long"}[style]
    suffix = "+" if style == "plus" else ""
    head = "*KEYWORD LONG=Y" if style == "long" else "*KEYWORD"
    w8 = [10] * 8
    lines = [head, f"*SECTION_SPH{suffix}",
             layout(["3"] + [txt(sec[n]) for n in SECTION] + [str(kernel)], w8, row_style),
             f"*MAT_NULL{suffix}",
             layout(["4"] + [txt(mat[n]) for n in ("ro", "pc", "mu")], w8, row_style),
             f"*EOS_GRUNEISEN{suffix}",
             layout(["5"] + [txt(eos[n]) for n in GRUN], w8, row_style),
             f"*NODE{suffix}"]
    for nid, x, y, z in nodes:
        lines.append(layout([nid[0], x[0], y[0], z[0]], [8, 16, 16, 16], row_style))
    path = tmp_path / "case.k"
    path.write_text("\n".join(lines) + "\n")
    scene = DeckReader(str(path)).read()

    s = scene.sections[3]
    for n in SECTION:
        want = val(sec[n], SECTION_DEFAULT[n])
        if n in ("cslh", "hmin", "hmax", "death") and want == 0:
            want = SECTION_DEFAULT[n] if n != "death" else 1e20  # LS-DYNA: 0 is the default
        assert getattr(s, n) == want, n
    assert s.sphkern == kernel
    m = scene.materials[4]
    assert m.ro == val(mat["ro"], 0.0) and m.mu == val(mat["mu"], 0.0)
    pc = val(mat["pc"], 0.0)
    assert m.pc == (-math.inf if pc == 0 else pc)
    e = scene.eos[5]
    for n in GRUN:
        assert getattr(e, n) == val(eos[n], 0.0), n
    assert scene.nodes.nid.tolist() == [r[0][1] for r in nodes]
    assert scene.nodes.x.tolist() == [[r[1][1], r[2][1], r[3][1]] for r in nodes]
