"""The drillstring component library.

Each function returns a :class:`~hybridrill.ports.Subsystem` with the paper's defaults; a
:class:`~hybridrill.graph.PortGraph` sets parameters and wires the ports. A function returns the
same subsystem every time it is called with the same arguments (subsystems are immutable): the
thousand inertias of a long string are one definition, prepared and compiled once.
:data:`TYPES` maps the ``type`` of a model file's ``[components.NAME]`` table to these
functions.

=================  ==========================  =============================================
type               function                    equations (Navarro-López & Suárez 2004)
=================  ==========================  =============================================
``rotary_table``   :func:`rotary_table`        (1a), (2a)
``inertia``        :func:`inertia`             a lumped inertia of a multi-section string
``pipe``           :func:`pipe`                the spring-damper of (1)
``bit``            :func:`bit`                 (1b), (2b), (3), (4) or (7), (8)
``pid``            :func:`pid`                 (5), (6)
``constant_wob``   :func:`constant_wob`        constant ``Wob``
``harmonic_wob``   :func:`harmonic_wob`        (9)
``wob_feedback``   :func:`wob_feedback`        (10)
``shock_sub``      :func:`shock_sub`           (11), (12)
``contact_cell``   :func:`contact_cell`        a cell on the wall (Aarsnes & Shor 2018)
``pi_speed``       :func:`pi_speed`            PI speed loop, lagged set-point (same paper)
=================  ==========================  =============================================

:func:`drillstring` builds the paper's string of any number of inertias; :func:`field_string`
a field-scale string of cells on the borehole wall from its geometry
(:class:`~hybridrill.components.well.StringGeometry`).
"""

from collections.abc import Callable, Mapping

from ..ports import Subsystem
from .bit import bit
from .contact import contact_cell
from .coupling import pipe, shock_sub
from .field import (
    FIELD_DEFAULTS,
    StringLayout,
    add_string,
    add_top_drive,
    field_string,
    string_layout,
    synthetic_geometry,
)
from .inertia import inertia, rotary_table
from .pid import pi_speed, pid
from .string import drillstring
from .wob import constant_wob, harmonic_wob, wob_feedback

TYPES: Mapping[str, Callable[..., Subsystem]] = {
    "rotary_table": rotary_table,
    "inertia": inertia,
    "pipe": pipe,
    "bit": bit,
    "pid": pid,
    "constant_wob": constant_wob,
    "harmonic_wob": harmonic_wob,
    "wob_feedback": wob_feedback,
    "shock_sub": shock_sub,
    "contact_cell": contact_cell,
    "pi_speed": pi_speed,
}
"""Component types by name; options (``law`` of ``bit``, ``anti_windup`` of ``pid``) are the
functions' keyword arguments."""

__all__ = [
    "TYPES",
    "rotary_table",
    "inertia",
    "pipe",
    "bit",
    "pid",
    "constant_wob",
    "harmonic_wob",
    "wob_feedback",
    "shock_sub",
    "contact_cell",
    "pi_speed",
    "drillstring",
    "field_string",
    "synthetic_geometry",
    "FIELD_DEFAULTS",
    "add_string",
    "add_top_drive",
    "string_layout",
    "StringLayout",
]
