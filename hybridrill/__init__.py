"""hybridrill: hybrid-automaton modelling of drillstring stick-slip oscillations.

The data path: model file -> automaton -> compiled functions -> simulation -> mode trace.

>>> from hybridrill import HybridAutomaton, Mode, Edge, simulate
"""

from .automaton import DIRECTIONS, Edge, HybridAutomaton, Mode
from .compile import CompiledAutomaton, compile_automaton
from .errors import (
    ChatteringError,
    ExpressionError,
    HybridrillError,
    ModelError,
    ModelFileError,
    SimulationStopped,
    SolverError,
    ZenoError,
)
from .result import Counters, Result, Trajectory
from .simulate import SimulationOptions, simulate
from .symbolic import t
from .trace import ModeTrace, Segment

__version__ = "0.1.0"

__all__ = [
    "DIRECTIONS",
    "Edge",
    "HybridAutomaton",
    "Mode",
    "CompiledAutomaton",
    "compile_automaton",
    "ChatteringError",
    "ExpressionError",
    "HybridrillError",
    "ModelError",
    "ModelFileError",
    "SimulationStopped",
    "SolverError",
    "ZenoError",
    "Counters",
    "Result",
    "Trajectory",
    "SimulationOptions",
    "simulate",
    "t",
    "ModeTrace",
    "Segment",
]
