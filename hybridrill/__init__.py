"""hybridrill: hybrid-automaton modelling of drillstring stick-slip oscillations.

The data path, one module per arrow::

    model file (io.modelfile) -> components and port graph (ports, graph)
        -> composed model (compose) -> kernels per component definition (kernels)
        -> simulation (engine, simulate) -> mode trace and trajectory (trace, result)
        -> analysis and plots (signals, analysis, plotting, paper)

>>> from hybridrill import HybridAutomaton, Mode, Edge, simulate
"""

from .automaton import DIRECTIONS, Automaton, Edge, HybridAutomaton, Mode
from .compose import Composition
from .errors import (
    ChatteringError,
    ExpressionError,
    HybridrillError,
    Interrupted,
    ModelError,
    ModelFileError,
    PortGraphError,
    RecordLimitError,
    SimulationStopped,
    SolverError,
    TimeLimitError,
    ZenoError,
)
from .graph import PortGraph
from .io.modelfile import load_model, loads_model
from .model import Model
from .ports import PORT_KINDS, Port, Subsystem
from .result import Counters, Result, Trajectory
from .signals import signals
from .simulate import SimulationOptions, simulate, simulate_many
from .symbolic import t
from .trace import ModeTrace, Visit

__version__ = "0.1.0"

__all__ = [
    "DIRECTIONS",
    "Automaton",
    "Edge",
    "HybridAutomaton",
    "Mode",
    "Composition",
    "ChatteringError",
    "ExpressionError",
    "HybridrillError",
    "ModelError",
    "ModelFileError",
    "PortGraphError",
    "SimulationStopped",
    "SolverError",
    "TimeLimitError",
    "RecordLimitError",
    "Interrupted",
    "ZenoError",
    "PortGraph",
    "load_model",
    "loads_model",
    "Model",
    "PORT_KINDS",
    "Port",
    "Subsystem",
    "Counters",
    "Result",
    "Trajectory",
    "signals",
    "SimulationOptions",
    "simulate",
    "simulate_many",
    "t",
    "ModeTrace",
    "Visit",
]
