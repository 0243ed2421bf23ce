"""The same scene written in every deck syntax reads back identically."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from sphdyna.deck import read_deck as _read_deck
from sphdyna.deck.reader import DeckReader
from sphdyna.deck.write import format_card
from sphdyna.model import InputError, scene_summary


def read_deck(path, **kw):
    """These tests are about reading: keep what the engine does not model in
    scene.problems instead of refusing the deck (test_deck_corpus.py tests refusals)."""
    return _read_deck(path, collect=True, **kw)

W8 = [10] * 8
NODE_W = [8, 16, 16, 16, 8, 8]
ELEM_W = [8, 8, 16, 8]


def model_cards():
    """(keyword, list of (values, widths)) of a small two-part scene."""
    nodes = [([i + 1, 0.125 * i, 0.5 * (i % 2), 0.0, None, None], NODE_W) for i in range(4)]
    elems = [([1, 1, 0.25, 3], ELEM_W), ([4, 2, -2.5e-4, None], ELEM_W)]
    return [
        ("CONTROL_TERMINATION", [([0.5], W8)]),
        ("CONTROL_SPH", [([1, None, 1e20, 3], W8)]),
        ("SECTION_SPH", [([1, 1.3, 0.1, 1.2, None, None, None, None], W8)]),
        ("SECTION_SPH", [([2, None, 0.2, 2.0, 0.012, 0.0, 1e-3, 0], W8)]),
        ("PART", [(["water"], [70]), ([1, 1, 1, 1], W8)]),
        ("PART", [(["block"], [70]), ([2, 2, 2, 1], W8)]),
        ("MAT_NULL", [([1, 1000.0, -1.0e6, 0.001], W8)]),
        ("MAT_ELASTIC_PLASTIC_HYDRO", [([2, 2700.0, 2.6e10, 3e8, 0.0], W8)]),
        ("EOS_GRUNEISEN", [([1, 1647.0, 2.48, None, None, None, None, None], W8)]),
        ("DATABASE_BINARY_D3PLOT", [([0.01], W8)]),
        ("NODE", nodes),
        ("ELEMENT_SPH", elems),
    ]


def write(cards, style, keyword_line="*KEYWORD", suffix=""):
    out = [keyword_line, "*TITLE", "format test"]
    for kw, rows in cards:
        out.append(f"*{kw}{suffix}")
        for values, widths in rows:
            if widths == [70]:
                out.append(values[0])
            else:
                out.append(format_card(values, widths, style))
    out.append("*END")
    return "\n".join(out) + "\n"


def pairs(*items):
    """A *PARAMETER card: PRMR and VAL, 10 columns each."""
    return "".join(f"{p:<10}{v:>10}" for p, v in items)


def summary_of(path, **kw):
    scene = read_deck(path, **kw)
    s = scene_summary(scene)
    p = scene.particles()
    s["nid"] = p.nid.tolist()
    s["x"] = p.x.tolist()
    s["mass"] = p.mass.tolist()
    return s


@pytest.fixture
def reference(tmp_path):
    path = tmp_path / "fixed.k"
    path.write_text(write(model_cards(), "fixed"))
    return summary_of(path)


def test_reference_values(reference):
    assert reference["title"] == "format test"
    assert reference["dimension"] == 3
    assert reference["end_time"] == 0.5
    assert reference["output_interval"] == 0.01
    water, block = reference["parts"]
    assert water["particles"] == 3 and block["particles"] == 1
    assert water["mass"] == pytest.approx(0.75)
    assert block["mass"] == pytest.approx(2.5e-4 * 2700.0)
    assert water["cslh"] == 1.3 and water["hmin"] == 0.1 and water["hmax"] == 1.2
    assert block["cslh"] == 1.2 and block["death"] == 1e20 and block["sphini"] == 0.012
    assert reference["nid"] == [1, 2, 3, 4]


@pytest.mark.parametrize("style", ["left", "free"])
def test_layouts_agree(tmp_path, reference, style):
    path = tmp_path / f"{style}.k"
    path.write_text(write(model_cards(), style))
    assert summary_of(path) == reference


def test_long_keyword_option(tmp_path, reference):
    path = tmp_path / "long.k"
    path.write_text(write(model_cards(), "long", keyword_line="*KEYWORD LONG=Y"))
    assert summary_of(path) == reference


def test_long_suffix(tmp_path, reference):
    path = tmp_path / "plus.k"
    path.write_text(write(model_cards(), "long", suffix="+"))
    assert summary_of(path) == reference


def test_minus_suffix_in_long_deck(tmp_path, reference):
    path = tmp_path / "minus.k"
    path.write_text(write(model_cards(), "fixed", keyword_line="*KEYWORD LONG=Y", suffix="-"))
    assert summary_of(path) == reference


def test_long_s_reads_standard(tmp_path, reference):
    path = tmp_path / "longs.k"
    path.write_text(write(model_cards(), "fixed", keyword_line="*KEYWORD LONG=S"))
    assert summary_of(path) == reference


def test_parameters_and_includes(tmp_path, reference):
    """Values from *PARAMETER / *PARAMETER_EXPRESSION, cards spread over nested includes."""
    (tmp_path / "inc" / "deeper").mkdir(parents=True)
    (tmp_path / "params.k").write_text(textwrap.dedent("""\
        *KEYWORD
        $ a parameter file
        *PARAMETER
        {params}
        *PARAMETER_EXPRESSION
        R rho     2.0 * 500.0
        R bulk    sqrt(&rho) * 0 + min(2, 3) - 1 + (2**2 - 4)
        *END
        """).format(params=pairs(("R   endtim", "0.5"), ("Rcslh", "1.3"), ("I   npart", "2"))))
    (tmp_path / "inc" / "materials.k").write_text(textwrap.dedent("""\
        *MAT_NULL
                 1      &rho    -1.0e6     0.001
        *MAT_ELASTIC_PLASTIC_HYDRO
                 2    2700.0    2.6e10     3.0e8
        *INCLUDE
        deeper/eos.k
        """))
    (tmp_path / "inc" / "deeper" / "eos.k").write_text(textwrap.dedent("""\
        *EOS_GRUNEISEN
                 1    1647.0      2.48
        """))
    cards = [c for c in model_cards() if c[0] not in
             ("MAT_NULL", "MAT_ELASTIC_PLASTIC_HYDRO", "EOS_GRUNEISEN", "CONTROL_TERMINATION")]
    body = write(cards, "fixed").replace("*END\n", "")
    body = body.replace("         1       1.3", "         1     &cslh")
    body = body.replace("         2         2         2         1",
                        "    &npart         2    &npart     &bulk")
    head = ("*KEYWORD\n*INCLUDE\npar +\nams.k\n*CONTROL_TERMINATION\n   &endtim\n"
            "*INCLUDE\ninc/materials.k\n")
    path = tmp_path / "main.k"
    path.write_text(head + body.replace("*KEYWORD\n", "") + "*END\n")
    got = summary_of(path)
    assert got == reference
    scene = read_deck(path)
    assert scene.parameters == {"endtim": 0.5, "cslh": 1.3, "npart": 2, "rho": 1000.0,
                                "bulk": 1.0}


def test_overrides_replace_parameters(tmp_path):
    path = tmp_path / "p.k"
    path.write_text("*PARAMETER\nR endtim        0.5\n*CONTROL_TERMINATION\n   &endtim\n")
    assert read_deck(path).termination.endtim == 0.5
    assert read_deck(path, overrides={"ENDTIM": "2.0"}).termination.endtim == 2.0
    with pytest.raises(InputError, match="override 'nope'"):
        read_deck(path, overrides={"nope": "1"})


def test_touching_fields(tmp_path):
    path = tmp_path / "t.k"
    path.write_text("*CONTROL_SPH\n         1         11.00000E20         3\n"
                    "*DEFINE_BOX\n         1      -1.0       1.0      -1.0       1.0      -1.0"
                    "       1.0\n")
    s = read_deck(path)
    assert (s.sph.ncbs, s.sph.boxid, s.sph.dt, s.sph.idim) == (1, 1, 1e20, 3)


@pytest.mark.parametrize("text, value", [
    ("1.0+3", 1000.0), ("2.5-4", 2.5e-4), ("1.0D3", 1000.0), ("-1.5-3", -1.5e-3),
    ("1.00000+4", 1e4), ("3.5-10", 3.5e-10), (".5", 0.5), ("5.", 5.0), ("+2.0E+1", 20.0),
    ("7.34000-4", 7.34e-4), ("1d-2", 0.01),
])
def test_fortran_numbers(tmp_path, text, value):
    path = tmp_path / "n.k"
    path.write_text(f"*DAMPING_GLOBAL\n{'':10}{text:>10}\n*NODE\n       1{text:>16}\n")
    s = read_deck(path)
    assert s.damping.valdmp == value
    assert s.nodes.x[0, 0] == value


def test_negative_parameter_and_table_parameter(tmp_path):
    path = tmp_path / "n.k"
    path.write_text("*PARAMETER\n" + pairs(("Rxx", "2.5"), ("Inn", "7")) + "\n"
                    "*NODE\n     &nn        -&xx             &xx\n       8             1.0\n")
    s = read_deck(path)
    assert s.nodes.nid.tolist() == [7, 8]
    assert s.nodes.x[:, 0].tolist() == [-2.5, 1.0]
    assert s.nodes.x[:, 1].tolist() == [2.5, 0.0]


def test_end_ignores_the_rest(tmp_path):
    path = tmp_path / "e.k"
    path.write_bytes(b"*CONTROL_TERMINATION\n       1.0\n*end\n\x00\xff binary junk\n*NODE\n")
    s = read_deck(path)
    assert s.termination.endtim == 1.0 and len(s.nodes) == 0


def test_end_in_include_returns_to_parent(tmp_path):
    (tmp_path / "a.k").write_text("*CONTROL_TERMINATION\n       1.0\n*END\n*DEFINE_BOX\n1\n")
    (tmp_path / "m.k").write_text("*INCLUDE\na.k\n*CONTROL_SPH\n\n*END\n")
    s = read_deck(tmp_path / "m.k")
    assert s.termination.endtim == 1.0 and not s.boxes and s.sph.loc[1] == 3


def test_case_insensitive_keywords(tmp_path):
    path = tmp_path / "c.k"
    path.write_text("*keyword\n*control_termination\n       1.0\n*Section_Sph_Title\nsec\n"
                    "         3\n*set_node_list_generate\n         5\n         1         4\n"
                    "*node\n       1\n       2\n       3\n       4\n")
    s = read_deck(path)
    assert s.termination.endtim == 1.0
    assert s.sections[3].title == "sec" and s.sections[3].cslh == 1.2
    assert s.node_set(5).tolist() == [1, 2, 3, 4]


def test_title_options(tmp_path):
    path = tmp_path / "t.k"
    path.write_text("*MAT_NULL_TITLE\nmy water\n         7    1000.0\n*EOS_004_TITLE\ngrun\n"
                    "         4    1500.0\n*DEFINE_CURVE_TITLE\ngravity\n         9\n"
                    "                 0.0                9.81\n                 1.0"
                    "                9.81\n*DEFINE_BOX_TITLE\nbox\n        11\n")
    s = read_deck(path)
    assert s.materials[7].title == "my water" and s.materials[7].ro == 1000.0
    assert np.isinf(s.materials[7].pc)  # blank PC = no cutoff
    assert s.eos[4].title == "grun" and s.eos[4].c == 1500.0 and s.eos[4].v0 == 1.0
    assert s.curves[9].title == "gravity" and s.curves[9].a.tolist() == [0.0, 1.0]
    assert s.boxes[11].title == "box"


def test_id_options(tmp_path):
    path = tmp_path / "i.k"
    path.write_text("*NODE\n       1\n       2\n*SET_NODE_LIST\n        10\n"
                    "         1         2\n*RIGIDWALL_PLANAR_ID\n        33floor\n"
                    "        10\n       0.0       0.0       0.0       0.0       0.0       1.0\n"
                    "*BOUNDARY_SPC_NODE_ID\n         5fixed\n         1         0         1"
                    "         1         1\n         2         0         0         0         1\n"
                    "*BOUNDARY_SPC_SET\n        10         0         1\n")
    s = read_deck(path)
    rw = s.rigidwalls[0]
    assert (rw.id, rw.title, rw.nsid, rw.zh, rw.death, rw.rwksf) == (33, "floor", 10, 1.0, 1e20, 1.0)
    assert [(c.id, c.heading, c.nid) for c in s.spc_nodes] == [(5, "fixed", 1), (5, "fixed", 2)]
    nid, dof = s.spc_arrays()
    assert nid.tolist() == [1, 2]
    assert dof.tolist() == [[True, True, True], [True, False, True]]


def test_nend_and_negative_mass(tmp_path):
    path = tmp_path / "e.k"
    nodes = "".join(f"{i:8d}{0.1 * i:16.4f}\n" for i in range(1, 8))
    path.write_text("*SECTION_SPH\n         1\n*PART\np\n         1         1         1         1\n"
                    "*MAT_NULL\n         1    1000.0\n*EOS_MURNAGHAN\n         1       7.0     2.2E9\n"
                    f"*NODE\n{nodes}*ELEMENT_SPH\n       1       1          -0.001       5\n"
                    "       7       1             0.5\n*ELEMENT_SPH_VOLUME\n"
                    "       6       1           0.002\n")
    s = read_deck(path)
    p = s.particles()
    assert p.nid.tolist() == [1, 2, 3, 4, 5, 7, 6]
    assert p.mass.tolist() == pytest.approx([1.0] * 5 + [0.5, 2.0])
    assert s.sph_elements.mass[0] == -0.001
    assert s.sph_elements.where(6)[1] == 22 and s.sph_elements.where(3)[1] == 19


def test_set_lists(tmp_path):
    path = tmp_path / "s.k"
    nodes = "".join(f"{i:8d}\n" for i in range(1, 21))
    path.write_text(f"*NODE\n{nodes}*SET_NODE_LIST_GENERATE_TITLE\nrange\n         1\n"
                    "         1         3        10        12\n        20        20\n"
                    "*SET_NODE_LIST\n         2\n         5         6\n         7\n"
                    "*SET_PART_LIST_GENERATE\n         3\n         1         2\n")
    s = DeckReader(str(path)).read()  # unvalidated: parts 1 and 2 do not exist
    assert s.node_set(1).tolist() == [1, 2, 3, 10, 11, 12, 20]
    assert s.node_sets[1].title == "range"
    assert s.node_sets[2].nodes.tolist() == [5, 6, 7]
    assert s.node_set(0).tolist() == list(range(1, 21))
    # LS-DYNA's set is the ids of the ranges that exist: parts 1 and 2 do not
    assert s.part_sets[3].ranges.tolist() == [[1, 2]] and s.part_set(3).tolist() == []


def test_i10(tmp_path):
    path = tmp_path / "i10.k"
    path.write_text("*KEYWORD I10=Y\n*NODE\n123456789012.0            3.0             4.0\n")
    s = read_deck(path)
    assert s.nodes.nid.tolist() == [1234567890]
    assert s.nodes.x.tolist() == [[12.0, 3.0, 4.0]]
    path.write_text("*NODE %\n1234567890             1.0\n*NODE\n       5             2.0\n")
    s = read_deck(path)
    assert s.nodes.nid.tolist() == [1234567890, 5]
    assert s.nodes.x[:, 0].tolist() == [1.0, 2.0]


MESH = """\
*CONTROL_SPH
                              {idim}
*SECTION_SPH
         1
*PART
box
         1         1         1         1
*MAT_NULL
         1    1000.0
*EOS_MURNAGHAN
         1       7.0     2.0e6
*NODE
      50
*DEFINE_SPH_MESH_BOX
       0.0       1.0       2.0       1.0       2.0       3.0
         1         2         4         3
"""


@pytest.mark.parametrize("idim", [3, 2])
def test_mesh_box(tmp_path, idim):
    path = tmp_path / "m.k"
    text = MESH.format(idim=idim)
    if idim == 2:
        # a 2D deck lies in the x-y plane: ZMIN 2.0 is refused, ZMIN 0 is the plane
        path.write_text(text)
        with pytest.raises(InputError, match="ZMIN 2: a 2D deck"):
            read_deck(path)
        text = text.replace("       2.0       1.0", "       0.0       1.0", 1)
    path.write_text(text)
    s = read_deck(path)
    p = s.particles()
    nz = 3 if idim == 3 else 1
    assert len(p) == 2 * 4 * nz
    assert p.nid.tolist() == list(range(51, 51 + 8 * nz))
    vol = 0.5 * 0.5 * (1.0 if idim == 3 else 1.0)
    assert p.mass == pytest.approx(np.full(len(p), 1000.0 * vol))
    assert p.x[0].tolist() == [0.25, 1.25, 2.5 if idim == 3 else 0.0]
    assert p.x[1].tolist()[0] == 0.75
    assert sorted(set(p.x[:, 2].tolist())) == ([2.5, 3.5, 4.5] if idim == 3 else [0.0])
    summary = scene_summary(s)
    assert summary["dimension"] == idim and summary["parts"][0]["particles"] == len(p)


def test_output_only_keywords_warn_once(tmp_path):
    path = tmp_path / "w.k"
    path.write_text("*KEYWORD\n*DATABASE_SPHOUT\n       1.0\n*CONTROL_CPU\n       0.0\n"
                    "*COMMENT\nanything at all\n*DATABASE_GLSTAT\n      0.01\n"
                    "*DATABASE_TRACER\n       1.0\n")
    s = read_deck(path)
    (w,) = [w for w in s.warnings if w.startswith("skipped")]
    assert any("*DATABASE_SPHOUT field DT: no *DATABASE_HISTORY_SPH" in x for x in s.warnings)
    assert f"*DATABASE_TRACER ({path}:10)" in w and f"*CONTROL_CPU ({path}:4)" in w
    # SPHOUT and GLSTAT are honoured, so not among the skipped
    assert "*COMMENT" in w and "GLSTAT" not in w and "SPHOUT" not in w
    assert s.glstat.dt == 0.01 and s.glstat.binary == 1


def test_user_h_directive_and_sph_user(tmp_path):
    path = tmp_path / "u.k"
    path.write_text("*SECTION_SPH_USER\n         1\n$ sphdyna: user_h = myhooks:h_of\n")
    s = read_deck(path)
    assert s.sections[1].user and s.user_h == "myhooks:h_of"
    assert s.deck_dir == str(tmp_path)


def test_defaults_and_zero_rules(tmp_path):
    path = tmp_path / "d.k"
    path.write_text("*CONTROL_SPH\n         0         0       0.0         0         0"
                    "\n         0         0         0         0         0         0         0"
                    "         0\n*CONTROL_TIMESTEP\n       0.0       0.0\n*SECTION_SPH\n"
                    "         1                                               0.0\n"
                    "*DEFINE_CURVE\n         1         0       0.0       0.0\n0.0,1.0\n"
                    "*CONTROL_BULK_VISCOSITY\n\n*LOAD_BODY_Z\n         1       0.0\n")
    s = read_deck(path)
    assert (s.sph.ncbs, s.sph.dt, s.sph.idim, s.sph.nmneigh, s.sph.isymp, s.sph.maxv) == \
        (1, 1e20, 3, 150, 100, 1e15)
    assert s.timestep.tssfac == 0.9
    assert s.sections[1].death == 1e20
    assert (s.curves[1].sfa, s.curves[1].sfo) == (1.0, 1.0)
    assert (s.bulk_viscosity.q1, s.bulk_viscosity.q2, s.bulk_viscosity.type) == (1.5, 0.06, 1)
    assert s.body_loads[0].sf == 1.0 and s.body_loads[0].dof == 2
    # absent controls are default instances
    assert read_deck(path).damping is None


def test_repeated_symmetry_planes_and_initial_velocity(tmp_path):
    path = tmp_path / "s.k"
    path.write_text("*BOUNDARY_SPH_SYMMETRY_PLANE\n0,0,0,1,0,0\n\n0,0,0,0,1,0\n"
                    "*INITIAL_VELOCITY\n\n5.,-1.,0.,0.,0.,100.\n*INITIAL_VELOCITY_NODE\n"
                    "         1       1.0       2.0       3.0\n*NODE\n       1\n")
    s = read_deck(path)
    assert [(p.vhx, p.vhy) for p in s.symmetry_planes] == [(1.0, 0.0), (0.0, 1.0)]
    iv = s.initial_velocities[0]
    assert (iv.nsid, iv.vx, iv.vy, iv.vzr) == (0, 5.0, -1.0, 100.0)
    assert s.initial_velocity_nodes.v.tolist() == [[1.0, 2.0, 3.0]]


def test_table_mixing_fast_and_slow_rows(tmp_path):
    """Rows that numpy converts and rows that need the careful parser end up in order."""
    rows = []
    want = []
    for i in range(1, 301):
        kind = i % 6
        v = i * 0.5
        if kind == 0:
            rows.append(f"{i},{v},{-v},1.0")
        elif kind == 1:
            rows.append(f"{i:8d}{v:16.3f}{-v:16.3f}{'1.0-0':>16}")
        elif kind == 2:
            rows.append(f"{i:8d}{v:16.3f}{-v:16.3f}{'&one':>16}")
        elif kind == 3:
            rows.append(f"{i:<8d}{v:<16.3f}{-v:<16.3f}1.0D0")
        elif kind == 4:
            rows.append("$ a comment in the table")
            rows.append("")
            rows.append(f"{i:8d}{v:16.3f}{-v:16.3f}{'1.0':>16}")
        else:
            rows.append(f"{i:8d}{v:16.3f}{-v:16.3f}{'1.':>16}        ")
        want.append([v, -v, 1.0])
    path = tmp_path / "t.k"
    path.write_text("*PARAMETER\n" + pairs(("Rone", "1.0")) + "\n*NODE\n" + "\n".join(rows) + "\n")
    s = read_deck(path)
    assert s.nodes.nid.tolist() == list(range(1, 301))
    assert s.nodes.x.tolist() == want
    text = path.read_text().splitlines()
    for i in (0, 3, 4, 299):
        assert text[s.nodes.line[i] - 1].split(",")[0].split()[0] == str(i + 1)


@pytest.mark.parametrize("field, value", [
    ("0       0.", 0.0), ("  1 000.0", 1000.0), ("  1.5 E3", 1500.0), ("    - 2.5", -2.5),
])
def test_blanks_inside_a_number_are_ignored(tmp_path, field, value):
    """LS-DYNA reads numeric fields with blanks ignored (Fortran BN): R16's d3hsp for a deck
    whose 11-wide DEATH spilled into START shows START `0       0.` read as 0.0."""
    path = tmp_path / "b.k"
    path.write_text("*SECTION_SPH\n         1       1.2       0.2       2.0       0.0       0.0"
                    f"{field:>10}\n*NODE\n       1{field:>16}\n")
    s = read_deck(path)
    assert s.sections[1].start == value
    assert s.nodes.x[0, 0] == value


def test_wide_value_is_cut_by_column(tmp_path):
    path = tmp_path / "w.k"
    path.write_text("*SECTION_SPH\n        10       1.2       1.0       1.0       0.0 1.00000E20"
                    "       0.0\n")
    sec = read_deck(path).sections[10]
    assert (sec.death, sec.start) == (100.0, 0.0)


@pytest.mark.parametrize("dflag, value, warned", [
    ("", 1.0, True), ("         1", 1.0, True), ("         2", 2.0, True),
    ("         4", 2.0, False), ("         5", 1.0, False),
])
def test_parameter_duplication(tmp_path, dflag, value, warned):
    path = tmp_path / "d.k"
    path.write_text(f"*PARAMETER_DUPLICATION\n{dflag}\n*PARAMETER\nR X              1.0\n"
                    "*PARAMETER\nR X              2.0\n*CONTROL_TERMINATION\n        &X\n")
    s = read_deck(path)
    assert s.termination.endtim == value and s.parameters["X"] == value
    assert any("parameter X is defined again" in w for w in s.warnings) == warned


def test_parameter_duplication_error(tmp_path):
    path = tmp_path / "d.k"
    body = "*PARAMETER\nR X              1.0\n*PARAMETER\nR X              2.0\n"
    for head in ("", "*PARAMETER_DUPLICATION\n         3\n"):
        path.write_text(head + body)
        with pytest.raises(InputError, match="defined twice") as info:
            read_deck(path)
        assert info.value.line == head.count("\n") + 4


def test_generated_ranges_stay_ranges(tmp_path):
    """A _GENERATE range is never expanded: 5..9999999999 costs nothing, and the set is the ids
    that exist (LS-DYNA ran its unit test with 1000001..1004800 over 25 nodes)."""
    path = tmp_path / "g.k"
    path.write_text("*SET_NODE_LIST_GENERATE\n         1\n         59999999999\n"
                    "*NODE\n       3\n       7\n  900000\n*SET_PART_LIST_GENERATE\n         2\n"
                    "         1     99999\n*PART\np\n         4         1         1\n"
                    "*SECTION_SPH\n         1\n*MAT_NULL\n         1    1000.0\n")
    s = DeckReader(str(path)).read()
    assert s.node_set(1).tolist() == [7, 900000]
    assert s.part_set(2).tolist() == [4]
    with pytest.raises(InputError, match="ends before it begins"):
        path.write_text("*SET_NODE_LIST_GENERATE\n         1\n         5         4\n")
        read_deck(path)


@pytest.mark.parametrize("text", ["1.0E101", "-2.0D120", "1.0+101", "&BIG"])
def test_reals_beyond_1e100_are_refused(tmp_path, text):
    """An expression may compute one (BIG = 1e120): refused where a field uses it."""
    path = tmp_path / "r.k"
    path.write_text(f"*PARAMETER_EXPRESSION\nR BIG     1.0E60*1.0E60\n*CONTROL_TERMINATION\n"
                    f"{text:>10}\n")
    with pytest.raises(InputError, match="beyond 1e[+]100 in magnitude") as info:
        read_deck(path)
    assert info.value.line == 4 and info.value.field == "ENDTIM"
    if text != "&BIG":
        path.write_text(f"*NODE\n       1{text:>16}\n")
        with pytest.raises(InputError, match="beyond 1e[+]100") as info:
            read_deck(path)
        assert info.value.line == 2 and info.value.field == "X"


@pytest.mark.parametrize("line, value", [
    ("$ sphdyna: artificial_stress = 0.3", 0.3),
    ("$ SPHDYNA: Artificial_Stress = &AS", 0.25),
    ("", 0.0),
])
def test_artificial_stress_directive(tmp_path, line, value):
    path = tmp_path / "a.k"
    path.write_text(f"*KEYWORD\n{line}\n*PARAMETER\nR AS            0.25\n")
    assert read_deck(path).artificial_stress == value


@pytest.mark.parametrize("text, match", [("1.5", "expected a factor in"),
                                         ("abc", "not a number"),
                                         ("&NOPE", "not defined")])
def test_artificial_stress_bad_values(tmp_path, text, match):
    path = tmp_path / "a.k"
    path.write_text(f"*KEYWORD\n$ sphdyna: artificial_stress = {text}\n")
    with pytest.raises(InputError, match=match) as info:
        read_deck(path)
    assert info.value.line == 2
