"""The geometry of a field string: the well's inclination along measured depth, and the
string's sections (drill pipe, collars), from which every cell's properties follow.

Measured depth ``x`` runs from the top drive (``x = 0``) down the string. A
:class:`WellProfile` is the inclination, piecewise linear between survey stations; a
:class:`Section` is a length of uniform tube. :class:`StringGeometry` puts the sections end to
end (the first at the top) and integrates, exactly, what a lumped model of the string needs
over any interval: inertia ``rho J``, compliance ``1/(J G)``, and the static Coulomb friction
against the borehole wall ``Fc = mu sin(INC) rho g A r_o`` of Aarsnes & Shor (2018), per unit
``mu``.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError

__all__ = ["WellProfile", "Section", "StringGeometry", "G_EARTH"]

G_EARTH = 9.81
"""Gravitational acceleration (m/s^2) of Aarsnes & Shor (2018)."""


@dataclass(frozen=True)
class WellProfile:
    """The inclination of a well against measured depth, linear between stations.

    Parameters
    ----------
    md : sequence of float
        Measured depths of the survey stations (m), increasing, the first 0.
    inclination : sequence of float
        The inclination at each station (degrees from vertical, 0 to 180). Beyond the last
        station the inclination stays the last one.

    Examples
    --------
    >>> well = WellProfile([0, 1500, 2100], [0, 0, 60])   # Aarsnes & Shor's "Well A"
    >>> round(float(well.inclination_at(1800.0)), 6)
    30.0
    """

    md: tuple[float, ...]
    inclination: tuple[float, ...]

    def __init__(self, md: Sequence[float], inclination: Sequence[float]):
        depths = tuple(float(v) for v in md)
        angles = tuple(float(v) for v in inclination)
        if len(depths) != len(angles) or not depths:
            raise ModelError(
                f"a well profile needs as many inclinations as depths, and at least one; got "
                f"{len(depths)} depths and {len(angles)} inclinations"
            )
        if not all(math.isfinite(v) for v in depths + angles):
            raise ModelError("a well profile's depths and inclinations must be finite numbers")
        if depths[0] != 0.0:
            raise ModelError(f"a well profile starts at measured depth 0, not {depths[0]:g} m")
        if any(b <= a for a, b in zip(depths, depths[1:])):
            raise ModelError(
                "a well profile's measured depths must increase from station to station"
            )
        if any(not 0.0 <= v <= 180.0 for v in angles):
            raise ModelError("inclinations are in degrees from vertical, between 0 and 180")
        object.__setattr__(self, "md", depths)
        object.__setattr__(self, "inclination", angles)

    @classmethod
    def from_csv(cls, path: str | os.PathLike) -> WellProfile:
        """Read a survey: a CSV file with columns ``md`` (m) and ``inclination`` (degrees),
        a header line naming them, one station per row."""
        name = os.fspath(path)
        try:
            with open(name, newline="", encoding="utf-8") as handle:
                rows = list(csv.DictReader(handle))
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise ModelError(f"{name}: cannot read the survey: {exc}") from None
        try:
            md = [float(row["md"]) for row in rows]
            inclination = [float(row["inclination"]) for row in rows]
        except (KeyError, TypeError, ValueError):
            raise ModelError(
                f"{name}: a survey has a header line with the columns md and inclination, and a "
                "number in each of them on every row"
            ) from None
        try:
            return cls(md, inclination)
        except ModelError as exc:
            raise ModelError(f"{name}: {exc.message}") from None

    def inclination_at(self, x: float | np.ndarray) -> float | np.ndarray:
        """The inclination (degrees) at measured depth ``x``."""
        return np.interp(x, self.md, self.inclination)

    def sin_integral(self, a: float, b: float) -> float:
        """``integral_a^b sin(INC(x)) dx``, exactly (INC is linear between stations)."""
        if b <= a:
            return 0.0
        points = [a, *(v for v in self.md if a < v < b), b]
        total = 0.0
        for lo, hi in zip(points, points[1:]):
            t0, t1 = (math.radians(float(self.inclination_at(v))) for v in (lo, hi))
            if abs(t1 - t0) < 1e-12:
                total += math.sin(t0) * (hi - lo)
            else:  # sin of a linear function of x
                total += (hi - lo) * (math.cos(t0) - math.cos(t1)) / (t1 - t0)
        return total


@dataclass(frozen=True)
class Section:
    """A length of uniform tube: drill pipe, heavy-weight pipe or collars.

    Parameters
    ----------
    name : str
    length : float
        m.
    od, id : float
        Outer and inner diameter (m), ``0 <= id < od``.
    G : float
        Shear modulus (Pa).
    rho : float
        Density (kg/m^3).
    J, A : float, optional
        The polar moment (m^4) and the area (m^2) of the cross-section, when they are not
        those of the tube ``od``, ``id`` (a length-weighted average of several collars, say).
    """

    name: str
    length: float
    od: float
    id: float
    G: float
    rho: float
    J: float | None = None
    A: float | None = None

    def __post_init__(self):
        for key in ("length", "od", "G", "rho"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ModelError(f"section {self.name!r}: {key} must be a positive number")
        if not (math.isfinite(self.id) and 0 <= self.id < self.od):
            raise ModelError(f"section {self.name!r}: id must be at least 0 and below od")
        for key in ("J", "A"):
            value = getattr(self, key)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ModelError(f"section {self.name!r}: {key} must be a positive number")

    @property
    def polar_moment(self) -> float:
        """``J`` (m^4)."""
        return self.J if self.J is not None else math.pi * (self.od**4 - self.id**4) / 32

    @property
    def area(self) -> float:
        """``A`` (m^2)."""
        return self.A if self.A is not None else math.pi * (self.od**2 - self.id**2) / 4

    @property
    def impedance(self) -> float:
        """The characteristic torsional impedance ``J sqrt(G rho)`` (N m s/rad)."""
        return self.polar_moment * math.sqrt(self.G * self.rho)


class StringGeometry:
    """Sections end to end in a well: the exact integrals of a lumped model.

    Parameters
    ----------
    sections : sequence of Section
        From the top down.
    well : WellProfile
    """

    def __init__(self, sections: Sequence[Section], well: WellProfile):
        if not sections:
            raise ModelError("a string needs at least one section")
        self.sections = tuple(sections)
        self.well = well
        self.ends = np.cumsum([s.length for s in self.sections])
        self.length = float(self.ends[-1])

    def _pieces(self, a: float, b: float):
        """``(section, lo, hi)`` for the parts of ``[a, b]`` in each section."""
        start = 0.0
        for section, end in zip(self.sections, self.ends):
            lo, hi = max(a, start), min(b, float(end))
            if hi > lo:
                yield section, lo, hi
            start = float(end)

    def inertia(self, a: float, b: float) -> float:
        """``integral_a^b rho J dx`` (kg m^2)."""
        return sum(s.rho * s.polar_moment * (hi - lo) for s, lo, hi in self._pieces(a, b))

    def compliance(self, a: float, b: float) -> float:
        """``integral_a^b dx / (J G)`` (rad/(N m)): the inverse stiffness of that length."""
        return sum((hi - lo) / (s.polar_moment * s.G) for s, lo, hi in self._pieces(a, b))

    def friction(self, a: float, b: float) -> float:
        """``integral_a^b sin(INC) rho g A r_o dx`` (N m): the static friction torque of that
        length per unit friction factor ``mu``."""
        return sum(
            s.rho * G_EARTH * s.area * s.od / 2 * self.well.sin_integral(lo, hi)
            for s, lo, hi in self._pieces(a, b)
        )

    def breakoff_torque(self, mu: float) -> float:
        """``tau_max = integral_0^L Fc dx`` (N m): the largest torque the string holds at rest
        with the bit off bottom."""
        return mu * self.friction(0.0, self.length)
