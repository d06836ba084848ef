"""movosc runtime: model, time grid, assembly from the generated kernels, Newmark, results, CLI.

    >>> from movosc.runtime import Scenario, simulate
    >>> result = simulate(Scenario.paper_example(), formulation="absolute")
    >>> result.summary()["u_mid_max"]

Imports NumPy and CasADi only (never SymPy).
"""

from .model import Analysis, Beam, Oscillator, Scenario, TimeLaw
from .results import Result
from .simulate import simulate
from .sweep import sweep  # the function; the module stays importable as movosc.runtime.sweep
from .transform import to_absolute, to_relative
from .validation import ScenarioError, ScenarioWarning

__all__ = ["Analysis", "Beam", "Oscillator", "Result", "Scenario", "ScenarioError", "ScenarioWarning",
           "TimeLaw", "simulate", "sweep", "to_absolute", "to_relative"]
