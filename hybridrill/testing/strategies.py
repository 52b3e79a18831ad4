"""Hypothesis strategies of physically valid bits, bit states, drillstrings and bit rigs."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

try:
    from hypothesis import strategies as st
except ImportError as exc:  # pragma: no cover
    raise ImportError(
        "hybridrill.testing needs hypothesis; install it with pip install 'hybridrill[test]'"
    ) from exc

from ..modes.friction import SLIP_LAWS, SlipLaw
from .models import (
    DrillstringCase,
    drillstring_automaton,
    rig_automaton,
    slip_law,
    static_torque,
)


# -- parameters of a bit ---------------------------------------------------------------------------
def _between(low: float, high: float, log: bool = False) -> st.SearchStrategy[float]:
    """Finite floats in ``[low, high]``, uniform or log-uniform."""
    if log:
        return st.floats(math.log(low), math.log(high)).map(
            lambda v: min(max(math.exp(v), low), high)
        )
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


def _common_bit_parameters() -> st.SearchStrategy[dict[str, float]]:
    """``Jb > 0``, ``cb >= 0``, ``Dv > 0`` with ``cb*Dv <= 1e-6``
    (see :data:`~hybridrill.testing.checks.RESET_TOL`)."""
    return st.fixed_dictionaries(
        {
            "Jb": _between(0.005, 0.2, log=True),
            "cb": st.one_of(st.just(0.0), _between(1e-4, 0.1, log=True)),
            "Dv": _between(1e-8, 1e-5, log=True),
        }
    )


@st.composite
def stribeck_parameters(draw, static: tuple[float, float] = (0.5, 20.0)) -> dict[str, float]:
    """Parameters of a bit with the Stribeck law (:class:`~hybridrill.modes.friction.Stribeck`).

    Parameters
    ----------
    static : (float, float)
        Range of ``Rb*mu_sb``, the static torque per unit weight on bit.

    Returns
    -------
    strategy of dict
        ``Jb``, ``cb``, ``Dv``, ``Rb``, ``mu_sb``, ``mu_cb``, ``gamma_b``, all positive (``cb``
        may be 0), with ``0 < mu_cb < mu_sb`` (the ratio ``mu_sb/mu_cb`` between 1.05 and 3).
    """
    values = draw(_common_bit_parameters())
    mu_cb = draw(_between(0.05, 0.8))
    mu_sb = mu_cb * draw(_between(1.05, 3.0))
    per_wob = draw(_between(*static, log=True))
    values.update(
        Rb=per_wob / mu_sb, mu_sb=mu_sb, mu_cb=mu_cb, gamma_b=draw(_between(0.05, 5.0, log=True))
    )
    return values


@st.composite
def constant_law_parameters(
    draw, max_wob: float = 5.0, static: tuple[float, float] = (0.5, 20.0)
) -> dict[str, float]:
    """Parameters of a bit with the constant-coefficient law
    (:class:`~hybridrill.modes.friction.ConstantCoefficient`).

    Parameters
    ----------
    max_wob : float
        The largest weight on bit the bit will see: the Coulomb level ``mu_b*Rb*Wob/2`` stays
        below the static torque ``Tsb`` (between 30 % and 95 % of it) up to this weight.
    static : (float, float)
        Range of ``Tsb``.

    Returns
    -------
    strategy of dict
        ``Jb``, ``cb``, ``Dv``, ``mu_b``, ``Rb``, ``Tsb``.
    """
    values = draw(_common_bit_parameters())
    Tsb = draw(_between(*static, log=True))
    ratio = draw(_between(0.3, 0.95))
    mu_b = draw(_between(0.2, 2.0))
    values.update(mu_b=mu_b, Rb=2 * ratio * Tsb / (mu_b * max_wob), Tsb=Tsb)
    return values


def bit_parameters(
    law: str | SlipLaw = "stribeck", max_wob: float = 5.0, static: tuple[float, float] = (0.5, 20.0)
) -> st.SearchStrategy[dict[str, float]]:
    """Physically valid parameters of a bit with slip law ``law``.

    Parameters
    ----------
    law : str or SlipLaw
        ``"stribeck"`` (:func:`stribeck_parameters`), ``"constant"``
        (:func:`constant_law_parameters`), or a law of one's own: then ``Jb``, ``cb``, ``Dv``
        as for the shipped laws and each of the law's parameters between half and twice its
        default (write a strategy of your own if the law's parameters are constrained).
    max_wob : float
        The largest weight on bit (for the constant law's Coulomb level).
    static : (float, float)
        Range of the static torque per unit weight (Stribeck) or of ``Tsb`` (constant).

    Returns
    -------
    strategy of dict
    """
    if isinstance(law, str):
        if law == "stribeck":
            return stribeck_parameters(static)
        if law == "constant":
            return constant_law_parameters(max_wob, static)
        law = slip_law(law)
    own = {
        name: _between(0.5 * default, 2 * default) if default > 0 else st.just(default)
        for name, default in law.parameters.items()
    }
    return st.tuples(_common_bit_parameters(), st.fixed_dictionaries(own)).map(
        lambda pair: {**pair[0], **pair[1]}
    )


# -- states of a bit -------------------------------------------------------------------------------
OMEGA_KINDS = ("rest", "band", "edge", "slip")
"""Kinds of bit speed drawn by :func:`bit_states`: ``0``, strictly inside the band, exactly
``±Dv``, outside the band."""
APPLIED_KINDS = ("zero", "inside", "edge", "beyond")
"""Kinds of applied torque drawn by :func:`bit_states`: ``0``, ``|Te| < Ts``, ``|Te| = Ts``,
``|Te| > Ts``."""


@st.composite
def bit_states(
    draw,
    parameters: Mapping[str, float],
    law: str | SlipLaw = "stribeck",
    *,
    omega: str | None = None,
    applied: str | None = None,
    wob: tuple[float, float] = (0.05, 5.0),
    max_speed: float = 50.0,
) -> dict[str, float]:
    """A state of a bit and its inputs.

    Parameters
    ----------
    parameters : mapping
        The bit's parameters (from :func:`bit_parameters`).
    law : str or SlipLaw
        The slip law (for the static torque ``Ts``).
    omega : {"rest", "band", "edge", "slip"}, optional
        The kind of speed (:data:`OMEGA_KINDS`); any if not given.
    applied : {"zero", "inside", "edge", "beyond"}, optional
        The kind of applied torque ``Te`` relative to ``Ts`` (:data:`APPLIED_KINDS`); any if
        not given.
    wob : (float, float)
        Range of the weight on bit (positive).
    max_speed : float
        Largest ``|omega|``.

    Returns
    -------
    strategy of dict
        ``phi``, ``omega``, ``string``, ``absorber``, ``wob``. The applied torque is
        ``Te = string + absorber - cb*omega``; for ``applied="edge"`` the absorber torque is 0
        and ``Te`` equals ``±Ts`` exactly in floating point (when some ``string`` gives it).
    """
    W = draw(_between(*wob, log=True))
    Dv, cb = parameters["Dv"], parameters["cb"]
    Ts = static_torque(law, parameters, W)
    sign = draw(st.sampled_from([1.0, -1.0]))
    kind = omega or draw(st.sampled_from(OMEGA_KINDS))
    if kind == "rest":
        w = 0.0
    elif kind == "band":
        w = sign * Dv * draw(st.floats(0.0, 1.0, exclude_min=True, exclude_max=True))
    elif kind == "edge":
        w = sign * Dv
    else:
        w = sign * draw(_between(Dv * (1 + 1e-9), max_speed, log=True))
    kind = applied or draw(st.sampled_from(APPLIED_KINDS))
    sign = draw(st.sampled_from([1.0, -1.0]))
    if kind == "zero":
        Te = 0.0
    elif kind == "inside":
        Te = sign * Ts * draw(st.floats(0.0, 1.0, exclude_max=True))
    elif kind == "edge":
        Te = sign * Ts
    else:
        Te = sign * Ts * (1 + draw(_between(1e-9, 10.0, log=True)))
    if kind == "edge":  # exactly on |Te| = Ts: no absorber, and string - cb*w == Te exactly
        absorber, string = 0.0, _exact_string(Te, cb * w)
    else:
        absorber = draw(st.one_of(st.just(0.0), _between(-Ts, Ts)))
        string = Te - absorber + cb * w
    return {"phi": 0.0, "omega": w, "string": string, "absorber": absorber, "wob": W}


def _exact_string(Te: float, viscous: float) -> float:
    """A ``string`` with ``string + 0.0 - viscous == Te`` in floating point (as the bit's
    ``string + absorber - cb*omega`` evaluates it), found within a few ulps of ``Te + viscous``;
    ``Te + viscous`` if there is none."""
    guess = Te + viscous
    candidate = guess
    for _ in range(8):
        error = (candidate + 0.0 - viscous) - Te
        if error == 0.0:
            return candidate
        candidate = math.nextafter(candidate, -math.inf if error > 0 else math.inf)
    return guess


@st.composite
def bit_values(
    draw,
    law: str | SlipLaw = "stribeck",
    *,
    omega: str | None = None,
    applied: str | None = None,
    parameters: st.SearchStrategy[dict[str, float]] | None = None,
) -> dict[str, float]:
    """Parameters and a state of a bit in one dict: :func:`bit_parameters` ``(law)`` (or
    ``parameters``) merged with :func:`bit_states`; what :class:`FrictionModel` and the
    ``check_*`` functions take.

    Parameters
    ----------
    law : str or SlipLaw
    omega, applied : str, optional
        Kinds of speed and applied torque, as for :func:`bit_states`.
    parameters : strategy of dict, optional
        A strategy of the bit's parameters to use instead of :func:`bit_parameters`.

    Returns
    -------
    strategy of dict
    """
    values = draw(parameters if parameters is not None else bit_parameters(law))
    values.update(draw(bit_states(values, law, omega=omega, applied=applied)))
    return values


# -- whole drillstrings ----------------------------------------------------------------------------
@st.composite
def drillstring_parameters(
    draw,
    n: int = 2,
    law: str = "stribeck",
    wob: str = "constant",
    *,
    shock: bool = False,
    feedback: bool = False,
) -> dict[str, float]:
    """Parameter values for ``drillstring(n, law=law, wob=wob).compose()``.

    Every value is physical (positive inertias and stiffnesses, non-negative damping, valid
    friction); the ranges also keep the runs well posed: the top drive's torque limit ``umax``
    is at least 1.6 times the largest static torque of the bit, so the table is never stalled
    by the string, and the PID's derivative gain makes it start with a torque well above the
    table's Coulomb friction.

    Parameters
    ----------
    n : int
        Number of inertias (2 or more).
    law : {"stribeck", "constant"}
    wob : {"constant", "harmonic"}
    shock : bool
        Draw a shock sub (``ka``, ``ca`` > 0); else ``ka = ca = 0``.
    feedback : bool
        Draw a weight-on-bit feedback gain ``Kw > 0``; else ``Kw = 0``.

    Returns
    -------
    strategy of dict
        Keys of the flat automaton's parameters (``Omega``, ``Wob0``, ``k``, ...,
        ``table.Jr``, ``pid.Kp``, ``bit.Jb``, ...).
    """
    umax = draw(_between(15.0, 40.0))
    values = {
        "Omega": draw(_between(2.0, 20.0)),
        "Wob0": draw(_between(0.3, 2.0)) if wob == "constant" else draw(_between(5.0, 15.0)),
        "Kw": draw(_between(0.001, 0.05)) if feedback else 0.0,
        "ka": draw(_between(1e-4, 0.02)) if shock else 0.0,
        "ca": draw(_between(1e-4, 0.1)) if shock else 0.0,
        "k": draw(_between(0.03, 0.3, log=True)),
        "c": draw(_between(0.0, 0.01)),
        "table.Jr": draw(_between(0.2, 1.0)),
        "table.cr": draw(_between(0.02, 0.3)),
        "table.Tcr": draw(_between(0.0, 1.0)),
        "pid.Kp": draw(_between(1.0, 5.0)),
        "pid.Kd": draw(_between(5.0, 15.0)),
        "pid.Ki": draw(_between(1.0, 6.0)),
        "pid.umax": umax,
    }
    if n > 2:
        values["Jp"] = draw(_between(0.01, 0.1))
        for i in range(1, n - 1):
            values[f"node{i}.c"] = draw(st.one_of(st.just(0.0), _between(1e-4, 0.01)))
            values[f"node{i}.Tc"] = 0.0
    base = values["Wob0"]
    if wob == "harmonic":
        alpha = draw(_between(0.0, 0.5))
        values.update({"wob_base.alpha": alpha, "wob_base.ta": draw(_between(5.0, 40.0))})
        base *= 1 + alpha
    # the largest weight on bit: the base plus the feedback at a speed of 3*Omega
    max_wob = base + values["Kw"] * 3 * values["Omega"]
    if law == "constant":  # the range of Tsb itself
        static = (0.5, umax / 1.6)
    else:  # the range of the static torque per unit weight
        top = umax / 1.6 / max_wob
        static = (min(0.5, top / 2), top)
    bit_values = draw(bit_parameters(law, max_wob, static))
    values.update({f"bit.{k}": v for k, v in bit_values.items()})
    return values


@st.composite
def drillstring_models(
    draw,
    sizes: Sequence[int] = (2, 3),
    laws: Sequence[str] = tuple(SLIP_LAWS),
    wobs: Sequence[str] = ("constant", "harmonic"),
    *,
    shock: bool | None = False,
    feedback: bool | None = False,
    t_end: float | tuple[float, float] = 20.0,
) -> DrillstringCase:
    """Whole drillstring models with parameters for a run.

    Parameters
    ----------
    sizes : sequence of int
        Numbers of inertias to choose from.
    laws : sequence of str
        Slip laws to choose from.
    wobs : sequence of str
        Weight-on-bit sources to choose from (``"constant"``, ``"harmonic"``).
    shock, feedback : bool or None
        With or without a shock sub / weight-on-bit feedback; ``None``: either.
    t_end : float or (float, float)
        The end time, or a range to draw it from.

    Returns
    -------
    strategy of DrillstringCase
    """
    n = draw(st.sampled_from(list(sizes)))
    law = draw(st.sampled_from(list(laws)))
    wob = draw(st.sampled_from(list(wobs)))
    shock = draw(st.booleans()) if shock is None else shock
    feedback = draw(st.booleans()) if feedback is None else feedback
    values = draw(drillstring_parameters(n, law, wob, shock=shock, feedback=feedback))
    end = t_end if isinstance(t_end, (int, float)) else draw(_between(*t_end))
    return DrillstringCase(n, law, wob, drillstring_automaton(n, law, wob), values, float(end))


# -- a bit on a pipe, driven at a prescribed speed -------------------------------------------------
@st.composite
def rig_parameters(
    draw,
    law: str | SlipLaw = "stribeck",
    *,
    backward: bool | None = None,
    bit: st.SearchStrategy[dict[str, float]] | None = None,
):
    """Parameter values for :func:`rig_automaton` ``(law)``.

    Parameters
    ----------
    law : str or SlipLaw
    backward : bool or None
        With ``True`` an initial twist that turns the bit backwards first (``phi0 < 0``, up to
        six static torques' worth) and a fast top; with ``False`` ``phi0 = 0``; ``None``
        either.
    bit : strategy of dict, optional
        The bit's parameters (local names: ``Jb``, ``cb``, ``Dv`` and the law's); by default
        :func:`bit_parameters` ``(law)``. Give one for a law of your own whose parameters are
        constrained.

    Returns
    -------
    strategy of dict
        ``Omega``, ``phi0``, ``Wob0``, ``pipe.k``, ``pipe.c`` and the bit's ``bit.*``.
    """
    W = draw(_between(0.3, 3.0))
    bit_values = draw(bit if bit is not None else bit_parameters(law, W, (0.5, 10.0)))
    k = draw(_between(0.05, 2.0, log=True))
    Ts = static_torque(law, bit_values, W)
    backward = draw(st.booleans()) if backward is None else backward
    values = {
        "Omega": draw(_between(2.0, 40.0)) if backward else draw(_between(0.5, 20.0)),
        "phi0": -Ts / k * draw(_between(1.5, 6.0)) if backward else 0.0,
        "Wob0": W,
        "pipe.k": k,
        "pipe.c": draw(_between(0.0, 0.01)),
    }
    values.update({f"bit.{name}": value for name, value in bit_values.items()})
    return values


@st.composite
def rig_models(
    draw,
    laws: Sequence[str | SlipLaw] = tuple(SLIP_LAWS),
    *,
    backward: bool | None = None,
    bit: st.SearchStrategy[dict[str, float]] | None = None,
    t_end: float = 10.0,
) -> DrillstringCase:
    """:func:`bit_rig` models with parameters for a run.

    Parameters
    ----------
    laws : sequence of str or SlipLaw
        Slip laws to choose from (names, or laws of one's own).
    backward, bit
        As for :func:`rig_parameters`.
    t_end : float

    Returns
    -------
    strategy of DrillstringCase
        With ``n = 1`` (one inertia) and ``law`` the law's name.
    """
    law = draw(st.sampled_from(list(laws)))
    values = draw(rig_parameters(law, backward=backward, bit=bit))
    name = law if isinstance(law, str) else law.name
    return DrillstringCase(1, name, "constant", rig_automaton(law), values, float(t_end))
