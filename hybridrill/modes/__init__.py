"""Mode families: reusable sets of modes and edges for one discontinuous law.

* :func:`~hybridrill.modes.friction.karnopp`: stick / transition / slip friction with a velocity
  band, and its slip laws (:class:`~hybridrill.modes.friction.Stribeck`,
  :class:`~hybridrill.modes.friction.ConstantCoefficient`);
* :func:`~hybridrill.modes.saturation.saturation`: linear / high / low.

A family is a :class:`ModeFamily`: the law's value in each mode, each mode's invariant, the
edges between the modes and the initial mode. A component builds its flows from the values.
"""

from .family import ModeFamily
from .friction import SLIP_LAWS, ConstantCoefficient, SlipLaw, Stribeck, karnopp, slip_law
from .saturation import saturation

__all__ = [
    "ModeFamily",
    "SlipLaw",
    "Stribeck",
    "ConstantCoefficient",
    "SLIP_LAWS",
    "slip_law",
    "karnopp",
    "saturation",
]
