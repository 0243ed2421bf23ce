"""The one interpreter of keyword declarations: deck text in, Scene out."""

from __future__ import annotations

import dataclasses
import math
import os
import re

import numpy as np

from sphdyna.model.errors import InputError
from sphdyna.model.scene import Scene

from . import expr
from .cards import Card, F, Keyword
from .keywords import DEFINES, KEYWORDS, FieldProblem, refusal_reason, skip_reason
from .numbers import check_magnitude, parse_float, parse_int, parse_point
from .source import Block, include_names, load_text, split_blocks
from .table import read_table

CONTROL = {"KEYWORD", "TITLE", "END", "INCLUDE", "PARAMETER", "PARAMETER_EXPRESSION",
           "PARAMETER_DUPLICATION"}
# *PARAMETER_DUPLICATION DFLAG: (warn, keep the new definition); 3 is an error
_DFLAG = {1: (True, False), 2: (True, True), 4: (False, True), 5: (False, False)}
_PARAM_TYPES = {"R": float, "I": int, "C": str}
_USER_H = re.compile(r"^\$\s*sphdyna:\s*user_h\s*=\s*(\S+)\s*$", re.I)
_ART_STRESS = re.compile(r"^\$\s*sphdyna:\s*artificial_stress\s*=\s*(\S+)\s*$", re.I)
_PROBE = re.compile(r"^\$\s*sphdyna:\s*probe\s*=\s*(.+?)\s*$", re.I)


def effective_width(width: int, long: bool, i10: bool) -> int:
    """LONG widens every field narrower than 20 to 20; I10 every field narrower than 10 to 10."""
    if long and width < 20:
        return 20
    if i10 and width < 10:
        return 10
    return width


@dataclasses.dataclass
class _Format:
    long: bool = False
    i10: bool = False


class DeckReader:
    def __init__(self, path, overrides=None):
        self.path = str(path)
        self.overrides = {k.upper(): (k, str(v)) for k, v in (overrides or {}).items()}
        self.used_overrides: set[str] = set()
        self.params: dict[str, object] = {}       # upper-case name -> value
        self.param_names: dict[str, str] = {}     # upper-case name -> name as first written
        self.fmt = _Format()
        self.title = ""
        self.skipped: list[tuple] = []        # (name, file, line, why)
        self.unmodelled: list[InputError] = []
        self.unmodelled_ids: dict = {}
        self.dflag = 0                           # no *PARAMETER_DUPLICATION: duplicates are errors
        self.notes: list[str] = []
        self.user_h = None
        self.artificial_stress = None   # (text, file, line) of the directive
        self.probes: list[tuple] = []   # ((x, y, z), file, line) of each probe directive
        self.files: list[str] = []
        self.sources: list[str] = []
        self.singles: dict[str, object] = {}
        self.dicts: dict[str, dict] = {}
        self.lists: dict[str, list] = {}
        self.tables: dict[str, list] = {}
        self.values: dict[str, object] = {}
        self.first_seen: dict = {}
        self.nkeywords = 0

    # ------------------------------------------------------------ files and blocks

    def read(self) -> Scene:
        self._read_file(self.path, chain=(), at=None)
        if self.nkeywords == 0:
            raise InputError("empty deck: no keywords found", file=self.path, line=1)
        for key, (name, _value) in self.overrides.items():
            if key not in self.used_overrides:
                raise InputError(f"parameter override {name!r} is not defined by any "
                                 "*PARAMETER in the deck", file=self.path, line=1)
        return self._scene()

    def _artificial_stress(self):
        if self.artificial_stress is None:
            return 0.0
        text, file, line = self.artificial_stress
        try:
            eps = self._param_value(text, float) if text.startswith(("&", "-&")) \
                else parse_float(text)
        except ValueError as exc:
            raise InputError(f"artificial_stress: {exc}", file=file, line=line) from None
        if not 0.0 <= eps <= 1.0:
            raise InputError(f"artificial_stress {eps:g}: expected a factor in [0, 1] "
                             "(Gray et al. 2001 use 0.3)", file=file, line=line)
        return eps

    def _file_index(self, path):
        if path not in self.files:
            self.files.append(path)
        return self.files.index(path)

    def _read_file(self, path, chain, at):
        real = os.path.realpath(path)
        if real in chain:
            cycle = " -> ".join([os.path.basename(c) for c in chain] + [os.path.basename(path)])
            raise InputError(f"include cycle: {cycle}", file=at[0], line=at[1],
                             keyword="INCLUDE", field="filename")
        text = load_text(path, at)
        if path not in self.sources:
            self.sources.append(path)
        blocks, directives = split_blocks(text, path)
        for d in directives:
            self._directive(d)
        for block in blocks:
            self.nkeywords += 1
            if block.name == "END":
                return
            if block.name == "INCLUDE":
                for name, ln in include_names(block):
                    target = name if os.path.isabs(name) else \
                        os.path.normpath(os.path.join(os.path.dirname(path), name))
                    self._read_file(target, chain + (real,), (path, block.line, "INCLUDE"))
                continue
            self._block(block)

    def _directive(self, d):
        mp = _PROBE.match(d.text.strip())
        if mp:
            try:
                xyz = parse_point(mp.group(1))
            except ValueError as exc:
                raise InputError(f"probe: {exc}", file=d.file, line=d.line) from None
            self.probes.append((xyz, d.file, d.line))
            return
        ma = _ART_STRESS.match(d.text.strip())
        if ma:
            # a number or &PARAMETER, resolved once the deck is read (parameters may follow)
            self.artificial_stress = (ma.group(1), d.file, d.line)
            return
        mt = _USER_H.match(d.text.strip())
        if mt:
            spec = mt.group(1)
            if ":" not in spec:
                raise InputError(f"user_h must be module:function, got {spec!r}",
                                 file=d.file, line=d.line)
            self.user_h = spec
            return
        raise InputError(f"unknown sphdyna directive {d.text.strip()!r} "
                         "(known: '$ sphdyna: user_h = module:function', "
                         "'$ sphdyna: artificial_stress = 0.3', '$ sphdyna: probe = x, y, z')",
                         file=d.file, line=d.line)

    # ------------------------------------------------------------ one keyword

    def _lookup(self, name):
        kw = KEYWORDS.get(name)
        if kw is not None:
            return kw, False, False
        if name.endswith("_TITLE"):
            kw = KEYWORDS.get(name[:-6])
            if kw is not None and kw.title_is_id:
                return kw, False, True
            if kw is not None and kw.title_option:
                return kw, True, False
        if name.endswith("_ID"):
            kw = KEYWORDS.get(name[:-3])
            if kw is not None and kw.id_option:
                return kw, False, True
        return None, False, False

    def _block(self, block: Block):
        name = block.name
        if name == "KEYWORD":
            return self._keyword_options(block)
        if name == "TITLE":
            self.title = block.rows[0].strip() if block.rows else ""
            return
        if name in ("PARAMETER", "PARAMETER_EXPRESSION"):
            return self._parameters(block)
        if name == "PARAMETER_DUPLICATION":
            return self._duplication(block)
        kw, title, has_id = self._lookup(name)
        if kw is None:
            why = skip_reason(name)
            if why:
                self.skipped.append((name, block.file, block.line, why))
            else:
                self._unmodelled(block)
            return
        fmt = _Format(long=(self.fmt.long or block.suffix == "+") and block.suffix != "-",
                      i10=self.fmt.i10 or block.suffix == "%")
        for values in self._interpret(kw, block, title, has_id, fmt):
            if kw.inert:
                self._inert(kw, block, values)
            else:
                self._store(kw, block, values)

    def _unmodelled(self, block):
        """Note a keyword sphdyna does not model; reading goes on so that every one is
        reported at once. The id it defines (SECID, MID, EOSID) is kept so that a *PART
        naming it is not a dangling reference as well."""
        self.unmodelled.append(InputError(refusal_reason(block.name), file=block.file,
                                          line=block.line, keyword=block.name))
        kind = next((k for p, k in DEFINES if block.name.startswith(p)), None)
        # *PART_... and _TITLE variants put a heading line before the card with the id
        titled = block.name.endswith("_TITLE") or kind == "parts"
        rows = block.rows[1:] if titled else block.rows
        if kind and rows:
            try:
                ident = _first_int(rows[0], None)
            except ValueError:
                return
            if ident is None:
                return
            self.unmodelled_ids[(kind, ident)] = (block.name, block.file, block.line)

    def _inert(self, kw, block, values):
        name, active, refused, skipped = kw.inert
        v = values[name]
        if active(values):
            line = values.get("_lines", {}).get(name, block.line)
            self.unmodelled.append(InputError(refused.format(v=v), file=block.file, line=line,
                                              keyword=block.name, field=name))
        else:
            self.skipped.append((block.name, block.file, block.line, skipped))

    def _duplication(self, block):
        at = next((i for i, r in enumerate(block.rows) if r.strip()), None)
        text = block.rows[at] if at is not None else ""
        line = block.rowlines[at] if at is not None else block.line
        try:
            dflag = _first_int(text, 1)
        except ValueError as exc:
            raise InputError(str(exc), file=block.file, line=line, keyword=block.name,
                             field="dflag") from None
        dflag = dflag or 1
        if dflag not in (1, 2, 3, 4, 5):
            raise InputError(f"DFLAG {dflag}: expected 1 to 5", file=block.file, line=line,
                             keyword=block.name, field="dflag")
        self.dflag = dflag

    def _keyword_options(self, block):
        for tok in block.options:
            if "=" not in tok:
                continue  # memory size and the like mean nothing here
            key, _, val = tok.partition("=")
            key, val = key.upper(), val.upper()
            if key == "LONG":
                if val not in ("Y", "S", "N"):
                    raise InputError(f"LONG={val}: expected Y, S or N", file=block.file,
                                     line=block.line, keyword="KEYWORD", field="LONG")
                # PRIMER and pydyna both read LONG=S decks in standard width
                self.fmt.long = val == "Y"
            elif key == "I10":
                if val not in ("Y", "N"):
                    raise InputError(f"I10={val}: expected Y or N", file=block.file,
                                     line=block.line, keyword="KEYWORD", field="I10")
                self.fmt.i10 = val == "Y"

    def _interpret(self, kw: Keyword, block: Block, title, has_id, fmt):
        rows, lines = block.rows, block.rowlines
        pos = 0
        base = dict(kw.extra)
        if title:
            if not rows:
                raise self._err(block, None, "the _TITLE option needs a title line", None, kw)
            base["title"] = rows[0].strip()
            base["_lines"] = {"title": lines[0]}
            pos = 1
        if has_id:
            id_card = Card((F(kw.id_fields[0], 10, int, 0), F(kw.id_fields[1], 70, str, "")))
            pos = self._cards(kw, (id_card,), block, pos, base, fmt)
        if kw.repeat:
            out = []
            while pos < len(rows):
                if not rows[pos].strip():
                    pos += 1
                    continue
                values = dict(base, _lines=dict(base.get("_lines", {})))
                pos = self._cards(kw, kw.cards, block, pos, values, fmt)
                out.append(values)
            return out
        values = dict(base)
        pos = self._cards(kw, kw.cards, block, pos, values, fmt)
        if kw.table is not None:
            values.update(self._table(kw, block, pos, fmt))
            pos = len(rows)
        for i in range(pos, len(rows) if not kw.lenient else pos):
            if rows[i].strip():
                raise InputError(f"unexpected data line: *{kw.name} has "
                                 f"{len(kw.cards)} card(s)", file=block.file,
                                 line=lines[i], keyword=block.name)
        return [values]

    def _cards(self, kw, cards, block, pos, values, fmt):
        rows = block.rows
        for n, card in enumerate(cards, start=1):
            if card.when is not None and not card.when(values):
                for f in card.fields:
                    if f.name:
                        values[f.name] = kw.default_of(f)
                continue
            if pos >= len(rows):
                if card.optional:
                    for f in card.fields:
                        if f.name:
                            values[f.name] = kw.default_of(f)
                    continue
                first = next((f.name for f in card.fields if f.name), None)
                raise InputError(f"card {n} is missing (the keyword ends too early)",
                                 file=block.file, line=block.line, keyword=block.name,
                                 field=first)
            if card.raw:
                f = card.fields[0]
                values[f.name] = rows[pos].strip()
            else:
                values.update(self._row(kw, card.fields, block, pos, fmt))
            lines = values.setdefault("_lines", {})
            for f in card.fields:
                if f.name:
                    lines[f.name] = block.rowlines[pos]
            pos += 1
        return pos

    # ------------------------------------------------------------ fields

    def _err(self, block, line, message, field, kw=None):
        return InputError(message, file=block.file, line=line or block.line,
                          keyword=block.name, field=field)

    def _row(self, kw, fields, block, i, fmt):
        text = block.rows[i]
        line = block.rowlines[i]
        named = [f for f in fields]
        if "," in text:
            parts = text.split(",")
            if len(parts) > len(named) and any(p.strip() for p in parts[len(named):]):
                raise InputError(f"{len(parts)} comma-separated values; the card has "
                                 f"{len(named)} fields", file=block.file, line=line,
                                 keyword=block.name)
            parts += [""] * (len(named) - len(parts))
        else:
            parts = []
            a = 0
            for f in named:
                b = a + effective_width(f.width, fmt.long, fmt.i10)
                parts.append(text[a:b])
                a = b
        out = {}
        for f, raw in zip(named, parts):
            if f.name:
                out[f.name] = self._value(kw, f, raw, block, line)
        return out

    def _value(self, kw, f: F, raw: str, block, line):
        s = raw.strip()
        default = kw.default_of(f)
        if not s:
            if f.required:
                raise InputError("required field is blank", file=block.file, line=line,
                                 keyword=block.name, field=f.name)
            return default
        if f.type is not str and not s.startswith(("&", "-&")):
            # LS-DYNA reads numeric fields with blanks ignored (Fortran BN): `0 0.` is 0.0
            s = "".join(s.split())
        try:
            if s.startswith("&") or s.startswith("-&"):
                value = self._param_value(s, f.type)
            elif f.type is int:
                value = parse_int(s)
            elif f.type is float:
                value = parse_float(s)
            else:
                value = s
            if f.type is int and abs(value) >= 2**63:
                raise ValueError(f"{s!r} = {value:.3g} is too large for an integer field")
            if f.type is float:
                check_magnitude(value, s)
        except ValueError as exc:
            raise InputError(str(exc), file=block.file, line=line, keyword=block.name,
                             field=f.name) from None
        if f.zero and value == 0:
            return default
        return value

    def _param_value(self, s, ftype):
        negate = s.startswith("-")
        name = s[2:] if negate else s[1:]
        name = name.strip()
        key = name.upper()
        if key not in self.params:
            raise ValueError(f"parameter &{name} is not defined (parameters must be "
                             "defined before they are used)")
        value = self.params[key]
        if ftype is str:
            return str(value) if not negate else f"-{value}"
        if isinstance(value, str):
            raise ValueError(f"parameter &{name} is a character parameter, a number is needed")
        if negate:
            value = -value
        if ftype is int:
            if float(value) != int(value):
                raise ValueError(f"parameter &{name} = {value} is not an integer")
            return int(value)
        return float(value)

    def _table(self, kw, block, pos, fmt):
        rows = block.rows[pos:]
        lines = block.rowlines[pos:]
        fields = kw.table
        widths = [effective_width(f.width, fmt.long, fmt.i10) for f in fields]
        defaults = {f.name: kw.default_of(f) for f in fields if f.name}

        def slow_field(text, f, i):
            return self._value(kw, f, text, block, lines[i])

        def slow_row(i):
            sub = Block(block.name, block.suffix, block.options, block.file, block.line,
                        [rows[i]], [lines[i]])
            return self._row(kw, fields, sub, 0, fmt)

        cols, keep = read_table(fields, widths, rows, lines, slow_field, slow_row, defaults)
        line_arr = (np.arange(lines.start, lines.stop, dtype=np.int64)
                    if isinstance(lines, range) else np.asarray(lines, dtype=np.int64))
        cols["_line"] = line_arr[keep]
        return cols

    # ------------------------------------------------------------ *PARAMETER

    def _parameters(self, block):
        expression = block.name == "PARAMETER_EXPRESSION"
        w = effective_width(10, self.fmt.long or block.suffix == "+", False)
        for text, line in zip(block.rows, block.rowlines):
            if not text.strip():
                continue
            if expression:
                if "," in text[:w]:
                    prmr, _, rhs = text.partition(",")
                    pairs = [(prmr, rhs)]
                else:
                    pairs = [(text[:w], text[w:])]
            elif "," in text:
                parts = [p for p in text.split(",")]
                parts += [""] * (len(parts) % 2)
                pairs = list(zip(parts[0::2], parts[1::2]))
            else:
                pairs = [(text[k:k + w], text[k + w:k + 2 * w]) for k in range(0, 4 * 2 * w, 2 * w)]
            for prmr, val in pairs:
                prmr = prmr.strip()
                if not prmr:
                    continue
                self._define(prmr, val, expression, block, line)

    def _define(self, prmr, val, expression, block, line):
        kind = prmr[0].upper()
        name = prmr[1:].strip()
        field = "prmr"
        if kind not in _PARAM_TYPES or not name:
            raise InputError(f"PRMR {prmr!r}: the first character must give the type "
                             "(R real, I integer, C character), followed by the name",
                             file=block.file, line=line, keyword=block.name, field=field)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
            raise InputError(f"parameter name {name!r} is not a valid name", file=block.file,
                             line=line, keyword=block.name, field=field)
        key = name.upper()
        if key in self.params:
            if self.dflag in (0, 3):
                raise InputError(f"parameter {name} is defined twice (*PARAMETER_DUPLICATION "
                                 "DFLAG 1, 2, 4 or 5 accepts that)", file=block.file,
                                 line=line, keyword=block.name, field=field)
            warn, keep_new = _DFLAG[self.dflag]
            if warn:
                self.notes.append(f"{block.file}:{line}: parameter {name} is defined again; "
                                  + ("the new value is used" if keep_new else
                                     "the first value is kept") + " (*PARAMETER_DUPLICATION "
                                  f"DFLAG {self.dflag})")
            if not keep_new:
                return
        ptype = _PARAM_TYPES[kind]
        raw = val.strip()
        source = "value"
        if key in self.overrides:
            raw = self.overrides[key][1].strip()
            self.used_overrides.add(key)
            source = "override"
            expression = False
        try:
            if expression:
                if ptype is str:
                    raise ValueError("character parameters cannot be expressions")
                value = expr.evaluate(raw, lambda n: self.params[n.upper()])
            elif raw.startswith("&") or raw.startswith("-&"):
                value = self._param_value(raw, ptype)
            elif ptype is str:
                value = raw
            else:
                value = parse_float(raw)
            if ptype is not str and not math.isfinite(value):
                raise ValueError(f"evaluates to {value}, not a finite number")
            if ptype is int:
                # Fortran assignment of a real to an integer truncates
                value = int(value)
            elif ptype is float:
                value = float(value)
        except ValueError as exc:
            raise InputError(f"parameter {name} {source}: {exc}", file=block.file, line=line,
                             keyword=block.name, field="val") from None
        self.params[key] = value
        self.param_names[key] = name

    # ------------------------------------------------------------ collecting objects

    def _store(self, kw: Keyword, block: Block, values: dict):
        loc = (block.file, block.line)
        try:
            kwargs = kw.build(values) if kw.build else values
        except FieldProblem as p:
            line = p.line or block.line
            if p.row is not None and "_line" in values:
                line = int(values["_line"][p.row])
            raise InputError(p.message, file=block.file, line=line, keyword=block.name,
                             field=p.field) from None
        st = kw.store
        if st.kind == "value":
            self.values[st.attr] = kwargs
            first = kw.cards[0].fields[0].name
            self.values[st.attr + "_loc"] = (block.file,
                                             values.get("_lines", {}).get(first, block.line))
            return
        if st.kind == "table":
            self.tables.setdefault(st.attr, []).append(
                (kw, kwargs, self._file_index(block.file), block.line))
            return
        obj = _make(kw.model, kwargs, loc, block.name)
        if st.kind == "single":
            if st.attr in self.singles:
                first = self.singles[st.attr].loc
                raise InputError(f"*{kw.name} appears twice (first at {first[0]}:{first[1]})",
                                 file=block.file, line=block.line, keyword=block.name)
            self.singles[st.attr] = obj
        elif st.kind == "dict":
            d = self.dicts.setdefault(st.attr, {})
            key = getattr(obj, st.key)
            if key in d:
                first = d[key].loc
                raise InputError(f"duplicate {st.key.upper()} {key} (first defined at "
                                 f"{first[0]}:{first[1]})", file=block.file,
                                 line=block.line, keyword=block.name, field=st.key)
            d[key] = obj
        else:
            self.lists.setdefault(st.attr, []).append(obj)

    def _scene(self) -> Scene:
        kwargs = dict(self.singles)
        kwargs.update(self.dicts)
        kwargs.update(self.lists)
        kwargs.update(self.values)
        for attr, parts in self.tables.items():
            kwargs[attr] = _merge_tables(parts, self.files)
        warnings = list(self.notes)
        if self.skipped:
            warnings.append(skipped_warning(self.skipped))
        scene = Scene(
            title=self.title, source=self.path,
            deck_dir=os.path.dirname(os.path.abspath(self.path)),
            parameters={self.param_names[k]: v for k, v in self.params.items()},
            warnings=warnings, user_h=self.user_h, loc=(self.path, 1),
            artificial_stress=self._artificial_stress(), probes=list(self.probes),
            sources=list(self.sources),
            skipped=list(self.skipped), unmodelled=list(self.unmodelled),
            unmodelled_ids=dict(self.unmodelled_ids), **kwargs,
        )
        return scene


def _first_int(text, blank):
    """The integer in a card's first field (10 columns, or before the first comma);
    ``blank`` when it is empty. Raises ValueError."""
    field = text.split(",")[0] if "," in text else text[:10]
    return parse_int("".join(field.split())) if field.strip() else blank


def skipped_warning(skipped) -> str:
    """One line naming every skipped keyword, grouped by why it changes nothing."""
    groups: dict[str, list[str]] = {}
    for name, file, line, why in skipped:
        groups.setdefault(why, []).append(f"*{name} ({file}:{line})")
    return "skipped keywords that change nothing in this scene: " + "; ".join(
        f"{', '.join(names)}: {why}" for why, names in groups.items())


def _make(model, kwargs, loc, spelled):
    names = {f.name for f in dataclasses.fields(model)} - {"loc", "keyword", "lines"}
    return model(**{k: v for k, v in kwargs.items() if k in names}, loc=loc, keyword=spelled,
                 lines=kwargs.get("_lines", {}))


def _merge_tables(parts, files):
    kw, first, file_index, line = parts[0]
    model = kw.model
    names = {f.name for f in dataclasses.fields(model)}
    arrays = {}
    keys = [k for k in first if k in names and isinstance(first[k], np.ndarray)]
    for k in keys:
        arrays[k] = np.concatenate([p[1][k] for p in parts])
    arrays["file_index"] = np.concatenate(
        [np.full(len(p[1]["line"]), p[2], dtype=np.int32) for p in parts])
    return model(**arrays, files=tuple(files), loc=(files[file_index], line))
