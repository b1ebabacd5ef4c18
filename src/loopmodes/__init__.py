"""loopmodes: reconfiguration analysis of single-loop mechanisms.

Public API (stable names)::

    mech = loopmodes.load("rrrrs-perpendicular", r=2)   # preset name or TOML path
    phi = loopmodes.qme_coefficients(mech, theta1)       # (..., 5): phi_0..phi_4
    sol = loopmodes.solve(mech, theta1)                  # any loop: every configuration
    found = loopmodes.find_modes(mech)                   # ModeAnalysis: modes, transitions
    local = loopmodes.local_mobility(mech, theta)        # LocalMobility at one configuration
"""

from loopmodes.lazy import lazy_exports

__all__ = [
    "AnalysisError",
    "GeneralBatch",
    "GeneralSolutions",
    "InputError",
    "LocalMobility",
    "LoopmodesError",
    "Mechanism",
    "ModeAnalysis",
    "Solutions",
    "find_modes",
    "find_vanishing",
    "load",
    "local_mobility",
    "loop_residual",
    "preset_names",
    "qme_coefficients",
    "solve",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "AnalysisError": "loopmodes.errors",
        "GeneralBatch": "loopmodes.analysis.solve",
        "GeneralSolutions": "loopmodes.analysis.solve",
        "InputError": "loopmodes.errors",
        "LocalMobility": "loopmodes.analysis.local",
        "LoopmodesError": "loopmodes.errors",
        "Mechanism": "loopmodes.model.mechanism",
        "ModeAnalysis": "loopmodes.analysis.result",
        "Solutions": "loopmodes.families.rrrrs.solver",
        "find_modes": "loopmodes.analysis.modes",
        "find_vanishing": "loopmodes.families.rrrrs.vanishing",
        "load": "loopmodes.model.mechfile",
        "local_mobility": "loopmodes.analysis.local",
        "loop_residual": "loopmodes.kinematics.forward",
        "preset_names": "loopmodes.model.sources",
        "qme_coefficients": "loopmodes.families.rrrrs.qme",
        "solve": "loopmodes.solving",
    },
)

__version__ = "0.1.0"
