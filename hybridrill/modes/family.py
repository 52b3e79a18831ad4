"""The :class:`ModeFamily` container."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

from ..automaton import Edge

__all__ = ["ModeFamily"]


@dataclass(frozen=True)
class ModeFamily:
    """The modes and edges of one discontinuous law.

    Attributes
    ----------
    values : mapping of str to sympy.Expr
        The law's value in each mode (a friction torque, a saturated signal), by mode name.
    invariants : mapping of str to sympy boolean
        Each mode's invariant.
    edges : tuple of Edge
        The transitions between the modes.
    initial : str
        The mode to start in (an entry cascade moves on from it if the state says so).
    """

    values: Mapping[str, sp.Expr]
    invariants: Mapping[str, sp.Basic]
    edges: tuple[Edge, ...]
    initial: str

    @property
    def modes(self) -> tuple[str, ...]:
        """The mode names."""
        return tuple(self.values)
