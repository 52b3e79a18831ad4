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
import weakref
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.optimize import brentq, fsolve

from .automaton import Automaton
from .compose import Composition
from .errors import ModelError
from .symbolic import t as TIME

__all__ = [
    "SteadySlip",
    "Linearisation",
    "linearisation",
    "steady_slip",
    "hopf_boundary",
    "bit_only_boundary",
]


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
    if not isinstance(automaton, Composition) or automaton.components == ("main",):
        raise ModelError("steady-slip analysis needs a model of components (a port graph)")
    key = []
    for component in automaton.components:
        modes = list(automaton.graph.components[component].automaton.modes)
        key.append(choices.get(component, modes[0]))
    return tuple(key)


class Linearisation:
    """The slip-mode flow of a drillstring in autonomous coordinates, compiled once.

    Build it with :func:`linearisation` (cached per automaton and options); :meth:`at` gives the
    steady slip for parameter values.
    """

    def __init__(self, automaton: Automaton, angles, reference: str, modes: Mapping[str, str]):
        self.automaton = automaton
        self.key = _slip_mode(automaton, {"bit": "slip", "pid": "linear", **modes})
        symbols = automaton.symbols
        self.reference = reference
        Omega = symbols[reference]
        angles = [s for s in automaton.states if s.endswith(".phi")] if angles is None else angles
        lags = {a: sp.Symbol(f"e({a})") for a in angles}
        shift = {symbols[a]: Omega * TIME - lags[a] for a in angles}
        flow = automaton.mode(self.key).flow
        others = [s for s in automaton.states if s not in lags]
        rates = [Omega - flow[a] for a in angles]  # e' = Omega - phi'
        rates += [flow[s] for s in others]
        rates = [sp.expand(r.xreplace(shift)) for r in rates]
        if any(r.has(TIME) for r in rates):
            raise ModelError(
                "the slip-mode flow still depends on t after writing the angles as Omega*t - e; "
                "steady slip is not an equilibrium of this model"
            )
        # steady slip turns at Omega > 0: the branches of sign/Abs of the speeds are known
        rates = [_at_positive_speed(r) for r in rates]
        params = list(automaton.parameter_symbols)
        variables = [*lags.values(), *(symbols[s] for s in others)]
        self.names = (*(f"e({a})" for a in lags), *others)
        self._rates = sp.lambdify([variables, params], rates, modules="math")
        jacobian = sp.Matrix(rates).jacobian(variables).tolist()
        self._jacobian = sp.lambdify([variables, params], jacobian, modules="math")
        # steady slip: every speed is Omega; the rest of the flow, solved for the lags and the
        # other states, is linear in them for spring-damper strings and a PID
        speeds = {symbols[s]: Omega for s in others if s.endswith(".omega")}
        self._speeds = [i for i, s in enumerate(others, start=len(lags)) if s.endswith(".omega")]
        unknowns = [v for v in variables if v not in speeds]
        self._unknowns = [variables.index(v) for v in unknowns]
        equations = [r.xreplace(speeds) for r in rates[len(lags) :]]
        self._A: Callable[[list[float]], list[list[float]]] | None = None
        self._b: Callable[[list[float]], list[float]] | None = None
        try:
            A, b = sp.linear_eq_to_matrix(equations, unknowns)
            if not (A.has(*unknowns) or b.has(*unknowns)):
                self._A = sp.lambdify([params], A.tolist(), modules="math")
                self._b = sp.lambdify([params], list(b), modules="math")
        except (sp.polys.polyerrors.PolynomialError, ValueError):
            pass
        self._residual = sp.lambdify([unknowns, params], equations, modules="math")

    def at(self, values: Mapping[str, float]) -> SteadySlip:
        """The steady slip and its eigenvalues for parameter ``values`` (all of them)."""
        p = [float(values[n]) for n in self.automaton.parameters]
        point = np.zeros(len(self.names))
        point[self._speeds] = float(values[self.reference])
        if self._A is not None and self._b is not None:  # both or neither
            A, b = np.array(self._A(p), float), np.array(self._b(p), float)
            point[self._unknowns] = np.linalg.lstsq(A, b, rcond=None)[0]
        else:
            solution, _, ok, message = fsolve(
                lambda u: self._residual(u, p), np.zeros(len(self._unknowns)), full_output=True
            )
            if ok != 1:
                raise ModelError(f"no steady-slip equilibrium found: {message}")
            point[self._unknowns] = solution
        if np.max(np.abs(self._rates(point, p))) > 1e-8 * max(1.0, np.abs(point).max()):
            raise ModelError("no steady-slip equilibrium found")
        matrix = np.array(self._jacobian(point, p), dtype=float)
        return SteadySlip(self.key, self.names, point, matrix, np.linalg.eigvals(matrix))


_LINEARISATIONS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def linearisation(
    automaton: Automaton,
    *,
    angles: Sequence[str] | None = None,
    reference: str = "Omega",
    modes: Mapping[str, str] | None = None,
) -> Linearisation:
    """The :class:`Linearisation` of a drillstring automaton, built once and cached."""
    key = (
        tuple(angles) if angles is not None else None,
        reference,
        tuple(sorted((modes or {}).items())),
    )
    cache = _LINEARISATIONS.setdefault(automaton, {})
    if key not in cache:
        cache[key] = Linearisation(automaton, angles, reference, modes or {})
    return cache[key]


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
    automaton : Composition
        A composed drillstring (e.g. ``load_model("examples/navarro2004.toml").automaton``).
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
    lin = linearisation(automaton, angles=angles, reference=reference, modes=modes)
    unknown = set(parameters or {}) - set(automaton.parameters)
    if unknown:
        raise ModelError(f"unknown parameter(s) {', '.join(sorted(unknown))}")
    return lin.at({**automaton.parameters, **(parameters or {})})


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
    reference: str = "Omega",
) -> float | None:
    """The reference speed ``Omega*`` at which steady slip loses stability, at weight on bit
    ``wob``: steady slip is unstable below it. ``None`` if stability does not change in
    ``omega_range``. ``parameters`` fixes the others; ``reference`` names the speed."""
    values = {**(parameters or {}), wob_parameter: wob}

    def growth(omega: float) -> float:
        return steady_slip(automaton, {**values, reference: omega}, reference=reference).growth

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
