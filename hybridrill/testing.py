"""Property-based testing of friction laws and drillstring models: strategies and checks.

This module is public so that users can test their own slip laws and models the way hybridrill
tests its own (``tests/test_properties_friction.py``, ``tests/test_properties_hybrid.py``;
``docs/testing.md`` explains how). It needs :mod:`hypothesis` (``pip install
"hybridrill[test]"``).

**Strategies** (:mod:`hypothesis` search strategies) of physically valid inputs:

* :func:`bit_parameters` (:func:`stribeck_parameters`, :func:`constant_law_parameters`, or a
  law of one's own), the parameters of a bit: positive inertia, ``0 < mu_cb < mu_sb`` (or a
  Coulomb level below the static torque), ``Dv > 0``;
* :func:`bit_states`, a state of the bit and its inputs (speed, string and absorber torques,
  weight on bit), with the stick/slip boundaries ``|omega| = Dv`` and ``|Te| = Ts`` hit
  exactly often;
* :func:`drillstring_parameters` and :func:`drillstring_models`, whole drillstrings
  (:func:`hybridrill.components.drillstring`) with parameter values for a run;
* :func:`rig_parameters` and :func:`rig_models`, a bit on a pipe driven at a prescribed speed
  (:func:`bit_rig`), which reaches every Karnopp edge, backward motion included.

**Evaluation** of an automaton from its sympy expressions, independent of the compiler:
:class:`ModeEvaluator` (flows, outputs, guards, resets, invariants exactly or with a tolerance)
and :class:`FrictionModel` (the bit: applied torque, static torque, friction torque, the mode a
state satisfies).

**Checks**, each raising :class:`AssertionError` with a diagnosis: of a friction law at one
state (:func:`check_mode_selection`, :func:`check_stick`, :func:`check_transition`,
:func:`check_slip_dissipates`, :func:`check_stick_transition_continuity`,
:func:`check_guard_directions`, :func:`check_edges_land_in_target`, or all at once with
:func:`check_karnopp`), and of a simulated run (:func:`check_declared_edges`,
:func:`check_continuity`, :func:`check_reset_targets`, :func:`check_invariants_along`), with
the energy balance of a drillstring run (:func:`drillstring_energy_balance`).
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from sympy.core.relational import Relational

try:
    from hypothesis import strategies as st
except ImportError as exc:  # pragma: no cover
    raise ImportError(
        "hybridrill.testing needs hypothesis; install it with pip install 'hybridrill[test]'"
    ) from exc

from .automaton import Automaton, HybridAutomaton, Mode
from .components import bit, constant_wob, drillstring, pipe
from .graph import FlatAutomaton, PortGraph
from .modes.friction import SLIP_LAWS, SlipLaw, karnopp
from .ports import Subsystem, inputs, outputs
from .result import Result
from .signals import signals
from .simulate import simulate

__all__ = [
    "BIT_MODES",
    "slip_law",
    "bit_subsystem",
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

BIT_MODES = ("stick", "transition", "slip")
"""The Karnopp modes of a bit."""

RESET_TOL = 1e-6
"""Default relative tolerance of :func:`check_reset_targets` and
:func:`check_edges_land_in_target`: the reset ``omega := 0`` changes the applied torque
``Te = string + absorber - cb*omega`` by ``cb*Dv``, which the strategies keep below ``1e-6``."""


# -- slip laws and the bit ---------------------------------------------------------------------
def slip_law(law: str | SlipLaw) -> SlipLaw:
    """The :class:`~hybridrill.modes.friction.SlipLaw` named ``law`` (or ``law`` itself).

    Parameters
    ----------
    law : str or SlipLaw
        A name in :data:`~hybridrill.modes.friction.SLIP_LAWS` or a law object.

    Returns
    -------
    SlipLaw
    """
    if isinstance(law, SlipLaw):
        return law
    if law not in SLIP_LAWS:
        raise ValueError(f"unknown slip law {law!r}; expected one of: {', '.join(SLIP_LAWS)}")
    return SLIP_LAWS[law]


def bit_subsystem(law: str | SlipLaw = "stribeck") -> Subsystem:
    """A bit with Karnopp friction and the slip law ``law``.

    For a shipped law (a name) this is :func:`hybridrill.components.bit`; for a
    :class:`~hybridrill.modes.friction.SlipLaw` object of one's own it is built the same way
    (the :func:`~hybridrill.modes.friction.karnopp` family with the law's slip and static
    torques), with the same states, parameters ``Jb``, ``cb``, ``Dv`` plus the law's, inputs
    ``string``, ``absorber``, ``wob`` and outputs ``angle``, ``speed``, ``T_f``, ``T_b``.

    Parameters
    ----------
    law : str or SlipLaw

    Returns
    -------
    Subsystem
    """
    if isinstance(law, str):
        return bit(law)
    phi, omega, string, absorber, wob = sp.symbols("phi omega string absorber wob")
    parameters = {"Jb": 0.0318, "cb": 0.03, "Dv": 1e-6, **law.parameters}
    p = {name: sp.Symbol(name) for name in parameters}
    applied = string + absorber - p["cb"] * omega
    family = karnopp(
        omega, applied, law.static_torque(wob, p), law.slip_torque(omega, wob, p), p["Dv"]
    )
    modes = [
        Mode(
            name,
            {"phi": omega, "omega": (applied - friction) / p["Jb"]},
            family.invariants[name],
            {"T_f": friction, "T_b": p["cb"] * omega + friction},
        )
        for name, friction in family.values.items()
    ]
    automaton = HybridAutomaton(
        ["phi", "omega"],
        modes,
        family.edges,
        parameters=parameters,
        initial_mode=family.initial,
        inputs=["string", "absorber", "wob"],
        outputs={"angle": phi, "speed": omega, "T_f": None, "T_b": None},
        name="bit",
    )
    ports = [
        *inputs(string="torque", absorber=("torque", 0.0), wob="force"),
        *outputs(angle="angle", speed="speed", T_f="torque", T_b="torque"),
    ]
    return Subsystem(automaton, ports, type_name="bit", description=f"bit, {law.name} law")


def bit_automaton(law: str | SlipLaw = "stribeck") -> HybridAutomaton:
    """The (open) automaton of :func:`bit_subsystem` ``(law)``."""
    return bit_subsystem(law).automaton


# -- strategies: parameters --------------------------------------------------------------------
def _between(low: float, high: float, log: bool = False) -> st.SearchStrategy[float]:
    """Finite floats in ``[low, high]``, uniform or log-uniform."""
    if log:
        return st.floats(math.log(low), math.log(high)).map(
            lambda v: min(max(math.exp(v), low), high)
        )
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


def _common_bit_parameters() -> st.SearchStrategy[dict[str, float]]:
    """``Jb > 0``, ``cb >= 0``, ``Dv > 0`` with ``cb*Dv <= 1e-6`` (see :data:`RESET_TOL`)."""
    return st.fixed_dictionaries(
        {
            "Jb": _between(0.005, 0.2, log=True),
            "cb": st.one_of(st.just(0.0), _between(1e-4, 0.1, log=True)),
            "Dv": _between(1e-8, 1e-5, log=True),
        }
    )


@st.composite
def stribeck_parameters(draw, static: tuple[float, float] = (0.5, 20.0)) -> dict[str, float]:
    """Parameters of a bit with the Stribeck law (:class:`~hybridrill.modes.friction.Stribeck`).

    Parameters
    ----------
    static : (float, float)
        Range of ``Rb*mu_sb``, the static torque per unit weight on bit.

    Returns
    -------
    strategy of dict
        ``Jb``, ``cb``, ``Dv``, ``Rb``, ``mu_sb``, ``mu_cb``, ``gamma_b``, all positive (``cb``
        may be 0), with ``0 < mu_cb < mu_sb`` (the ratio ``mu_sb/mu_cb`` between 1.05 and 3).
    """
    values = draw(_common_bit_parameters())
    mu_cb = draw(_between(0.05, 0.8))
    mu_sb = mu_cb * draw(_between(1.05, 3.0))
    per_wob = draw(_between(*static, log=True))
    values.update(
        Rb=per_wob / mu_sb, mu_sb=mu_sb, mu_cb=mu_cb, gamma_b=draw(_between(0.05, 5.0, log=True))
    )
    return values


@st.composite
def constant_law_parameters(
    draw, max_wob: float = 5.0, static: tuple[float, float] = (0.5, 20.0)
) -> dict[str, float]:
    """Parameters of a bit with the constant-coefficient law
    (:class:`~hybridrill.modes.friction.ConstantCoefficient`).

    Parameters
    ----------
    max_wob : float
        The largest weight on bit the bit will see: the Coulomb level ``mu_b*Rb*Wob/2`` stays
        below the static torque ``Tsb`` (between 30 % and 95 % of it) up to this weight.
    static : (float, float)
        Range of ``Tsb``.

    Returns
    -------
    strategy of dict
        ``Jb``, ``cb``, ``Dv``, ``mu_b``, ``Rb``, ``Tsb``.
    """
    values = draw(_common_bit_parameters())
    Tsb = draw(_between(*static, log=True))
    ratio = draw(_between(0.3, 0.95))
    mu_b = draw(_between(0.2, 2.0))
    values.update(mu_b=mu_b, Rb=2 * ratio * Tsb / (mu_b * max_wob), Tsb=Tsb)
    return values


def bit_parameters(
    law: str | SlipLaw = "stribeck", max_wob: float = 5.0, static: tuple[float, float] = (0.5, 20.0)
) -> st.SearchStrategy[dict[str, float]]:
    """Physically valid parameters of a bit with slip law ``law``.

    Parameters
    ----------
    law : str or SlipLaw
        ``"stribeck"`` (:func:`stribeck_parameters`), ``"constant"``
        (:func:`constant_law_parameters`), or a law of one's own: then ``Jb``, ``cb``, ``Dv``
        as for the shipped laws and each of the law's parameters between half and twice its
        default (write a strategy of your own if the law's parameters are constrained).
    max_wob : float
        The largest weight on bit (for the constant law's Coulomb level).
    static : (float, float)
        Range of the static torque per unit weight (Stribeck) or of ``Tsb`` (constant).

    Returns
    -------
    strategy of dict
    """
    if isinstance(law, str):
        if law == "stribeck":
            return stribeck_parameters(static)
        if law == "constant":
            return constant_law_parameters(max_wob, static)
        law = slip_law(law)
    own = {
        name: _between(0.5 * default, 2 * default) if default > 0 else st.just(default)
        for name, default in law.parameters.items()
    }
    return st.tuples(_common_bit_parameters(), st.fixed_dictionaries(own)).map(
        lambda pair: {**pair[0], **pair[1]}
    )


# -- strategies: states ------------------------------------------------------------------------
OMEGA_KINDS = ("rest", "band", "edge", "slip")
"""Kinds of bit speed drawn by :func:`bit_states`: ``0``, strictly inside the band, exactly
``±Dv``, outside the band."""
APPLIED_KINDS = ("zero", "inside", "edge", "beyond")
"""Kinds of applied torque drawn by :func:`bit_states`: ``0``, ``|Te| < Ts``, ``|Te| = Ts``,
``|Te| > Ts``."""


@st.composite
def bit_states(
    draw,
    parameters: Mapping[str, float],
    law: str | SlipLaw = "stribeck",
    *,
    omega: str | None = None,
    applied: str | None = None,
    wob: tuple[float, float] = (0.05, 5.0),
    max_speed: float = 50.0,
) -> dict[str, float]:
    """A state of a bit and its inputs.

    Parameters
    ----------
    parameters : mapping
        The bit's parameters (from :func:`bit_parameters`).
    law : str or SlipLaw
        The slip law (for the static torque ``Ts``).
    omega : {"rest", "band", "edge", "slip"}, optional
        The kind of speed (:data:`OMEGA_KINDS`); any if not given.
    applied : {"zero", "inside", "edge", "beyond"}, optional
        The kind of applied torque ``Te`` relative to ``Ts`` (:data:`APPLIED_KINDS`); any if
        not given.
    wob : (float, float)
        Range of the weight on bit (positive).
    max_speed : float
        Largest ``|omega|``.

    Returns
    -------
    strategy of dict
        ``phi``, ``omega``, ``string``, ``absorber``, ``wob``. The applied torque is
        ``Te = string + absorber - cb*omega``; for ``applied="edge"`` and ``absorber = 0``,
        ``omega = 0`` it equals ``±Ts`` exactly (otherwise to rounding).
    """
    W = draw(_between(*wob, log=True))
    Dv, cb = parameters["Dv"], parameters["cb"]
    Ts = static_torque(law, parameters, W)
    sign = draw(st.sampled_from([1.0, -1.0]))
    kind = omega or draw(st.sampled_from(OMEGA_KINDS))
    if kind == "rest":
        w = 0.0
    elif kind == "band":
        w = sign * Dv * draw(st.floats(0.0, 1.0, exclude_min=True, exclude_max=True))
    elif kind == "edge":
        w = sign * Dv
    else:
        w = sign * draw(_between(Dv * (1 + 1e-9), max_speed, log=True))
    kind = applied or draw(st.sampled_from(APPLIED_KINDS))
    sign = draw(st.sampled_from([1.0, -1.0]))
    if kind == "zero":
        Te = 0.0
    elif kind == "inside":
        Te = sign * Ts * draw(st.floats(0.0, 1.0, exclude_max=True))
    elif kind == "edge":
        Te = sign * Ts
    else:
        Te = sign * Ts * (1 + draw(_between(1e-9, 10.0, log=True)))
    absorber = draw(st.one_of(st.just(0.0), _between(-Ts, Ts)))
    return {
        "phi": 0.0,
        "omega": w,
        "string": Te - absorber + cb * w,
        "absorber": absorber,
        "wob": W,
    }


@st.composite
def bit_values(
    draw,
    law: str | SlipLaw = "stribeck",
    *,
    omega: str | None = None,
    applied: str | None = None,
    parameters: st.SearchStrategy[dict[str, float]] | None = None,
) -> dict[str, float]:
    """Parameters and a state of a bit in one dict: :func:`bit_parameters` ``(law)`` (or
    ``parameters``) merged with :func:`bit_states`; what :class:`FrictionModel` and the
    ``check_*`` functions take.

    Parameters
    ----------
    law : str or SlipLaw
    omega, applied : str, optional
        Kinds of speed and applied torque, as for :func:`bit_states`.
    parameters : strategy of dict, optional
        A strategy of the bit's parameters to use instead of :func:`bit_parameters`.

    Returns
    -------
    strategy of dict
    """
    values = draw(parameters if parameters is not None else bit_parameters(law))
    values.update(draw(bit_states(values, law, omega=omega, applied=applied)))
    return values


_STATIC: dict[int, tuple[SlipLaw, Callable, tuple[str, ...]]] = {}


def _static_function(law: SlipLaw) -> tuple[Callable, tuple[str, ...]]:
    """``Ts(wob, *law parameters)`` as a function (cached per law object: laws hold a dict,
    so they are not hashable)."""
    if id(law) not in _STATIC:
        wob = sp.Symbol("wob")
        p = {name: sp.Symbol(name) for name in law.parameters}
        expr = law.static_torque(wob, p)
        _STATIC[id(law)] = (law, sp.lambdify([wob, *p.values()], expr, modules="math"), tuple(p))
    return _STATIC[id(law)][1:]


def static_torque(law: str | SlipLaw, parameters: Mapping[str, float], wob: float) -> float:
    """The static torque ``Ts`` of ``law`` under weight on bit ``wob``."""
    function, names = _static_function(slip_law(law))
    return float(function(wob, *(parameters[n] for n in names)))


# -- strategies: whole drillstrings ------------------------------------------------------------
@functools.cache
def drillstring_automaton(
    n: int = 2, law: str = "stribeck", wob: str = "constant"
) -> FlatAutomaton:
    """``drillstring(n, law=law, wob=wob).flatten()``, built once per arguments (so that its
    compiled form, cached per automaton, is reused across examples)."""
    return drillstring(n, law=law, wob=wob).flatten()


@st.composite
def drillstring_parameters(
    draw,
    n: int = 2,
    law: str = "stribeck",
    wob: str = "constant",
    *,
    shock: bool = False,
    feedback: bool = False,
) -> dict[str, float]:
    """Parameter values for ``drillstring(n, law=law, wob=wob).flatten()``.

    Every value is physical (positive inertias and stiffnesses, non-negative damping, valid
    friction); the ranges also keep the runs well posed: the top drive's torque limit ``umax``
    is at least 1.6 times the largest static torque of the bit, so the table is never stalled
    by the string, and the PID's derivative gain makes it start with a torque well above the
    table's Coulomb friction.

    Parameters
    ----------
    n : int
        Number of inertias (2 or more).
    law : {"stribeck", "constant"}
    wob : {"constant", "harmonic"}
    shock : bool
        Draw a shock sub (``ka``, ``ca`` > 0); else ``ka = ca = 0``.
    feedback : bool
        Draw a weight-on-bit feedback gain ``Kw > 0``; else ``Kw = 0``.

    Returns
    -------
    strategy of dict
        Keys of the flat automaton's parameters (``Omega``, ``Wob0``, ``k``, ...,
        ``table.Jr``, ``pid.Kp``, ``bit.Jb``, ...).
    """
    umax = draw(_between(15.0, 40.0))
    values = {
        "Omega": draw(_between(2.0, 20.0)),
        "Wob0": draw(_between(0.3, 2.0)) if wob == "constant" else draw(_between(5.0, 15.0)),
        "Kw": draw(_between(0.001, 0.05)) if feedback else 0.0,
        "ka": draw(_between(1e-4, 0.02)) if shock else 0.0,
        "ca": draw(_between(1e-4, 0.1)) if shock else 0.0,
        "k": draw(_between(0.03, 0.3, log=True)),
        "c": draw(_between(0.0, 0.01)),
        "table.Jr": draw(_between(0.2, 1.0)),
        "table.cr": draw(_between(0.02, 0.3)),
        "table.Tcr": draw(_between(0.0, 1.0)),
        "pid.Kp": draw(_between(1.0, 5.0)),
        "pid.Kd": draw(_between(5.0, 15.0)),
        "pid.Ki": draw(_between(1.0, 6.0)),
        "pid.umax": umax,
    }
    if n > 2:
        values["Jp"] = draw(_between(0.01, 0.1))
        for i in range(1, n - 1):
            values[f"node{i}.c"] = draw(st.one_of(st.just(0.0), _between(1e-4, 0.01)))
            values[f"node{i}.Tc"] = 0.0
    base = values["Wob0"]
    if wob == "harmonic":
        alpha = draw(_between(0.0, 0.5))
        values.update({"wob_base.alpha": alpha, "wob_base.ta": draw(_between(5.0, 40.0))})
        base *= 1 + alpha
    # the largest weight on bit: the base plus the feedback at a speed of 3*Omega
    max_wob = base + values["Kw"] * 3 * values["Omega"]
    if law == "constant":  # the range of Tsb itself
        static = (0.5, umax / 1.6)
    else:  # the range of the static torque per unit weight
        top = umax / 1.6 / max_wob
        static = (min(0.5, top / 2), top)
    bit_values = draw(bit_parameters(law, max_wob, static))
    values.update({f"bit.{k}": v for k, v in bit_values.items()})
    return values


@dataclass(frozen=True)
class DrillstringCase:
    """A drillstring model and parameter values for one run (from :func:`drillstring_models`).

    Attributes
    ----------
    n : int
    law, wob : str
    automaton : FlatAutomaton
    parameters : dict
    t_end : float
    """

    n: int
    law: str
    wob: str
    automaton: FlatAutomaton
    parameters: Mapping[str, float]
    t_end: float

    def simulate(self, **settings) -> Result:
        """Run the case from rest to ``t_end`` (settings as for :func:`hybridrill.simulate`)."""
        return simulate(self.automaton, self.t_end, parameters=dict(self.parameters), **settings)

    def __repr__(self) -> str:
        return (
            f"DrillstringCase(n={self.n}, law={self.law!r}, wob={self.wob!r}, "
            f"t_end={self.t_end}, parameters={dict(self.parameters)!r})"
        )


@st.composite
def drillstring_models(
    draw,
    sizes: Sequence[int] = (2, 3),
    laws: Sequence[str] = tuple(SLIP_LAWS),
    wobs: Sequence[str] = ("constant", "harmonic"),
    *,
    shock: bool | None = False,
    feedback: bool | None = False,
    t_end: float | tuple[float, float] = 20.0,
) -> DrillstringCase:
    """Whole drillstring models with parameters for a run.

    Parameters
    ----------
    sizes : sequence of int
        Numbers of inertias to choose from.
    laws : sequence of str
        Slip laws to choose from.
    wobs : sequence of str
        Weight-on-bit sources to choose from (``"constant"``, ``"harmonic"``).
    shock, feedback : bool or None
        With or without a shock sub / weight-on-bit feedback; ``None``: either.
    t_end : float or (float, float)
        The end time, or a range to draw it from.

    Returns
    -------
    strategy of DrillstringCase
    """
    n = draw(st.sampled_from(list(sizes)))
    law = draw(st.sampled_from(list(laws)))
    wob = draw(st.sampled_from(list(wobs)))
    shock = draw(st.booleans()) if shock is None else shock
    feedback = draw(st.booleans()) if feedback is None else feedback
    values = draw(drillstring_parameters(n, law, wob, shock=shock, feedback=feedback))
    end = t_end if isinstance(t_end, (int, float)) else draw(_between(*t_end))
    return DrillstringCase(n, law, wob, drillstring_automaton(n, law, wob), values, float(end))


# -- a bit on a pipe, driven at a prescribed speed ---------------------------------------------
def _prescribed_top() -> Subsystem:
    automaton = HybridAutomaton(
        [],
        [Mode("run", {})],
        parameters={"Omega": 1.0, "phi0": 0.0},
        outputs={"angle": "Omega*t + phi0", "speed": "Omega"},
        name="top",
    )
    return Subsystem(automaton, outputs(angle="angle", speed="speed"), type_name="top")


def bit_rig(law: str | SlipLaw = "stribeck") -> PortGraph:
    """A bit (:func:`bit_subsystem` ``(law)``) on a pipe whose top turns at a prescribed speed.

    The top angle is ``Omega*t + phi0`` (``phi0`` an initial twist of the pipe, which may be
    negative), the weight on bit the constant ``Wob0``. Components ``top``, ``pipe``, ``bit``,
    ``wob``; model-level parameters ``Omega``, ``phi0``, ``Wob0``. With a large negative twist
    and a fast top the bit turns backwards and comes back into its band with ``|Te| > Ts``,
    so every Karnopp edge is reached.

    Parameters
    ----------
    law : str or SlipLaw

    Returns
    -------
    PortGraph
    """
    graph = PortGraph({"Omega": 5.0, "phi0": 0.0, "Wob0": 1.0}, name="bit-rig")
    graph.add("top", _prescribed_top(), Omega="Omega", phi0="phi0")
    graph.add("pipe", pipe()).add("bit", bit_subsystem(law)).add("wob", constant_wob(), Wob0="Wob0")
    for end, node in (("top", "top"), ("bottom", "bit")):
        graph.connect(f"{node}.angle", f"pipe.angle_{end}")
        graph.connect(f"{node}.speed", f"pipe.speed_{end}")
    graph.connect("pipe.torque", "bit.string").connect("wob.force", "bit.wob")
    return graph


_RIGS: dict[object, tuple[object, FlatAutomaton]] = {}


def rig_automaton(law: str | SlipLaw = "stribeck") -> FlatAutomaton:
    """``bit_rig(law).flatten()``, built once per law (name or object)."""
    key = law if isinstance(law, str) else id(law)
    if key not in _RIGS:
        _RIGS[key] = (law, bit_rig(law).flatten())
    return _RIGS[key][1]


@st.composite
def rig_parameters(draw, law: str | SlipLaw = "stribeck", *, backward: bool | None = None):
    """Parameter values for :func:`rig_automaton` ``(law)``.

    Parameters
    ----------
    law : str or SlipLaw
    backward : bool or None
        With ``True`` an initial twist that turns the bit backwards first (``phi0 < 0``, up to
        six static torques' worth) and a fast top; with ``False`` ``phi0 = 0``; ``None``
        either.

    Returns
    -------
    strategy of dict
        ``Omega``, ``phi0``, ``Wob0``, ``pipe.k``, ``pipe.c`` and the bit's ``bit.*``.
    """
    W = draw(_between(0.3, 3.0))
    bit_values = draw(bit_parameters(law, W, (0.5, 10.0)))
    k = draw(_between(0.05, 2.0, log=True))
    Ts = static_torque(law, bit_values, W)
    backward = draw(st.booleans()) if backward is None else backward
    values = {
        "Omega": draw(_between(2.0, 40.0)) if backward else draw(_between(0.5, 20.0)),
        "phi0": -Ts / k * draw(_between(1.5, 6.0)) if backward else 0.0,
        "Wob0": W,
        "pipe.k": k,
        "pipe.c": draw(_between(0.0, 0.01)),
    }
    values.update({f"bit.{name}": value for name, value in bit_values.items()})
    return values


@st.composite
def rig_models(
    draw,
    laws: Sequence[str] = tuple(SLIP_LAWS),
    *,
    backward: bool | None = None,
    t_end: float = 10.0,
) -> DrillstringCase:
    """:func:`bit_rig` models with parameters for a run, as :class:`DrillstringCase` (``n`` is
    1: one inertia)."""
    law = draw(st.sampled_from(list(laws)))
    values = draw(rig_parameters(law, backward=backward))
    return DrillstringCase(1, law, "constant", rig_automaton(law), values, float(t_end))


# -- evaluating an automaton from its expressions ----------------------------------------------
def _magnitude(expr: sp.Expr) -> sp.Expr:
    terms = expr.args if isinstance(expr, sp.Add) else (expr,)
    return sp.Add(*(sp.Abs(term) for term in terms))


def _negate(cond: sp.Basic) -> sp.Basic:
    if isinstance(cond, sp.Not):
        return cond.args[0]
    if isinstance(cond, Relational):
        return cond.negated
    if isinstance(cond, sp.And):
        return sp.Or(*(_negate(a) for a in cond.args))
    if isinstance(cond, sp.Or):
        return sp.And(*(_negate(a) for a in cond.args))
    return sp.Not(cond)


class ModeEvaluator:
    """Numeric values of an automaton's modes and edges, from its sympy expressions.

    Independent of hybridrill's compiler (expressions are turned into functions with
    :func:`sympy.lambdify` and :mod:`math`), so that tests can check the compiled, simulated
    model against the model as written.

    Parameters
    ----------
    automaton : Automaton
        A :class:`~hybridrill.HybridAutomaton` (possibly open: its inputs are then values too)
        or a flat automaton of a port graph.

    Notes
    -----
    ``values`` arguments map names (``t``, states, parameters, inputs) to numbers; a missing
    ``t`` is 0, a missing parameter takes its default, a missing state its initial value.
    Conditions are evaluated exactly with ``tol=0``; with ``tol > 0`` every relation ``a < b``
    is relaxed to ``a - b <= tol*(1 + m(a) + m(b))`` (``m`` the sum of the absolute values of
    the top-level terms), after pushing negations down, as the simulator does.
    """

    def __init__(self, automaton: Automaton):
        self.automaton = automaton
        self.names = ("t", *automaton.states, *automaton.parameters, *automaton.inputs)
        self._symbols = [automaton.symbols[n] for n in self.names]
        self._functions: dict[sp.Basic, Callable] = {}
        self._conditions: dict[sp.Basic, Callable] = {}
        self._defaults = {"t": 0.0, **automaton.initial_state, **automaton.parameters}

    # -- arguments -----------------------------------------------------------------------------
    def arguments(self, values: Mapping[str, float]) -> tuple[float, ...]:
        """The argument vector of the generated functions, from ``values``."""
        merged = {**self._defaults, **values}
        try:
            return tuple(float(merged[n]) for n in self.names)
        except KeyError as missing:
            raise KeyError(f"no value for {missing}; needed: {', '.join(self.names)}") from None

    def state_values(self, t: float, x: Sequence[float], parameters: Mapping[str, float]) -> dict:
        """``values`` for time ``t``, state vector ``x`` and ``parameters``."""
        return {"t": t, **dict(zip(self.automaton.states, map(float, x))), **parameters}

    def function(self, expr: sp.Basic) -> Callable[..., float]:
        """``expr`` as a function of the argument vector (cached)."""
        expr = sp.sympify(expr)
        if expr not in self._functions:
            self._functions[expr] = sp.lambdify(self._symbols, expr, modules="math")
        return self._functions[expr]

    def value(self, expr: sp.Basic, values: Mapping[str, float]) -> float:
        """The value of ``expr`` at ``values``."""
        return float(self.function(expr)(*self.arguments(values)))

    def holds(self, condition: sp.Basic | None, values: Mapping[str, float], tol: float = 0.0):
        """Whether ``condition`` holds at ``values`` (exactly, or relaxed by ``tol``);
        ``None`` holds everywhere."""
        if condition is None:
            return True
        if condition not in self._conditions:
            self._conditions[condition] = self._compile(condition)
        return bool(self._conditions[condition](self.arguments(values), tol))

    def _compile(self, cond: sp.Basic) -> Callable[[tuple, float], bool]:
        if cond is sp.true:
            return lambda args, tol: True
        if cond is sp.false:
            return lambda args, tol: False
        if isinstance(cond, sp.Not):
            return self._compile(_negate(cond.args[0]))
        if isinstance(cond, (sp.And, sp.Or)):
            parts = [self._compile(a) for a in cond.args]
            combine = all if isinstance(cond, sp.And) else any
            return lambda args, tol: combine(part(args, tol) for part in parts)
        if isinstance(cond, Relational):
            lhs, rhs = self.function(cond.lhs), self.function(cond.rhs)
            size = self.function(_magnitude(cond.lhs) + _magnitude(cond.rhs))
            exact = {
                sp.StrictLessThan: lambda a, b: a < b,
                sp.LessThan: lambda a, b: a <= b,
                sp.StrictGreaterThan: lambda a, b: a > b,
                sp.GreaterThan: lambda a, b: a >= b,
            }
            below = isinstance(cond, (sp.StrictLessThan, sp.LessThan))
            compare = exact.get(type(cond))
            if compare is None:
                raise ValueError(f"relation {cond} is not supported")

            def relation(args, tol):
                a, b = float(lhs(*args)), float(rhs(*args))
                if tol == 0.0:
                    return compare(a, b)
                slack = tol * (1.0 + float(size(*args)))
                return a - b <= slack if below else a - b >= -slack

            return relation
        raise ValueError(f"cannot evaluate the condition {cond}")

    # -- modes and edges -----------------------------------------------------------------------
    def flow(self, mode: Hashable, values: Mapping[str, float]) -> dict[str, float]:
        """The flow of ``mode`` at ``values``, ``{state: derivative}``."""
        m = self.automaton.mode(mode)
        return {s: self.value(e, values) for s, e in m.flow.items()}

    def outputs(self, mode: Hashable, values: Mapping[str, float]) -> dict[str, float]:
        """The outputs of ``mode`` at ``values``."""
        m = self.automaton.mode(mode)
        return {o: self.value(e, values) for o, e in m.outputs.items()}

    def invariant(self, mode: Hashable, values: Mapping[str, float], tol: float = 0.0) -> bool:
        """Whether the invariant of ``mode`` holds at ``values``."""
        return self.holds(self.automaton.mode(mode).invariant, values, tol)

    def edge(self, mode: Hashable, label: str):
        """The edge labelled ``label`` that leaves ``mode``."""
        for edge in self.automaton.edges_from(mode):
            if edge.label == label:
                return edge
        known = ", ".join(e.label for e in self.automaton.edges_from(mode))
        raise KeyError(f"mode {mode!r} has no edge {label!r}; its edges: {known}")

    def reset(self, edge, values: Mapping[str, float]) -> dict[str, float]:
        """``values`` with the states named in ``edge.reset`` replaced (evaluated at the values
        before the reset)."""
        new = {s: self.value(e, values) for s, e in edge.reset.items()}
        return {**values, **new}


_EVALUATORS: weakref.WeakKeyDictionary[Automaton, ModeEvaluator] = weakref.WeakKeyDictionary()


def evaluator(automaton: Automaton) -> ModeEvaluator:
    """The :class:`ModeEvaluator` of ``automaton`` (one per automaton, cached)."""
    found = _EVALUATORS.get(automaton)
    if found is None:
        found = _EVALUATORS[automaton] = ModeEvaluator(automaton)
    return found


def karnopp_mode(speed: float, applied: float, static: float, band: float) -> str:
    """The Karnopp mode of eq. (3) (the table of :mod:`hybridrill.modes.friction`), written
    out independently of the automaton: ``slip`` if ``|speed| >= band``, else ``stick`` if
    ``|applied| <= static``, else ``transition``."""
    if abs(speed) >= band:
        return "slip"
    return "stick" if abs(applied) <= static else "transition"


class FrictionModel:
    """A bit with Karnopp friction, evaluated at single states (for friction-law tests).

    Parameters
    ----------
    law : str or SlipLaw
        The slip law; the automaton is :func:`bit_automaton` ``(law)``.
    automaton : HybridAutomaton, optional
        A bit automaton of the same structure (modes ``stick``, ``transition``, ``slip``;
        state ``omega``; inputs ``string``, ``absorber``, ``wob``; output ``T_f``) to use
        instead.

    Notes
    -----
    ``values`` arguments are :func:`bit_states` merged with :func:`bit_parameters`.
    """

    def __init__(self, law: str | SlipLaw = "stribeck", automaton: HybridAutomaton | None = None):
        self.law = slip_law(law)
        self.automaton = automaton if automaton is not None else bit_automaton(law)
        self.evaluator = ModeEvaluator(self.automaton)

    def applied(self, values: Mapping[str, float]) -> float:
        """``Te = string + absorber - cb*omega``."""
        return values["string"] + values["absorber"] - values["cb"] * values["omega"]

    def static(self, values: Mapping[str, float]) -> float:
        """The static torque ``Ts`` of the law at ``values["wob"]``."""
        return static_torque(self.law, values, values["wob"])

    def friction(self, mode: str, values: Mapping[str, float]) -> float:
        """The friction torque ``T_f`` of ``mode`` at ``values``."""
        return self.evaluator.value(self.automaton.mode(mode).outputs["T_f"], values)

    def acceleration(self, mode: str, values: Mapping[str, float]) -> float:
        """``omega'`` in ``mode`` at ``values``."""
        return self.evaluator.value(self.automaton.mode(mode).flow["omega"], values)

    def modes_holding(self, values: Mapping[str, float], tol: float = 0.0) -> list[str]:
        """The modes whose invariant holds at ``values``."""
        return [m for m in self.automaton.modes if self.evaluator.invariant(m, values, tol)]

    def expected_mode(self, values: Mapping[str, float]) -> str:
        """:func:`karnopp_mode` at ``values``."""
        return karnopp_mode(
            values["omega"], self.applied(values), self.static(values), values["Dv"]
        )

    def mode(self, values: Mapping[str, float]) -> str:
        """The one mode whose invariant holds at ``values`` (see
        :func:`check_mode_selection`)."""
        check_mode_selection(self, values)
        return self.modes_holding(values)[0]


# -- checks of a friction law at one state -----------------------------------------------------
def _state(values: Mapping[str, float]) -> str:
    shown = ("omega", "string", "absorber", "wob")
    return ", ".join(f"{k}={values[k]!r}" for k in shown if k in values)


def check_mode_selection(model: FrictionModel, values: Mapping[str, float]) -> None:
    """Mode selection is total and exclusive: exactly one mode's invariant holds (exactly, no
    tolerance), and it is the mode of eq. (3) (:func:`karnopp_mode`)."""
    holding = model.modes_holding(values)
    assert len(holding) == 1, f"modes holding at {_state(values)}: {holding} (expected one)"
    expected = model.expected_mode(values)
    assert holding[0] == expected, (
        f"at {_state(values)} the automaton selects {holding[0]!r}, eq. (3) gives {expected!r} "
        f"(Te = {model.applied(values)!r}, Ts = {model.static(values)!r})"
    )


def check_stick(model: FrictionModel, values: Mapping[str, float]) -> None:
    """In ``stick``: ``|Tf| <= Ts`` and the bit's acceleration is exactly zero."""
    if "stick" not in model.modes_holding(values):
        return
    Tf, Ts = model.friction("stick", values), model.static(values)
    assert abs(Tf) <= Ts, f"stick at {_state(values)}: |Tf| = {abs(Tf)!r} > Ts = {Ts!r}"
    a = model.acceleration("stick", values)
    assert a == 0.0, f"stick at {_state(values)}: omega' = {a!r}, not exactly 0"


def check_transition(model: FrictionModel, values: Mapping[str, float]) -> None:
    """In ``transition``: ``|Tf| = Ts`` with the sign of ``Te``."""
    if "transition" not in model.modes_holding(values):
        return
    Tf, Ts, Te = model.friction("transition", values), model.static(values), model.applied(values)
    assert math.isclose(abs(Tf), Ts, rel_tol=1e-12, abs_tol=0.0), (
        f"transition at {_state(values)}: |Tf| = {abs(Tf)!r}, Ts = {Ts!r}"
    )
    assert math.copysign(1.0, Tf) == math.copysign(1.0, Te), (
        f"transition at {_state(values)}: Tf = {Tf!r} and Te = {Te!r} differ in sign"
    )


def check_slip_dissipates(model: FrictionModel, values: Mapping[str, float]) -> None:
    """In ``slip``: ``Tf*omega > 0`` (friction takes energy out), for a positive weight."""
    if "slip" not in model.modes_holding(values):
        return
    Tf = model.friction("slip", values)
    assert Tf * values["omega"] > 0, (
        f"slip at {_state(values)}: Tf*omega = {Tf * values['omega']!r} is not positive"
    )


def check_stick_transition_continuity(model: FrictionModel, values: Mapping[str, float]) -> None:
    """``Tf`` is continuous across ``|Te| = Ts`` (stick/transition), for every law: at the
    state with the same weight, at rest, and ``Te = ±Ts`` exactly, both modes give ``±Ts``."""
    Ts = model.static(values)
    for sign in (1.0, -1.0):
        edge = {**values, "omega": 0.0, "absorber": 0.0, "string": sign * Ts}
        stick, transition = model.friction("stick", edge), model.friction("transition", edge)
        assert math.isclose(stick, transition, rel_tol=1e-12, abs_tol=0.0), (
            f"at Te = {sign * Ts!r}: Tf is {stick!r} in stick and {transition!r} in transition"
        )


def check_guard_directions(
    model: FrictionModel | ModeEvaluator, values: Mapping[str, float], tol: float = 1e-9
) -> None:
    """Every edge leaves its source mode: where the source's invariant holds, the guard is on
    the side opposite to its direction (``g <= 0`` for ``rising``, ``g >= 0`` for
    ``falling``), so the edge fires when the state leaves the mode. An ``either`` edge has no
    side and fails the check (no Karnopp or saturation edge is two-sided)."""
    ev = model.evaluator if isinstance(model, FrictionModel) else model
    a = ev.automaton
    modes = getattr(a, "modes", None) or [a.initial_mode]
    for mode in modes:
        if not ev.invariant(mode, values):
            continue
        for edge in a.edges_from(mode):
            g = ev.value(edge.guard, values)
            slack = tol * (1 + abs(ev.value(_magnitude(edge.guard), values)))
            assert edge.direction in ("rising", "falling"), (
                f"edge {edge.label!r} has direction {edge.direction!r}: it does not say which "
                "way the state leaves the mode"
            )
            inside = g <= slack if edge.direction == "rising" else g >= -slack
            assert inside, (
                f"edge {edge.label!r} ({edge.direction}): its guard is {g!r} at {_state(values)}, "
                f"inside mode {mode!r}: already past its surface"
            )


def check_edges_land_in_target(
    model: FrictionModel | ModeEvaluator, values: Mapping[str, float], tol: float = RESET_TOL
) -> None:
    """At a state on a guard surface, the edge that fires (condition true; highest priority,
    then first declared) lands, after its reset, in a state that satisfies its target's
    invariant (relaxed by ``tol``, see :data:`RESET_TOL`)."""
    ev = model.evaluator if isinstance(model, FrictionModel) else model
    a = ev.automaton
    for mode in a.modes:
        if not ev.invariant(mode, values, 1e-9):
            continue
        firing = []
        for i, edge in enumerate(a.edges_from(mode)):
            g = ev.value(edge.guard, values)
            if abs(g) > 1e-9 * (1 + abs(ev.value(_magnitude(edge.guard), values))):
                continue
            if ev.holds(edge.condition, values):
                firing.append((edge.priority, -i, edge))
        if not firing:
            continue
        edge = max(firing, key=lambda f: f[:2])[2]
        after = ev.reset(edge, values)
        assert ev.invariant(edge.target, after, tol), (
            f"edge {edge.label!r} from {_state(values)} lands at {_state(after)}, outside the "
            f"invariant of {edge.target!r}: {a.mode(edge.target).invariant}"
        )


def check_karnopp(model: FrictionModel, values: Mapping[str, float]) -> None:
    """All the law-independent checks of a Karnopp bit at one state."""
    for check in (
        check_mode_selection,
        check_stick,
        check_transition,
        check_slip_dissipates,
        check_stick_transition_continuity,
        check_guard_directions,
        check_edges_land_in_target,
    ):
        check(model, values)


# -- checks of a simulated run -----------------------------------------------------------------
def check_declared_edges(result: Result) -> None:
    """Every transition of the trace is along an edge the automaton declares from the mode it
    leaves, and enters that edge's target; in a port graph it changes exactly the mode of the
    edge's component, along an edge that component declares."""
    a = result.automaton
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        assert before.edge is not None, f"segment {before} ends without an edge"
        edges = {e.label: e for e in a.edges_from(before.mode)}
        assert before.edge in edges, (
            f"edge {before.edge!r} taken from {before.label} at t = {before.t_end!r}: not one "
            f"of the edges it declares ({', '.join(edges)})"
        )
        assert edges[before.edge].target == after.mode, (
            f"edge {before.edge!r} should enter {edges[before.edge].target!r}, the trace "
            f"continues in {after.mode!r}"
        )
        assert before.t_end == after.t_start, f"segments do not touch at {before.t_end!r}"
        if isinstance(a, FlatAutomaton):
            component, local = before.edge.split(".", 1)
            changed = [c for c in a.components if before.label[c] != after.label[c]]
            assert changed in ([component], []), (
                f"edge {before.edge!r} changed the modes of {changed}"
            )
            sub = a.graph.components[component].automaton
            declared = {e.label: e for e in sub.edges_from(before.label[component])}
            assert local in declared and declared[local].target == after.label[component], (
                f"{component} went {before.label[component]} -> {after.label[component]} by "
                f"{local!r}, which it does not declare"
            )
    assert trace[-1].edge is None, "the last segment ends with an edge"


def check_continuity(result: Result, rel: float = 1e-12) -> None:
    """The state is continuous across every event except where a reset says otherwise: at each
    edge, the states the reset does not name keep their values bit for bit, and those it names
    take the reset's value (within ``rel``); between consecutive pieces of the trajectory with
    no edge (restarts at surface crossings) nothing jumps; and each segment's recorded states
    are the dense trajectory's."""
    a = result.automaton
    ev = evaluator(a)
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        edge = ev.edge(before.mode, before.edge)
        for i, state in enumerate(a.states):
            if state not in edge.reset:
                assert before.x_end[i] == after.x_start[i], (
                    f"{state} jumps from {before.x_end[i]!r} to {after.x_start[i]!r} at "
                    f"t = {before.t_end!r} ({before.edge}, which does not reset it)"
                )
        values = ev.state_values(before.t_end, before.x_end, result.parameters)
        expected = ev.reset(edge, values)
        for state in edge.reset:
            i = a.states.index(state)
            assert math.isclose(after.x_start[i], expected[state], rel_tol=rel, abs_tol=1e-300), (
                f"{before.edge} at t = {before.t_end!r} sets {state} to {after.x_start[i]!r}, "
                f"its reset says {expected[state]!r}"
            )
    reset_times = {s.t_end for s in trace[:-1] if ev.edge(s.mode, s.edge).reset}
    pieces = result.trajectory.pieces
    for first, second in zip(pieces, pieces[1:]):
        if first.t_end in reset_times:
            continue
        assert np.array_equal(first.y[:, -1], second.y[:, 0]), (
            f"the trajectory jumps at t = {first.t_end!r} without a reset"
        )
    for segment in trace:
        if segment.t_end > segment.t_start:
            start = result.trajectory(segment.t_start)
            np.testing.assert_allclose(start, segment.x_start, rtol=1e-12, atol=1e-300)


def check_reset_targets(result: Result, tol: float = RESET_TOL) -> None:
    """After every edge with a reset, the state satisfies the target mode's invariant
    (relaxed by ``tol``), including targets that an entry cascade leaves at once."""
    a = result.automaton
    ev = evaluator(a)
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        edge = ev.edge(before.mode, before.edge)
        if not edge.reset:
            continue
        values = ev.state_values(after.t_start, after.x_start, result.parameters)
        assert ev.invariant(after.mode, values, tol), (
            f"after {before.edge} at t = {before.t_end!r} the state is outside the invariant "
            f"of {after.label}: {a.mode(after.mode).invariant}"
        )


def check_invariants_along(result: Result, samples: int = 50, tol: float = 1e-6) -> None:
    """The active mode's invariant holds (relaxed by ``tol``) at ``samples`` times inside every
    segment of positive duration: no guard was stepped over."""
    a = result.automaton
    ev = evaluator(a)
    for segment in result.trace:
        if segment.t_end <= segment.t_start:
            continue
        times = np.linspace(segment.t_start, segment.t_end, samples + 2)[1:-1]
        states = result.trajectory(times)
        for j, t in enumerate(times):
            values = ev.state_values(float(t), states[:, j], result.parameters)
            assert ev.invariant(segment.mode, values, tol), (
                f"at t = {t!r} the state is outside the invariant of {segment.label}: "
                f"{a.mode(segment.mode).invariant}"
            )


# -- the energy balance of a drillstring run ---------------------------------------------------
@dataclass(frozen=True)
class EnergyBalance:
    """The energy balance of a drillstring run (:func:`drillstring_energy_balance`).

    ``E_end - E_start = work_in - dissipated + jumps + residual``, with ``residual`` the error.

    Attributes
    ----------
    E_start, E_end : float
        Kinetic energy of the inertias plus spring energy of the pipe sections.
    work_in : float
        Work of the top drive ``∫ u*omega_r dt`` plus that of the shock sub on the bit
        ``∫ T_shock*omega_b dt``.
    dissipated : float
        ``∫ (cr*omega_r² + Tcr*|omega_r| + Σ c_s*Δω_s² + Σ (c_i*ω_i² + Tc_i*|ω_i|)
        + cb*omega_b² + T_f*omega_b) dt``.
    jumps : float
        Energy changes at resets (the bit's ``omega := 0`` on entering its band).
    n_resets : int
        Edges with a reset taken.
    scale : float
        ``∫|power terms| dt + |E_start| + |E_end|``, the size against which ``residual`` is
        judged.
    friction_work : float
        ``∫ T_f*omega_b dt`` alone.
    """

    E_start: float
    E_end: float
    work_in: float
    dissipated: float
    jumps: float
    n_resets: int
    scale: float
    friction_work: float
    terms: Mapping[str, float] = field(default_factory=dict)

    @property
    def residual(self) -> float:
        """``E_end - E_start - (work_in - dissipated + jumps)``."""
        return self.E_end - self.E_start - (self.work_in - self.dissipated + self.jumps)

    @property
    def relative_residual(self) -> float:
        """``|residual| / scale``."""
        return abs(self.residual) / self.scale if self.scale else abs(self.residual)


def _inertias(a: FlatAutomaton) -> list[str]:
    return ["table", *(c for c in a.components if c.startswith("node")), "bit"]


def _sections(a: FlatAutomaton) -> list[str]:
    return [c for c in a.components if c == "pipe" or (c.startswith("pipe") and c[4:].isdigit())]


def drillstring_energy_balance(result: Result, nodes: int = 6) -> EnergyBalance:
    """The energy balance of a run of :func:`hybridrill.components.drillstring` ``(n)``.

    Derivation (components.md): with ``J_i`` the inertias (``Jr``, ``Jp/(n-2)`` each,
    ``Jb``), ``k_s = k*(n-1)``, ``c_s = c*(n-1)`` each section's stiffness and damping,
    ``Δφ_s``, ``Δω_s`` its twist and twist rate, and
    ``E = Σ J_i*ω_i²/2 + Σ k_s*Δφ_s²/2``, the equations of motion give

        dE/dt = u*ω_r + T_shock*ω_b - cr*ω_r² - Tcr*|ω_r| - Σ c_s*Δω_s²
                - Σ (c_i*ω_i² + Tc_i*|ω_i|) - cb*ω_b² - T_f*ω_b

    where the shock sub's torque ``T_shock = ka*Δφ + ca*Δω`` acts on the bit only (eq. 12b),
    so it is work done on the bit, not a stored or dissipated term. The power terms are
    integrated with ``nodes``-point Gauss-Legendre quadrature on every solver step of the
    dense output (inside a step every term is smooth: kinks of ``|ω|`` and mode switches are
    events, which end steps). At an edge with a reset the energy jumps by
    ``E(x after) - E(x before)``: ``-Jb*ω_b²/2`` with ``|ω_b| = Dv`` for the Karnopp reset.

    Parameters
    ----------
    result : Result
        A completed run with dense output.
    nodes : int
        Gauss-Legendre nodes per step.

    Returns
    -------
    EnergyBalance
    """
    a = result.automaton
    p = result.parameters
    n = len(_inertias(a))
    index = {s: i for i, s in enumerate(a.states)}
    inertia = {"table": p["table.Jr"], "bit": p["bit.Jb"]}
    damping = {"table": (p["table.cr"], p["table.Tcr"]), "bit": (p["bit.cb"], 0.0)}
    for c in _inertias(a)[1:-1]:
        inertia[c] = p["Jp"] / (n - 2)
        damping[c] = (p[f"{c}.c"], p[f"{c}.Tc"])
    chain = _inertias(a)
    sections = list(zip(_sections(a), chain, chain[1:]))
    k_s, c_s = p["k"] * (n - 1), p["c"] * (n - 1)

    def energy_terms(x) -> list[float]:
        kinetic = [0.5 * J * x[index[f"{c}.omega"]] ** 2 for c, J in inertia.items()]
        spring = [
            0.5 * k_s * (x[index[f"{top}.phi"]] - x[index[f"{bottom}.phi"]]) ** 2
            for _, top, bottom in sections
        ]
        return kinetic + spring

    def energy(x) -> float:
        return sum(energy_terms(x))

    gauss, weights = np.polynomial.legendre.leggauss(nodes)
    times, w = [], []
    for piece in result.trajectory.pieces:
        a_, b_ = piece.t[:-1], piece.t[1:]
        half = (b_ - a_) / 2
        mid = (b_ + a_) / 2
        times.append((mid[:, None] + half[:, None] * gauss[None, :]).ravel())
        w.append((half[:, None] * weights[None, :]).ravel())
    times, w = np.concatenate(times), np.concatenate(w)
    sig = signals(result, ["pid.torque", "bit.T_f", "shock.torque"], times)
    x = result.trajectory(times)
    omega = {c: x[index[f"{c}.omega"]] for c in inertia}
    terms = {
        "top drive": sig["pid.torque"] * omega["table"],
        "shock sub": sig["shock.torque"] * omega["bit"],
        "friction": sig["bit.T_f"] * omega["bit"],
    }
    for c, (viscous, coulomb) in damping.items():
        terms[f"{c} damping"] = viscous * omega[c] ** 2 + coulomb * np.abs(omega[c])
    for name, top, bottom in sections:
        terms[f"{name} damping"] = c_s * (omega[top] - omega[bottom]) ** 2
    integral = {name: float(np.dot(w, values)) for name, values in terms.items()}
    absolute = sum(float(np.dot(w, np.abs(values))) for values in terms.values())
    work_in = integral["top drive"] + integral["shock sub"]
    dissipated = sum(v for k, v in integral.items() if k not in ("top drive", "shock sub"))
    jumps, resets = 0.0, 0
    ev = evaluator(a)
    trace = list(result.trace)
    for before, after in zip(trace, trace[1:]):
        if ev.edge(before.mode, before.edge).reset:
            resets += 1
            # term by term, so that the terms a reset leaves alone contribute exactly 0
            jumps += sum(
                a_ - b_ for a_, b_ in zip(energy_terms(after.x_start), energy_terms(before.x_end))
            )
    E0, E1 = energy(trace[0].x_start), energy(trace[-1].x_end)
    return EnergyBalance(
        E0,
        E1,
        work_in,
        dissipated,
        jumps,
        resets,
        absolute + abs(E0) + abs(E1),
        integral["friction"],
        integral,
    )


def _labels(edges: Iterable) -> list[str]:  # pragma: no cover - debugging aid
    return [e.label for e in edges]
