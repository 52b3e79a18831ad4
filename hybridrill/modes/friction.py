"""Karnopp friction as a mode family (``stick``, ``transition``, ``slip``) and its slip laws.

Navarro-López & Suárez (2004), eq. (3), with ``Te`` the torque applied to the body (net of its
viscous term), ``Ts`` the static torque and ``Dv`` a small velocity band:

==============  =====================================  ==========================
mode            condition                              friction torque ``Tf``
==============  =====================================  ==========================
``stick``       ``|w| < Dv`` and ``|Te| <= Ts``         ``Te`` (the body is held)
``transition``  ``|w| < Dv`` and ``|Te| > Ts``          ``Ts*sign(Te)``
``slip``        ``|w| >= Dv``                          the slip law
==============  =====================================  ==========================

The edges are the surfaces ``|Te| = Ts`` and ``|w| = Dv``. Entering the band from ``slip`` goes
to ``stick`` or to ``transition`` according to ``|Te|`` (two edges with the same guard and
complementary conditions), and sets ``w = 0``: a body in the band is at rest, so that the next
breakaway starts from ``w = 0`` and crosses ``|w| = Dv`` cleanly. With ``Dv = 1e-6`` this
changes the speed by at most ``Dv``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import sympy as sp

from ..automaton import Edge
from ..errors import ModelError
from .family import ModeFamily

__all__ = [
    "SlipLaw",
    "Stribeck",
    "ConstantCoefficient",
    "SLIP_LAWS",
    "slip_law",
    "karnopp",
    "banded_coulomb",
]


@dataclass(frozen=True)
class SlipLaw:
    """A law for the friction torque in slip, and the static torque that goes with it.

    Attributes
    ----------
    name : str
        The law's name in model files (``law = "stribeck"``).
    parameters : mapping of str to float
        The law's parameters and their defaults.
    constraints : tuple of str
        Conditions the parameters must meet (see :class:`~hybridrill.automaton.HybridAutomaton`).
    """

    name: str = ""
    parameters: Mapping[str, float] = field(default_factory=dict)
    constraints: tuple[str, ...] = ()

    def slip_torque(self, speed: sp.Expr, wob: sp.Expr, p: Mapping[str, sp.Symbol]) -> sp.Expr:
        """The friction torque in slip at ``speed`` under weight on bit ``wob``."""
        raise NotImplementedError

    def static_torque(self, wob: sp.Expr, p: Mapping[str, sp.Symbol]) -> sp.Expr:
        """The static friction torque ``Ts`` under weight on bit ``wob``."""
        raise NotImplementedError


@dataclass(frozen=True)
class Stribeck(SlipLaw):
    """Eq. (4): ``Tf = Rb*Wob*mu(w)*sign(w)`` with
    ``mu(w) = mu_cb + (mu_sb - mu_cb)*exp(-gamma_b*|w|)``, and ``Ts = Rb*Wob*mu_sb``. The
    defaults are the paper's Section II-B data (``Tsb = 8*Wob``, ``Tcb = 5*Wob``)."""

    name: str = "stribeck"
    parameters: Mapping[str, float] = field(
        default_factory=lambda: {"Rb": 10.0, "mu_sb": 0.8, "mu_cb": 0.5, "gamma_b": 0.9}
    )
    constraints: tuple[str, ...] = ("Rb > 0", "0 < mu_cb < mu_sb", "gamma_b > 0")

    def slip_torque(self, speed, wob, p):
        mu = p["mu_cb"] + (p["mu_sb"] - p["mu_cb"]) * sp.exp(-p["gamma_b"] * sp.Abs(speed))
        return p["Rb"] * wob * mu * sp.sign(speed)

    def static_torque(self, wob, p):
        return p["Rb"] * wob * p["mu_sb"]


@dataclass(frozen=True)
class ConstantCoefficient(SlipLaw):
    """Eq. (8): ``Tf = mu_b*Rb*Wob/2*sign(w)`` with a constant coefficient ``mu_b``; the static
    torque ``Tsb`` is a parameter of its own (the paper leaves it open). The defaults are the
    data of Fig. 4; for the choice of ``Tsb`` see ``examples/navarro2004_harmonic.toml``."""

    name: str = "constant"
    parameters: Mapping[str, float] = field(
        default_factory=lambda: {"mu_b": 1.5, "Rb": 0.03, "Tsb": 2.0}
    )
    constraints: tuple[str, ...] = ("mu_b > 0", "Rb > 0", "Tsb > 0")

    def slip_torque(self, speed, wob, p):
        return p["mu_b"] * p["Rb"] * wob / 2 * sp.sign(speed)

    def static_torque(self, wob, p):
        return p["Tsb"]


SLIP_LAWS: Mapping[str, SlipLaw] = {law.name: law for law in (Stribeck(), ConstantCoefficient())}
"""The slip laws shipped, by name."""


def slip_law(law: str | SlipLaw) -> SlipLaw:
    """The slip law named ``law`` in :data:`SLIP_LAWS`, or ``law`` itself if it is one.

    Parameters
    ----------
    law : str or SlipLaw

    Returns
    -------
    SlipLaw

    Raises
    ------
    ModelError
        For an unknown name, listing the known ones.

    Examples
    --------
    >>> slip_law("constant").parameters["Tsb"]
    2.0
    """
    if isinstance(law, SlipLaw):
        return law
    if not isinstance(law, str) or law not in SLIP_LAWS:
        raise ModelError(f"unknown slip law {law!r}; expected one of: {', '.join(SLIP_LAWS)}")
    return SLIP_LAWS[law]


def karnopp(
    speed: sp.Symbol,
    applied: sp.Expr,
    static: sp.Expr,
    slip: sp.Expr,
    band: sp.Expr,
) -> ModeFamily:
    """The Karnopp friction modes of a body with velocity state ``speed``.

    Parameters
    ----------
    speed : sympy.Symbol
        The body's velocity state (reset to 0 when it enters the band).
    applied : sympy.Expr
        The torque applied to the body, net of its viscous term (``Teb``).
    static : sympy.Expr
        The static torque ``Ts``.
    slip : sympy.Expr
        The friction torque in slip (from a :class:`SlipLaw`).
    band : sympy.Expr
        The velocity band ``Dv``.

    Returns
    -------
    ModeFamily
        Modes ``stick``, ``transition``, ``slip``, with the friction torque as the value;
        initial mode ``stick``.
    """
    moving = sp.Abs(speed) - band
    excess = sp.Abs(applied) - static
    at_rest = {speed.name: sp.Integer(0)}
    return ModeFamily(
        values={"stick": applied, "transition": static * sp.sign(applied), "slip": slip},
        invariants={
            "stick": sp.And(sp.Abs(speed) < band, sp.Abs(applied) <= static),
            "transition": sp.And(sp.Abs(speed) < band, sp.Abs(applied) > static),
            "slip": sp.Abs(speed) >= band,
        },
        edges=(
            Edge("stick", "transition", excess, "rising"),
            Edge("transition", "slip", moving, "rising"),
            Edge("transition", "stick", excess, "falling", reset=at_rest),
            Edge(
                "slip",
                "stick",
                moving,
                "falling",
                reset=at_rest,
                condition=sp.Abs(applied) <= static,
            ),
            Edge(
                "slip",
                "transition",
                moving,
                "falling",
                reset=at_rest,
                condition=sp.Abs(applied) > static,
            ),
        ),
        initial="stick",
    )


def banded_coulomb(
    speed: sp.Symbol,
    applied: sp.Expr,
    static: sp.Expr,
    kinetic: sp.Expr,
    band: sp.Expr,
) -> ModeFamily:
    """Coulomb friction with its static level in a velocity band: the inclusion of Aarsnes &
    Shor (2018), as modes.

    Inside the band ``|speed| < band`` the friction is the static torque against the motion
    (``transition``: it brakes a moving body towards rest, or resists one that breaks away),
    or, at rest, whatever holds the body (``stick``, while ``|applied| <= static``); outside it
    the kinetic torque (``slip``). Unlike :func:`karnopp` nothing is reset: a body entering the
    band keeps its speed, and sticks only when its speed comes through zero with the applied
    torque within the static one (a body with more reverses).

    Parameters
    ----------
    speed : sympy.Symbol
        The body's velocity state.
    applied : sympy.Expr
        The torque applied to the body, net of its viscous term.
    static : sympy.Expr
        The static torque.
    kinetic : sympy.Expr
        The friction torque outside the band (e.g. ``f_rat*static*sign(speed)``).
    band : sympy.Expr
        The velocity band ``w_c``.

    Returns
    -------
    ModeFamily
        Modes ``stick``, ``transition``, ``slip``, with the friction torque as the value;
        initial mode ``stick``.
    """
    outside = sp.Abs(speed) - band  # (names of their own: tests/mutation_check.py edits karnopp)
    beyond = sp.Abs(applied) - static
    return ModeFamily(
        values={"stick": applied, "transition": static * sp.sign(speed), "slip": kinetic},
        invariants={
            "stick": sp.Abs(applied) <= static,
            "transition": sp.Abs(speed) < band,
            "slip": sp.Abs(speed) >= band,
        },
        edges=(
            Edge("stick", "transition", beyond, "rising"),
            Edge("transition", "slip", outside, "rising"),
            Edge(
                "transition",
                "stick",
                speed,
                "either",
                reset={speed.name: sp.Integer(0)},
                condition=sp.Abs(applied) <= static,
            ),
            Edge("slip", "transition", outside, "falling"),
        ),
        initial="stick",
    )
