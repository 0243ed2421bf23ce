"""The Scene API others code against: particles, curves, sets, constraints, validate."""

from __future__ import annotations

import ast
import pathlib

import numpy as np
import pytest

import sphdyna.model as model
from sphdyna.model import (
    ControlTermination, DatabaseBinaryD3plot, DefineCurve, DefineSphMeshBox, EosGruneisen,
    InputError, MatNull, Nodes, NodeSet, Part, Scene, SectionSPH, SpcNode, SpcSet,
    SphElements, scene_summary, validate,
)


def small_scene():
    s = Scene(source="x.k")
    s.sections[1] = SectionSPH(secid=1, loc=("x.k", 3))
    s.parts[1] = Part(pid=1, secid=1, mid=1, eosid=1, heading="w", loc=("x.k", 5))
    s.materials[1] = MatNull(mid=1, ro=1000.0, loc=("x.k", 8))
    s.eos[1] = EosGruneisen(eosid=1, c=1500.0, loc=("x.k", 10))
    s.nodes = Nodes(nid=np.array([10, 20, 30]), x=np.arange(9.0).reshape(3, 3),
                    tc=np.zeros(3, np.int64), rc=np.zeros(3, np.int64))
    s.sph_elements = SphElements(nid=np.array([30, 10]), pid=np.array([1, 1]),
                                 mass=np.array([2.0, -0.001]))
    s.mesh_boxes.append(DefineSphMeshBox(xmin=0, ymin=0, zmin=0, xlen=1, ylen=1, zlen=1,
                                         ipid=1, nx=2, ny=1, nz=1))
    return s


def test_particles_order_and_mass():
    s = small_scene()
    validate(s)
    p = s.particles()
    assert p.nid.tolist() == [30, 10, 31, 32]
    assert p.x[0].tolist() == [6.0, 7.0, 8.0] and p.x[1].tolist() == [0.0, 1.0, 2.0]
    assert p.mass.tolist() == pytest.approx([2.0, 1.0, 500.0, 500.0])
    assert p.x[2].tolist() == [0.25, 0.5, 0.5]
    assert s.part_mass_density(1) == 1000.0


def test_node_sets_and_spc():
    s = small_scene()
    s.node_sets[4] = NodeSet(sid=4, nodes=np.array([10, 20]))
    s.spc_nodes.append(SpcNode(nid=20, dofz=1))
    s.spc_sets.append(SpcSet(nsid=4, dofx=1))
    validate(s)
    assert s.node_set(0).tolist() == [10, 20, 30, 31, 32]
    nid, dof = s.spc_arrays()
    assert nid.tolist() == [10, 20]
    assert dof.tolist() == [[True, False, False], [True, False, True]]


def test_curve_scaling_and_extrapolation():
    c = DefineCurve(lcid=1, sfa=2.0, sfo=3.0, offa=1.0, offo=0.5,
                    a=np.array([0.0, 1.0]), o=np.array([0.0, 1.0]))
    # abscissa 2*(a+1) = [2, 4]; ordinate 3*(o+0.5) = [1.5, 4.5]
    assert c.value(3.0) == pytest.approx(3.0)
    assert c.value(0.0) == pytest.approx(1.5) and c.value(10.0) == pytest.approx(4.5)


def test_summary_and_output_interval():
    s = small_scene()
    s.termination = ControlTermination(endtim=2.0)
    s.d3plot = DatabaseBinaryD3plot(npltc=4)
    out = scene_summary(s)
    assert out["output_interval"] == 0.5 and out["end_time"] == 2.0
    assert out["parts"][0]["particles"] == 4 and out["parts"][0]["mass"] == pytest.approx(1003)


def test_validate_names_location():
    s = small_scene()
    s.sections[1].cslh = 0.5
    with pytest.raises(InputError) as info:
        validate(s)
    assert str(info.value).startswith("x.k:3: *SECTION_SPH field CSLH:")


def test_defaults_match_manual():
    s = Scene()
    assert s.sph.idim == 3 and s.sph.ncbs == 1 and s.timestep.tssfac == 0.9
    assert (s.bulk_viscosity.q1, s.bulk_viscosity.q2) == (1.5, 0.06)
    assert s.termination is None and len(s.nodes) == 0 and len(s.particles()) == 0


def test_api_names():
    for name in ("Scene", "InputError", "Particles", "validate", "ControlSPH", "Nodes",
                 "SphElements", "DefineSphMeshBox", "InitialVelocityNodes", "DatabaseGlstat"):
        assert hasattr(model, name)


def _imports(folder):
    for path in pathlib.Path(folder).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                yield from ((path, a.name) for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module:
                yield path, ("." * node.level) + node.module


def test_layering():
    root = pathlib.Path(model.__file__).parent.parent
    for path, mod in _imports(root / "model"):
        assert not mod.startswith(("numba", "sphdyna.deck", "sphdyna.engine", "..deck",
                                   "..engine")), (path, mod)
    for path, mod in _imports(root / "deck"):
        assert not mod.startswith(("numba", "sphdyna.engine", "..engine")), (path, mod)
