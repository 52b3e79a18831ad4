"""The models the strategies and checks work on: bits, bit rigs, drillstrings, and the slip laws'
static torques."""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import sympy as sp

from ..automaton import HybridAutomaton, Mode
from ..components import bit, constant_wob, drillstring, pipe
from ..compose import Composition
from ..graph import PortGraph
from ..modes.friction import SlipLaw, slip_law
from ..ports import Subsystem, outputs
from ..result import Result
from ..simulate import simulate

BIT_MODES = ("stick", "transition", "slip")
"""The Karnopp modes of a bit."""


# -- slip laws and the bit ---------------------------------------------------------------------
def bit_subsystem(law: str | SlipLaw = "stribeck") -> Subsystem:
    """A bit with Karnopp friction and the slip law ``law``: :func:`hybridrill.components.bit`.

    Kept for the tests written against it; ``bit(law)`` takes a law object itself.

    Parameters
    ----------
    law : str or SlipLaw

    Returns
    -------
    Subsystem
    """
    return bit(law)


def bit_automaton(law: str | SlipLaw = "stribeck") -> HybridAutomaton:
    """The (open) automaton of :func:`bit_subsystem` ``(law)``."""
    return bit_subsystem(law).automaton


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


# -- whole drillstrings ------------------------------------------------------------------------
@functools.cache
def drillstring_automaton(n: int = 2, law: str = "stribeck", wob: str = "constant") -> Composition:
    """``drillstring(n, law=law, wob=wob).compose()``, built once per arguments (so that its
    compiled form, cached per automaton, is reused across examples)."""
    return drillstring(n, law=law, wob=wob).compose()


@dataclass(frozen=True)
class DrillstringCase:
    """A drillstring model and parameter values for one run (from :func:`drillstring_models`).

    Attributes
    ----------
    n : int
    law, wob : str
    automaton : Composition
    parameters : dict
    t_end : float
    """

    n: int
    law: str
    wob: str
    automaton: Composition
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


# -- a bit on a pipe, driven at a prescribed speed ---------------------------------------------
def prescribed_motion(
    angle: str = "Omega*t + phi0",
    speed: str = "Omega",
    parameters: Mapping[str, float] | None = None,
    name: str = "top",
) -> Subsystem:
    """A subsystem without states whose outputs ``angle`` and ``speed`` are given functions of
    ``t`` (``speed`` should be the derivative of ``angle``): the top of a pipe turned at will.

    Parameters
    ----------
    angle, speed : str
        Expressions in ``t`` and ``parameters``.
    parameters : mapping, optional
        Their defaults; ``{"Omega": 1.0, "phi0": 0.0}`` for the default motion.
    name : str
        The automaton's name and the subsystem's type name.
    """
    automaton = HybridAutomaton(
        [],
        [Mode("run", {})],
        parameters={"Omega": 1.0, "phi0": 0.0} if parameters is None else parameters,
        outputs={"angle": angle, "speed": speed},
        name=name,
    )
    return Subsystem(automaton, outputs(angle="angle", speed="speed"), type_name=name)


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
    graph.add("top", prescribed_motion(), Omega="Omega", phi0="phi0")
    graph.add("pipe", pipe()).add("bit", bit_subsystem(law)).add("wob", constant_wob(), Wob0="Wob0")
    for end, node in (("top", "top"), ("bottom", "bit")):
        graph.connect(f"{node}.angle", f"pipe.angle_{end}")
        graph.connect(f"{node}.speed", f"pipe.speed_{end}")
    graph.connect("pipe.torque", "bit.string").connect("wob.force", "bit.wob")
    return graph


_RIGS: dict[object, tuple[object, Composition]] = {}


def rig_automaton(law: str | SlipLaw = "stribeck") -> Composition:
    """``bit_rig(law).compose()``, built once per law (name or object)."""
    key = law if isinstance(law, str) else id(law)
    if key not in _RIGS:
        _RIGS[key] = (law, bit_rig(law).compose())
    return _RIGS[key][1]
