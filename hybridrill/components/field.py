"""A builder for field-scale strings: a top drive turning a string of cells that each stick
and slip against the borehole wall (Aarsnes & Shor 2018, ``../shared/spec/aarsnes2018-model.md``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..graph import PortGraph
from .contact import contact_cell
from .coupling import pipe, wire
from .inertia import inertia, rotary_table
from .pid import pi_speed
from .string import model_parameters
from .well import Section, StringGeometry, WellProfile

__all__ = [
    "field_string",
    "FIELD_DEFAULTS",
    "synthetic_geometry",
    "cell_intervals",
    "lumped",
    "stable_step",
    "add_string",
    "add_top_drive",
    "StringLayout",
    "string_layout",
]

FIELD_DEFAULTS: Mapping[str, float] = {
    "rpm": 60.0,
    "mu": 0.3,
    "f_rat": 0.65,
    "w_c": 1.0,
    "kt": 1.0 / 6.0,
    "I_TD": 2900.0,
    "kp": 38e3,
    "ki": 100e3,
    "T_sp": 1.0,
}
"""Model-level parameters of :func:`field_string`, the synthetic case's values: commanded
speed ``rpm``, friction factor ``mu``, kinetic over static friction ``f_rat``, velocity band
``w_c`` (rad/s), viscous damping constant ``kt`` (1/s), top-drive inertia ``I_TD`` (kg m^2),
and the PI speed controller's ``kp`` (N m s/rad), ``ki`` (N m/rad) and set-point lag ``T_sp``
(s).

``kt`` is the constant of the continuous model, ``rho J w' + tau_x = -kt rho J w - F``. The
spec and the paper's parameter file give ``kt = 100``, but the published scheme applies it as
``dt*kt`` per step of length ``dt`` to each Riemann invariant, which is the continuous constant
``2 kt dt``: 1/6 1/s at the authors' 1,000 cells (``dt = 0.01/12`` s), the default here. Taken
literally, 100 1/s would damp the string in 10 ms, and the top drive would need some 250 kN m
to turn it at 60 rpm instead of the paper's 10 kN m."""


def synthetic_geometry(md: float = 2500.0) -> StringGeometry:
    """The synthetic case of Aarsnes & Shor (2018) at measured depth ``md`` (m): their "Well A"
    trajectory (vertical to 1,500 m, building linearly to 60 degrees at 2,100 m, then 60
    degrees), 230 m of collars under drill pipe."""
    if not md > 230.0:
        raise ModelError(
            f"the synthetic string has 230 m of collars; MD must exceed that, got {md}"
        )
    well = WellProfile([0.0, 1500.0, 2100.0], [0.0, 0.0, 60.0])
    rho = 7850.0
    pipe_section = Section("pipe", md - 230.0, 0.146529, 0.123024, 61e9, rho)
    collars = Section("collars", 230.0, 2 * 0.0835906, 0.0, 67e9, rho, J=8.4937e-5, A=1.55634e-2)
    return StringGeometry([pipe_section, collars], well)


def cell_intervals(length: float, cells: int) -> list[tuple[float, float]]:
    """The intervals of measured depth of ``cells`` equal cells of a string of ``length``."""
    dx = length / cells
    return [(i * dx, (i + 1) * dx) for i in range(cells)]


def lumped(geometry: StringGeometry, cells: int) -> dict[str, np.ndarray]:
    """What :func:`field_string` lumps into each cell, exactly integrated: ``J`` (inertia,
    kg m^2), ``F`` (static friction per unit ``mu``, N m) of each cell, and ``k`` (N m/rad) of
    each spring, the first from the top drive to the first cell's middle."""
    intervals = cell_intervals(geometry.length, cells)
    middles = [0.0, *((lo + hi) / 2 for lo, hi in intervals)]
    return {
        "J": np.array([geometry.inertia(lo, hi) for lo, hi in intervals]),
        "F": np.array([geometry.friction(lo, hi) for lo, hi in intervals]),
        "k": np.array([1.0 / geometry.compliance(a, b) for a, b in zip(middles, middles[1:])]),
    }


FRICTION_STEPS = 20
"""Steps of the time-stepping solver in the shortest time a cell's friction stops it."""


def stable_step(
    geometry: StringGeometry,
    cells: int,
    *,
    mu: float | None = None,
    w_c: float | None = None,
) -> float:
    """A step (s) for the time-stepping solver on :func:`field_string` (``geometry``,
    ``cells``): 2.5 over a bound of the chain's highest angular frequency, ``max_i sqrt(2 (k_i +
    k_(i+1))/J_i)`` (Gershgorin), where the classical Runge-Kutta method is stable up to 2.83;
    given ``mu`` and ``w_c``, also :data:`FRICTION_STEPS` steps at least in the shortest time
    the static friction of a cell takes to stop it from the edge of its band,
    ``min_i J_i w_c/(mu F_i)`` (some 25 ms for the synthetic case, whatever the cells: below
    some 750 cells this is the tighter bound). With 10 steps there, 200 cells at 60 rpm swung
    down to 874 N m instead of the 1,435 N m that finer steps converge to.
    """
    parts = lumped(geometry, cells)
    k = np.append(parts["k"], 0.0)  # the last cell's lower end is free
    omega = np.sqrt(2.0 * (k[:-1] + k[1:]) / parts["J"]).max()
    step = 2.5 / omega
    rubbing = parts["F"] > 0.0
    if mu is not None and w_c is not None and mu > 0 and rubbing.any():
        stop = (parts["J"][rubbing] * w_c / (mu * parts["F"][rubbing])).min()
        step = min(step, stop / FRICTION_STEPS)
    return float(step)


@dataclass(frozen=True)
class StringLayout:
    """Where the cells of a string are: what analysis and plots need to read a run of it.

    Attributes
    ----------
    geometry : StringGeometry
    cells : tuple of str
        The cell components from the top down (``cell1`` ... ``cellN``).
    x : numpy.ndarray
        The measured depth (m) of each cell, the middle of its length.
    top : str
        The component the string hangs from (the top drive).
    bottom : str or None
        The component under the lowest cell (a bit), or ``None``: the lower end is free.
    """

    geometry: StringGeometry
    cells: tuple[str, ...]
    x: np.ndarray
    top: str
    bottom: str | None = None

    @property
    def last(self) -> str:
        """The lowest cell."""
        return self.cells[-1]

    @property
    def springs(self) -> tuple[str, ...]:
        """The springs of the string, from the top down (``pipe0`` ...)."""
        return tuple(f"pipe{i}" for i in range(len(self.cells) + (self.bottom is not None)))

    def summary(self, mu: float) -> list[str]:
        """The string in a few lines of text: its cells and springs, the well, the sections,
        the break-off torque at friction factor ``mu``."""
        g = self.geometry
        end = f"on {self.bottom}" if self.bottom else "its lower end free"
        well = ", ".join(
            f"{inc:g} deg at {md:g} m" for md, inc in zip(g.well.md, g.well.inclination)
        )
        lines = [
            f"string: {len(self.cells)} cells ({self.cells[0]} ... {self.last}, "
            f"{g.length / len(self.cells):g} m each) and springs {self.springs[0]} ... "
            f"{self.springs[-1]}, hung from {self.top}, {end}",
            f"  well: inclination {well}",
        ]
        for s in g.sections:
            lines.append(
                f"  section {s.name}: {s.length:g} m, od {s.od:g} m, id {s.id:g} m, "
                f"J {s.polar_moment:.5g} m^4, A {s.area:.5g} m^2, G {s.G:.4g} Pa, "
                f"rho {s.rho:g} kg/m^3"
            )
        lines.append(
            f"  break-off torque (integral Fc dx): {g.breakoff_torque(mu):.1f} N m at mu = {mu:g}"
        )
        return lines


def add_string(
    graph: PortGraph,
    geometry: StringGeometry,
    cells: int,
    *,
    top: str,
    bottom: str | None = None,
    kt: str | float = "kt",
    mu: str | float = "mu",
    f_rat: str | float = "f_rat",
    w_c: str | float = "w_c",
) -> StringLayout:
    """Hang a string of ``cells`` cells on the wall from the component ``top``.

    Every cell (``cell1`` at the top ... ``cellN``) is a :func:`contact_cell` lumped at the
    middle of its length ``dx = L/cells``, with what the geometry gives over that length,
    integrated exactly: inertia ``integral rho J dx``, viscous damping ``kt`` times it, static
    wall friction ``mu integral Fc/mu dx``; so the cells' static torques add up to the
    break-off torque ``integral Fc dx`` whatever ``cells``. A cell of a vertical stretch has no
    wall friction and is an :func:`inertia` (one mode, ``run``). Torsional springs (``pipe0``
    from ``top`` to the first cell's middle, ``pipe1`` ... between middles) have the stiffness
    of the length they span (``1/integral dx/(J G)``).

    Parameters
    ----------
    graph : PortGraph
        The graph to add to; ``top`` (and ``bottom``) must be in it. ``top`` has outputs
        ``angle`` and ``speed`` and an input ``load`` (the string's torque on it).
    geometry : StringGeometry
    cells : int
        At least 1.
    top : str
    bottom : str, optional
        A component under the lowest cell, with outputs ``angle`` and ``speed`` and an input
        ``string`` (a :func:`~hybridrill.components.bit`): joined to the lowest cell by the
        spring of the last half cell (``pipeN``). Without it the lower end is free (bit off
        bottom).
    kt, mu, f_rat, w_c : str or float
        The damping constant (1/s), the friction factor, kinetic over static friction and the
        velocity band (rad/s): numbers, or expressions of the graph's parameters.

    Returns
    -------
    StringLayout
    """
    if isinstance(cells, bool) or not isinstance(cells, int) or cells < 1:
        raise ModelError(f"a field string needs a whole number of cells, at least 1; got {cells!r}")
    parts = lumped(geometry, cells)
    above = top
    for i in range(1, cells + 1):
        cell, J, friction = f"cell{i}", float(parts["J"][i - 1]), float(parts["F"][i - 1])
        damping = f"({kt})*{J!r}"
        if friction > 0.0:
            graph.add(
                cell,
                contact_cell(),
                J=J,
                c=damping,
                Fs=f"({mu})*{friction!r}",
                f_rat=f_rat,
                w_c=w_c,
            )
        else:  # a vertical stretch does not touch the wall: no friction, no modes
            graph.add(cell, inertia(), J=J, c=damping, Tc=0.0)
        _join(graph, f"pipe{i - 1}", float(parts["k"][i - 1]), above, cell, "drive")
        above = cell
    if bottom is not None:
        x_last = geometry.length * (1.0 - 0.5 / cells)
        k = 1.0 / geometry.compliance(x_last, geometry.length)
        _join(graph, f"pipe{cells}", k, above, bottom, "string")
    return string_layout(geometry, cells, top=top, bottom=bottom)


def string_layout(
    geometry: StringGeometry, cells: int, *, top: str = "top", bottom: str | None = None
) -> StringLayout:
    """The :class:`StringLayout` of the string :func:`add_string` builds with these
    arguments."""
    x = (np.arange(cells) + 0.5) * (geometry.length / cells)
    return StringLayout(geometry, tuple(f"cell{i}" for i in range(1, cells + 1)), x, top, bottom)


def _join(graph: PortGraph, spring: str, k: float, above: str, below: str, port: str) -> None:
    """A spring ``spring`` of stiffness ``k`` from ``above`` to ``below`` (its input ``port``)."""
    graph.add(spring, pipe(), k=k, c=0.0)
    wire(graph, spring, above, below, port)


def field_string(
    geometry: StringGeometry,
    cells: int,
    *,
    parameters: Mapping[str, float] | None = None,
    name: str | None = None,
) -> PortGraph:
    """A top drive turning a string of ``cells`` cells on the wall, bit off bottom.

    The top drive (``top``, a :func:`rotary_table` of inertia ``I_TD``) is turned by a PI speed
    loop (``speed_control``, :func:`pi_speed`) commanded ``rpm``; the string hangs from it as
    :func:`add_string` builds it; the last cell's lower end is free.

    Parameters
    ----------
    geometry : StringGeometry
        The sections and the well (:func:`synthetic_geometry` for the paper's case).
    cells : int
        At least 1.
    parameters : mapping, optional
        Overrides of :data:`FIELD_DEFAULTS`.
    name : str, optional

    Returns
    -------
    PortGraph
    """
    values = model_parameters(FIELD_DEFAULTS, parameters, "field-string")
    graph = PortGraph(values, name=name or f"field-string-{cells}")
    add_top_drive(graph)
    add_string(graph, geometry, cells, top="top")
    return graph


def add_top_drive(graph: PortGraph, top: str = "top", control: str = "speed_control") -> None:
    """The top drive of Aarsnes & Shor (2018): ``top`` (a :func:`rotary_table` of inertia
    ``I_TD``, no friction of its own) turned by ``control`` (:func:`pi_speed`, gains ``kp``,
    ``ki``, set-point lag ``T_sp``, commanded ``rpm``), all model-level parameters."""
    graph.add(top, rotary_table(), Jr="I_TD", cr=0.0, Tcr=0.0)
    graph.add(control, pi_speed(), w_cmd="rpm*pi/30", kp="kp", ki="ki", T_sp="T_sp")
    graph.connect(f"{control}.torque", f"{top}.drive")
    graph.connect(f"{top}.speed", f"{control}.speed")
