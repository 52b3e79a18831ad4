"""Mode families: reusable sets of modes and edges for one discontinuous law.

* :func:`~hybridrill.modes.friction.karnopp`: stick / transition / slip friction with a velocity
  band, and its slip laws (:class:`~hybridrill.modes.friction.Stribeck`,
  :class:`~hybridrill.modes.friction.ConstantCoefficient`);
* :func:`~hybridrill.modes.friction.banded_coulomb`: stick / transition / slip friction with the
  static level in a velocity band and nothing reset (the inclusion of Aarsnes & Shor 2018);
* :func:`~hybridrill.modes.saturation.saturation`: linear / high / low.

A family is a :class:`ModeFamily`: the law's value in each mode, each mode's invariant, the
edges between the modes and the initial mode. A component builds its flows from the values.
"""

from .family import ModeFamily
from .friction import (
    SLIP_LAWS,
    ConstantCoefficient,
    SlipLaw,
    Stribeck,
    banded_coulomb,
    karnopp,
    slip_law,
)
from .saturation import saturation

__all__ = [
    "ModeFamily",
    "SlipLaw",
    "Stribeck",
    "ConstantCoefficient",
    "SLIP_LAWS",
    "slip_law",
    "karnopp",
    "banded_coulomb",
    "saturation",
]
