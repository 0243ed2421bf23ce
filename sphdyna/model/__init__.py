"""The typed scene model: keyword dataclasses, Scene, cross-reference checks (numpy only)."""

from .errors import InputError
from .keywords import (
    ControlBulkViscosity, ControlSPH, ControlTermination, ControlTimestep, DampingGlobal,
    DatabaseBinaryD3plot, DatabaseGlstat, DefineBox, DefineCurve, DefineSphMeshBox,
    EosGruneisen, EosIdealGas, EosLinearPolynomial, EosMurnaghan, InitialVelocity,
    InitialVelocityGeneration,
    InitialVelocityNodes, LoadBody, MatElastic, MatElasticPlasticHydro,
    MatIsotropicElasticPlastic, MatJohnsonCook, MatNull, MatPiecewiseLinearPlasticity,
    MatPlasticKinematic, Nodes, NodeSet, Part, PartSet, RigidwallPlanar, SectionSPH,
    SpcNode, SpcSet, SphElements, SymmetryPlane,
)
from .scene import Particles, Scene
from .summary import scene_summary
from .validate import validate

__all__ = [
    "Scene", "InputError", "Particles", "validate", "scene_summary",
    "ControlTermination", "ControlTimestep", "ControlSPH", "ControlBulkViscosity",
    "SectionSPH", "Part", "MatNull", "MatElastic", "MatPlasticKinematic",
    "MatElasticPlasticHydro", "MatIsotropicElasticPlastic", "MatPiecewiseLinearPlasticity",
    "MatJohnsonCook",
    "EosLinearPolynomial", "EosGruneisen", "EosMurnaghan",
    "EosIdealGas", "Nodes", "SphElements", "DefineSphMeshBox", "DefineCurve", "DefineBox",
    "LoadBody", "DampingGlobal", "SymmetryPlane", "SpcNode", "SpcSet", "NodeSet", "PartSet",
    "RigidwallPlanar", "InitialVelocity", "InitialVelocityGeneration", "InitialVelocityNodes",
    "DatabaseBinaryD3plot",
    "DatabaseGlstat",
]
