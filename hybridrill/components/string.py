"""A builder for drillstrings of any number of lumped inertias."""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import ModelError
from ..graph import PortGraph
from .bit import bit
from .coupling import pipe, shock_sub, wire
from .inertia import inertia, rotary_table
from .pid import pid
from .wob import constant_wob, harmonic_wob, wob_feedback

__all__ = ["drillstring", "DEFAULTS", "model_parameters"]

DEFAULTS: Mapping[str, float] = {
    "Omega": 16.0,
    "Wob0": 1.0,
    "Kw": 0.0,
    "ka": 0.0,
    "ca": 0.0,
    "k": 0.073,
    "c": 0.0001,
    "Jp": 0.0318,
}
"""Model-level parameters of :func:`drillstring`: the paper's Section II-B values, and ``Jp``,
the total inertia of the intermediate nodes of a string of more than two inertias."""


def model_parameters(
    defaults: Mapping[str, float], parameters: Mapping[str, float] | None, what: str
) -> dict[str, float]:
    """A builder's model-level parameters: ``defaults`` overridden by ``parameters``; an
    unknown name is a :class:`~hybridrill.errors.ModelError` naming the builder (``what``)."""
    values = dict(defaults)
    for key, value in (parameters or {}).items():
        if key not in values:
            raise ModelError(f"unknown {what} parameter {key!r}; known: {', '.join(values)}")
        values[key] = value
    return values


def drillstring(
    n: int = 2,
    *,
    law: str = "stribeck",
    wob: str = "constant",
    parameters: Mapping[str, float] | None = None,
    name: str | None = None,
) -> PortGraph:
    """The drillstring of Navarro-López & Suárez (2004) with ``n`` lumped inertias.

    The rotary table (driven by the saturated PID) is at the top and the bit at the bottom; for
    ``n > 2`` there are ``n - 2`` intermediate inertias (``node1`` ... each of inertia
    ``Jp/(n - 2)``) and ``n - 1`` pipe sections (``pipe1`` ...), each of stiffness
    ``k*(n - 1)`` and damping ``c*(n - 1)`` so that the whole string has stiffness ``k``. The
    weight on bit is ``Kw*|omega_b| + Wob0`` (eq. 10, ``Kw = 0`` by default) on a constant or
    harmonic base; a shock sub (``ka``, ``ca``, default 0) acts between the bit and the inertia
    above it. With ``n = 2`` and the defaults this is model (1)-(6).

    Parameters
    ----------
    n : int
        Number of inertias, at least 2.
    law : {"stribeck", "constant"}
        The bit's slip law.
    wob : {"constant", "harmonic"}
        The base weight on bit.
    parameters : mapping, optional
        Model-level parameters overriding :data:`DEFAULTS` (``Omega``, ``Wob0``, ``Kw``, ``ka``,
        ``ca``, ``k``, ``c``, ``Jp``). With ``wob="harmonic"`` the default ``Wob0`` is 10 N,
        the harmonic source's (Section III).
    name : str, optional

    Returns
    -------
    PortGraph
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise ModelError(f"a drillstring needs at least 2 inertias, got {n!r}")
    if wob not in ("constant", "harmonic"):
        raise ModelError(f"unknown weight-on-bit source {wob!r}; expected constant or harmonic")
    defaults = dict(DEFAULTS)
    if wob == "harmonic":
        defaults["Wob0"] = 10.0  # the harmonic source's own default (Section III)
    values = model_parameters(defaults, parameters, "drillstring")
    sections = n - 1
    graph = PortGraph(values, name=name or f"drillstring-{n}")
    graph.add("table", rotary_table())
    graph.add("pid", pid(), Omega="Omega")
    nodes = ["table"]
    for i in range(1, n - 1):
        graph.add(f"node{i}", inertia(), J=f"Jp/{n - 2}")
        nodes.append(f"node{i}")
    graph.add("bit", bit(law))
    nodes.append("bit")
    graph.add("wob_base", constant_wob() if wob == "constant" else harmonic_wob(), Wob0="Wob0")
    graph.add("wob", wob_feedback(), Kw="Kw")
    graph.add("shock", shock_sub(), ka="ka", ca="ca")

    graph.connect("pid.torque", "table.drive")
    graph.connect("table.angle", "pid.angle")
    graph.connect("table.speed", "pid.speed")
    for i, (top, bottom) in enumerate(zip(nodes, nodes[1:]), start=1):
        section = "pipe" if sections == 1 else f"pipe{i}"
        graph.add(section, pipe(), k=f"k*{sections}", c=f"c*{sections}")
        wire(graph, section, top, bottom, "string" if bottom == "bit" else "drive")
    wire(graph, "shock", nodes[-2], "bit", "absorber", react=False)
    graph.connect("bit.speed", "wob.speed")
    graph.connect("wob_base.force", "wob.base")
    graph.connect("wob.force", "bit.wob")
    return graph
