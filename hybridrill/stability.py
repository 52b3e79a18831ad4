"""Linear stability of steady slip, from the symbolic flows.

In steady slip every inertia of a drillstring turns at the reference speed ``Omega``: its angle
is ``Omega*t - e`` for a constant lag ``e``. Writing each angle that way makes the flow of the
slip mode autonomous in the lags, the speeds and the other states (the PID's integral); the
equilibrium of that flow is steady slip, and the eigenvalues of its Jacobian (by sympy) say
whether it is locally stable. Where the largest real part crosses zero as ``Omega`` changes is
the Hopf boundary ``Omega*(Wob)``.

Remember that stick-slip can coexist with a locally stable steady slip (the paper's Fig. 3.2 at
``Omega = 16``): a run from rest and the linear boundary answer different questions.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.optimize import brentq, fsolve

from .automaton import Automaton
from .errors import ModelError
from .symbolic import t as TIME

__all__ = ["SteadySlip", "steady_slip", "hopf_boundary", "bit_only_boundary"]


@dataclass(frozen=True)
class SteadySlip:
    """A steady-slip equilibrium and its linearisation.

    Attributes
    ----------
    mode : hashable
        The mode linearised.
    variables : tuple of str
        The autonomous coordinates: a lag ``e(X)`` for each angle ``X`` (``X = Omega*t - e``),
        then the other states.
    point : numpy.ndarray
        The equilibrium in those coordinates.
    jacobian : numpy.ndarray
    eigenvalues : numpy.ndarray
    """

    mode: Hashable
    variables: tuple[str, ...]
    point: np.ndarray
    jacobian: np.ndarray
    eigenvalues: np.ndarray

    @property
    def stable(self) -> bool:
        """Whether every eigenvalue has a negative real part."""
        return bool(np.max(self.eigenvalues.real) < 0)

    @property
    def growth(self) -> float:
        """The largest real part of the eigenvalues."""
        return float(np.max(self.eigenvalues.real))

    def value(self, name: str) -> float:
        """The equilibrium value of a coordinate."""
        return float(self.point[self.variables.index(name)])


def _slip_mode(automaton: Automaton, choices: Mapping[str, str]) -> Hashable:
    if getattr(automaton, "components", ("main",)) == ("main",):
        raise ModelError("steady-slip analysis needs a model of components (a port graph)")
    key = []
    for component in automaton.components:
        modes = list(automaton.graph.components[component].automaton.modes)
        key.append(choices.get(component, modes[0]))
    return tuple(key)


def steady_slip(
    automaton: Automaton,
    parameters: Mapping[str, float] | None = None,
    *,
    angles: Sequence[str] | None = None,
    reference: str = "Omega",
    modes: Mapping[str, str] | None = None,
) -> SteadySlip:
    """The steady-slip equilibrium of a drillstring model and its eigenvalues.

    Parameters
    ----------
    automaton : FlatAutomaton
        A flattened drillstring (e.g. ``load_model("examples/navarro2004.toml").automaton``).
    parameters : mapping, optional
        Parameter values overriding the defaults.
    angles : sequence of str, optional
        The angle states that turn at ``Omega`` (default: every state named ``*.phi``).
    reference : str
        The parameter of the reference speed.
    modes : mapping, optional
        The component modes to linearise (default: ``bit`` in ``slip``, ``pid`` in ``linear``,
        every other component in its first mode).

    Returns
    -------
    SteadySlip

    Raises
    ------
    ModelError
        If the flow does not become autonomous, or no equilibrium is found.
    """
    choices = {"bit": "slip", "pid": "linear", **(modes or {})}
    key = _slip_mode(automaton, choices)
    values = {**automaton.parameters, **(parameters or {})}
    symbols = automaton.symbols
    Omega = symbols[reference]
    angles = [s for s in automaton.states if s.endswith(".phi")] if angles is None else angles
    lags = {a: sp.Symbol(f"e({a})") for a in angles}
    shift = {symbols[a]: Omega * TIME - lags[a] for a in angles}
    flow = automaton.mode(key).flow
    others = [s for s in automaton.states if s not in lags]
    rates = [Omega - flow[a] for a in angles]  # e' = Omega - phi'
    rates += [flow[s] for s in others]
    rates = [sp.expand(r.xreplace(shift)) for r in rates]
    if any(r.has(TIME) for r in rates):
        raise ModelError(
            "the slip-mode flow still depends on t after writing the angles as Omega*t - e; "
            "steady slip is not an equilibrium of this model"
        )
    numbers = {symbols[n]: float(v) for n, v in values.items()}
    # steady slip turns at Omega: |omega| > 0, so the branches of sign/Abs in it are known
    rates = [_at_positive_speed(r.xreplace(numbers)) for r in rates]
    variables = [*lags.values(), *(symbols[s] for s in others)]
    jac = sp.Matrix(rates).jacobian(variables)
    J = sp.lambdify([variables], jac.tolist(), modules="math")
    point = _equilibrium(rates, lags, others, symbols, float(values[reference]))
    f = sp.lambdify([variables], rates, modules="math")
    if np.max(np.abs(f(point))) > 1e-8:
        raise ModelError("no steady-slip equilibrium found")
    matrix = np.array(J(point), dtype=float)
    names = (*(f"e({a})" for a in lags), *others)
    return SteadySlip(key, names, point, matrix, np.linalg.eigvals(matrix))


def _equilibrium(rates, lags, others, symbols, speed: float) -> np.ndarray:
    """Steady slip: every speed is ``speed``; solve the rest of the flow for the lags and the
    other states (exactly when it is linear in them, as for a spring-damper string and a PID)."""
    speeds = {symbols[s]: speed for s in others if s.endswith(".omega")}
    unknowns = [*lags.values(), *(symbols[s] for s in others if s not in _names(speeds))]
    equations = [r.xreplace(speeds) for r in rates[len(lags) :]]
    try:
        A, b = sp.linear_eq_to_matrix(equations, unknowns)
        solution = np.linalg.lstsq(np.array(A, float), np.array(b, float).ravel(), rcond=None)[0]
    except (sp.polys.polyerrors.PolynomialError, ValueError, TypeError):
        f = sp.lambdify([unknowns], equations, modules="math")
        solution, _, ok, message = fsolve(f, np.zeros(len(unknowns)), full_output=True)
        if ok != 1:
            raise ModelError(f"no steady-slip equilibrium found: {message}") from None
    values = dict(zip(unknowns, solution))
    values.update(speeds)
    return np.array([values[v] for v in [*lags.values(), *(symbols[s] for s in others)]])


def _names(symbols) -> set[str]:
    return {s.name for s in symbols}


def _at_positive_speed(expr: sp.Expr) -> sp.Expr:
    """Replace ``sign(.)`` and ``Abs(.)`` of arguments that are positive in steady slip."""
    replace = {}
    for node in expr.atoms(sp.sign, sp.Abs):
        arg = node.args[0]
        if arg.free_symbols and all(s.name.endswith(".omega") for s in arg.free_symbols):
            replace[node] = sp.Integer(1) if isinstance(node, sp.sign) else arg
    return expr.xreplace(replace)


def hopf_boundary(
    automaton: Automaton,
    wob: float,
    omega_range: tuple[float, float] = (0.5, 40.0),
    *,
    wob_parameter: str = "Wob0",
    parameters: Mapping[str, float] | None = None,
) -> float | None:
    """The reference speed ``Omega*`` at which steady slip loses stability, at weight on bit
    ``wob``: steady slip is unstable below it. ``None`` if stability does not change in
    ``omega_range``."""
    values = {**(parameters or {}), wob_parameter: wob}

    def growth(omega: float) -> float:
        return steady_slip(automaton, {**values, "Omega": omega}).growth

    low, high = omega_range
    g_low, g_high = growth(low), growth(high)
    if g_low * g_high > 0:
        return None
    return float(brentq(growth, low, high, xtol=1e-10))


def bit_only_boundary(
    Rb: float, Wob: float, mu_sb: float, mu_cb: float, gamma_b: float, c: float, cb: float
) -> float:
    """The closed-form Hopf boundary of the bit equation alone (the table turning at ``Omega``)
    with the Stribeck law: ``ln(gamma_b*Rb*Wob*(mu_sb - mu_cb)/(c + cb))/gamma_b``. The bit's
    damping ``c + cb + dTf/domega`` is negative below it."""
    return math.log(gamma_b * Rb * Wob * (mu_sb - mu_cb) / (c + cb)) / gamma_b
