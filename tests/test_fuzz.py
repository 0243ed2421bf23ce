"""The fault-and-fuzz tier: generated bad decks through `sphdyna check`.

Every shipped and corpus deck is mutated many ways (a line deleted, doubled, swapped or cut;
a field replaced by junk: letters, NaN, 1e999, huge integers, an undefined parameter,
full-width digits, a tab, a NUL or latin-1 byte; the file truncated). Whatever the result,
`check` must answer with exit 0 (the deck still makes sense) or 2 (bad input) and only
lines of its own (`sphdyna: error: ...`, `warning: ...`, the summary) — never a traceback,
never an internal error. `check` runs every check and the whole set-up that `run` does,
so this covers `run` up to its first cycle. Deterministic: a fixed seed per deck.
"""
import glob
import os
import random

import pytest
from click.testing import CliRunner

from sphdyna.cli import main

# a numpy overflow warning would reach the user's terminal as Python's text: none may occur
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

HERE = os.path.dirname(__file__)
ROOT = os.path.dirname(HERE)
SOURCES = sorted(glob.glob(os.path.join(ROOT, "decks", "*.k")) +
                 glob.glob(os.path.join(HERE, "decks", "*.k")))
PER_DECK = 400
# the fast tier takes each deck's first FAST cases, the slow tier (CI) the rest, so the whole
# suite still runs all PER_DECK and the edit-test loop stays short
FAST = 40
TIERS = [pytest.param(range(0, FAST), id="fast"),
         pytest.param(range(FAST, PER_DECK), id="rest", marks=pytest.mark.slow)]

JUNK = ["", "abc", "nan", "inf", "1e999", "-1e999", "1e300", "-1e300", "1.7e308", "1.5", "-1",
        "0", "-0", "1e-320",
        "99999999999999999999", "&NOPE", "-&NOPE", "\uff11", "\t1", "1 2", ",", "1,2,3",
        "$", "*", "1.0+", "1.0E", "E5", "0x10", "1_0", "--1", "+", ".", "1..2"]


def mutate(text, rng):
    lines = text.split("\n")
    kind = rng.randrange(8)
    i = rng.randrange(len(lines))
    if kind == 0:
        del lines[i]
    elif kind == 1:
        lines.insert(i, lines[i])
    elif kind == 2:
        j = rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
    elif kind == 3:
        lines[i] = lines[i][: rng.randrange(len(lines[i]) + 1)]
    elif kind in (4, 5):
        line = lines[i].ljust(80)
        a = 10 * rng.randrange(8)
        lines[i] = line[:a] + rng.choice(JUNK).rjust(10)[:10] + line[a + 10:]
    elif kind == 6:
        pos = rng.randrange(len(text) + 1)
        return text[:pos]
    else:
        byte = rng.choice(["\x00", "\xe9", "\xff", "\u2003", "\r"])
        line = lines[i]
        k = rng.randrange(len(line) + 1)
        lines[i] = line[:k] + byte + line[k:]
    return "\n".join(lines)


def outcome(path):
    r = CliRunner().invoke(main, ["check", str(path)], catch_exceptions=True)
    return r


@pytest.mark.parametrize("cases", TIERS)
@pytest.mark.parametrize("source", SOURCES, ids=os.path.basename)
def test_mutated_decks_get_a_clear_answer(tmp_path, source, cases):
    rng = random.Random(os.path.basename(source))
    text = open(source, encoding="utf-8").read()
    # includes and user modules resolve next to the mutated copy as next to the original
    for name in os.listdir(os.path.dirname(source)):
        if name.endswith(".py"):
            os.symlink(os.path.join(os.path.dirname(source), name), tmp_path / name)
    passes = outcome(source).exit_code == 0
    codes = {0: 0, 2: 0}
    for case in range(cases.stop):
        bad = mutate(text, rng)   # the same sequence in both tiers: draw, then skip
        if case < cases.start:
            continue
        path = tmp_path / f"case{case}.k"
        # "\xe9" stands for a raw latin-1 byte (not UTF-8), the rest is written as UTF-8
        path.write_bytes(bad.encode("utf-8").replace("\xe9".encode("utf-8"), b"\xe9"))
        r = outcome(path)
        assert r.exception is None or isinstance(r.exception, SystemExit), \
            (case, repr(r.exception), bad[:2000])
        assert r.exit_code in (0, 2), (case, r.exit_code, r.stderr, bad[:2000])
        assert "Traceback" not in r.output and "internal error" not in r.stderr, \
            (case, r.stderr)
        for line in r.stderr.splitlines():
            assert line.startswith(("sphdyna: error: ", "warning: ")), (case, line)
        if r.exit_code == 2:
            assert r.stderr.startswith("sphdyna: error: ") or "warning: " in r.stderr
        codes[r.exit_code] += 1
    assert sum(codes.values()) == len(cases)
    # the mutations reach past the reader: some mutants of a deck that passes still pass
    # (over the slow tier's 360; the fast tier's 40 are too few to ask for both outcomes)
    assert codes[2] > len(cases) // 4, codes
    if len(cases) > FAST:
        assert codes[0] > 0 or not passes, codes
