"""opspace: Khatib's operational space framework, verified, from Python.

The C++ library's Model/Data API with numpy arrays in and out::

    import opspace
    model = opspace.Model.shipped("panda")
    r = model.compute(q, qdot)          # r.Lambda, r.mu, r.p, r.Jbar, r.N_T, ...
    B = model.compute_batch(Q)          # stacked arrays, C++ threads, the GIL released

Errors are Python exceptions carrying the C++ messages: opspace.BadInput (also a
ValueError) for bad input, opspace.ModelError for a URDF that cannot become a model,
opspace.Singular, opspace.Unsupported, opspace.IoError. See docs/python.md.
"""
from ._opspace import (  # noqa: F401  (the compiled module)
    AnalyticSingularities,
    ArmMount,
    AugmentedObjectReport,
    BadInput,
    BatchResult,
    Controller,
    Data,
    DynamicConsistencyReport,
    Error,
    IoError,
    JacobianSvd,
    JointPdController,
    MacroMini,
    Model,
    ModelError,
    MultiArm,
    OperationalPoint,
    OperationalSpaceController,
    OrientationRepresentation,
    ReducedInertiaCheck,
    RepresentationSingularity,
    Result,
    Simulation,
    Singular,
    SingularityFactor,
    SingularityFactors,
    TaskCoordinates,
    Trajectory,
    Unsupported,
    VirtualLinkage,
    analyze_jacobian,
    builtin_studies,
    check_dynamic_consistency,
    check_reduced_inertia,
    compute,
    effective_mass,
    internal_wrenches,
    minimum_effort_distribution,
    resolve_study_spec,
)
from ._runs import Run, ScenarioRun, load_run, run_study, simulate  # noqa: F401
from ._view import View, view, view_run  # noqa: F401

__version__ = "0.2.0"

__all__ = [
    "AnalyticSingularities", "ArmMount", "AugmentedObjectReport", "BadInput", "BatchResult", "Controller",
    "Data", "DynamicConsistencyReport", "Error", "IoError", "JacobianSvd", "JointPdController", "MacroMini",
    "Model", "ModelError", "MultiArm", "OperationalPoint", "OperationalSpaceController",
    "OrientationRepresentation", "ReducedInertiaCheck", "RepresentationSingularity", "Result", "Run",
    "ScenarioRun", "Simulation", "Singular", "SingularityFactor", "SingularityFactors", "TaskCoordinates", "Trajectory",
    "Unsupported", "VirtualLinkage", "analyze_jacobian", "builtin_studies", "check_dynamic_consistency",
    "check_reduced_inertia", "compute", "effective_mass", "internal_wrenches", "load_run",
    "minimum_effort_distribution", "resolve_study_spec", "run_study", "simulate", "View", "view", "view_run",
]
