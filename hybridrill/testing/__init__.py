"""Property-based testing of friction laws and drillstring models: strategies and checks.

This package is public so that users can test their own slip laws and models the way hybridrill
tests its own (``tests/test_properties_friction.py``, ``tests/test_properties_hybrid.py``;
``docs/testing.md`` explains how). It needs :mod:`hypothesis` (``pip install
"hybridrill[test]"``). Import everything from here; the modules are:

* :mod:`~hybridrill.testing.models`: the bit of a slip law (:func:`bit_subsystem`, a law of
  one's own included), its static torque, the bit rig (:func:`bit_rig`, a bit on a pipe driven
  at a prescribed speed, which reaches every Karnopp edge) and cached drillstrings;
* :mod:`~hybridrill.testing.strategies`: :mod:`hypothesis` strategies of physically valid
  bits (:func:`bit_parameters`), bit states that hit the stick/slip boundaries
  ``|omega| = Dv`` and ``|Te| = Ts`` exactly and often (:func:`bit_states`), drillstrings
  (:func:`drillstring_models`) and bit rigs (:func:`rig_models`);
* :mod:`~hybridrill.testing.evaluate`: an automaton evaluated from its sympy expressions,
  independently of the compiler (:class:`ModeEvaluator`), and the bit at single states
  (:class:`FrictionModel`);
* :mod:`~hybridrill.testing.checks`: checks raising :class:`AssertionError` with a diagnosis,
  of a friction law at one state (all at once: :func:`check_karnopp`) and of a simulated run
  (:func:`check_declared_edges`, :func:`check_continuity`, :func:`check_reset_targets`,
  :func:`check_invariants_along`);
* :mod:`~hybridrill.testing.runs`: :func:`simulate_case`, a run inside a hypothesis test that
  discards the known simulator bug (:func:`missed_crossing`);
* :mod:`~hybridrill.testing.energy`: the energy balance of a drillstring run
  (:func:`drillstring_energy_balance`).
"""

from .checks import RESET_TOL as RESET_TOL  # documented data, not in __all__
from .checks import (
    check_continuity,
    check_declared_edges,
    check_edges_land_in_target,
    check_guard_directions,
    check_invariants_along,
    check_karnopp,
    check_mode_selection,
    check_reset_targets,
    check_slip_dissipates,
    check_stick,
    check_stick_transition_continuity,
    check_transition,
)
from .energy import EnergyBalance, drillstring_energy_balance
from .evaluate import FrictionModel, ModeEvaluator, evaluator, karnopp_mode
from .models import (
    BIT_MODES,
    DrillstringCase,
    bit_automaton,
    bit_rig,
    bit_subsystem,
    drillstring_automaton,
    prescribed_motion,
    rig_automaton,
    slip_law,
    static_torque,
)
from .runs import missed_crossing, simulate_case
from .strategies import APPLIED_KINDS as APPLIED_KINDS  # documented data, not in __all__
from .strategies import OMEGA_KINDS as OMEGA_KINDS
from .strategies import (
    bit_parameters,
    bit_states,
    bit_values,
    constant_law_parameters,
    drillstring_models,
    drillstring_parameters,
    rig_models,
    rig_parameters,
    stribeck_parameters,
)

__all__ = [
    "BIT_MODES",
    "slip_law",
    "bit_subsystem",
    "prescribed_motion",
    "bit_automaton",
    "stribeck_parameters",
    "constant_law_parameters",
    "bit_parameters",
    "bit_states",
    "bit_values",
    "static_torque",
    "drillstring_automaton",
    "drillstring_parameters",
    "drillstring_models",
    "DrillstringCase",
    "bit_rig",
    "rig_automaton",
    "rig_parameters",
    "rig_models",
    "simulate_case",
    "missed_crossing",
    "ModeEvaluator",
    "evaluator",
    "FrictionModel",
    "karnopp_mode",
    "check_mode_selection",
    "check_stick",
    "check_transition",
    "check_slip_dissipates",
    "check_stick_transition_continuity",
    "check_guard_directions",
    "check_edges_land_in_target",
    "check_karnopp",
    "check_declared_edges",
    "check_continuity",
    "check_reset_targets",
    "check_invariants_along",
    "EnergyBalance",
    "drillstring_energy_balance",
]
