"""Figures: signals against time with a component's modes shaded, and phase portraits.

Uses matplotlib with the non-interactive Agg backend (figures are written to files).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .analysis import component_phases  # noqa: E402
from .plotting_map import CLASS_COLOURS, stability_map  # noqa: E402 - the sweep maps' module
from .result import Result  # noqa: E402
from .signals import signals, stored_signals  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from matplotlib.typing import ColorType

__all__ = [
    "Panel",
    "INSET_SHARE",
    "symbol_text",
    "MODE_COLOURS",
    "CLASS_COLOURS",
    "shade_modes",
    "mode_colours",
    "plot_panels",
    "plot_run",
    "stability_map",
    "check_picture_path",
]


def check_picture_path(path: str | os.PathLike, option: str = "--out") -> None:
    """Refuse a picture file name whose ending matplotlib cannot write, before any work.

    Parameters
    ----------
    path : str or os.PathLike
        The picture to write (``run.png``, ``map.pdf``, ...).
    option : str
        The option that gave it, for the message.

    Raises
    ------
    ModelError
        If the name does not end in a format matplotlib writes (``.png``, ``.pdf``, ``.svg``,
        ...); without an ending matplotlib would write another file than the one named.
    """
    from matplotlib.backend_bases import FigureCanvasBase

    from .errors import ModelError

    formats = FigureCanvasBase.get_supported_filetypes()
    ending = os.path.splitext(os.fspath(path))[1]
    if ending[1:].lower() not in formats:
        what = f"a {ending} picture" if ending else "a picture without a file ending"
        known = ", ".join(f".{f}" for f in sorted(formats))
        raise ModelError(
            f"{option} {os.fspath(path)}: cannot write {what}; expected a name ending in one "
            f"of {known}"
        )


MODE_COLOURS: Mapping[str, str] = {
    "stick": "#d62728",
    "transition": "#ff7f0e",
    "slip": "#2ca02c",
}
"""Background colours of the Karnopp friction modes."""


@dataclass(frozen=True)
class Panel:
    """One panel of a figure.

    Attributes
    ----------
    signals : sequence of str
        What to draw against time (states, outputs or aliases); with ``against`` set, the
        first signal is drawn against that one instead (a phase portrait).
    ylabel : str
        The quantity (``"Velocity"``); :func:`plot_panels` adds the unit its signals share.
    against : str or None
        The signal on the horizontal axis of a phase portrait.
    xlabel : str
    inset : Panel or None
        A small phase portrait drawn inside this panel (the paper's "small box"), above the
        curves: the panel's y range leaves it the top :data:`INSET_SHARE` of the panel.
    styles : sequence of str
        Line styles, one per signal (the paper draws its second signal dashed).
    settle : float
        Seconds from the start whose values do not set the y range: a start-up spike (the
        PID's saturated 20 N m at t = 0) is drawn off the scale, its peak written in the
        panel, and the range is the data's after it.
    """

    signals: Sequence[str]
    ylabel: str
    against: str | None = None
    xlabel: str = "Time"
    inset: Panel | None = None
    styles: Sequence[str] = field(default_factory=lambda: ("-", "--", ":"))
    settle: float = 0.0


INSET_SHARE = 0.42
"""The top share of a panel's height kept free of its curves for its inset."""

GREEK: Mapping[str, str] = {
    "omega": "ω",
    "Omega": "Ω",
    "phi": "φ",
    "mu": "μ",
    "gamma": "γ",
    "tau": "τ",
    "theta": "θ",
}
"""Greek letters for the names of signals and parameters spelt out in ASCII."""


def symbol_text(name: str) -> str:
    """A signal's name as it is printed: a spelt-out Greek letter before ``_`` (or alone)
    written as the letter (``omega_b`` -> ``ω_b``, ``Omega`` -> ``Ω``)."""
    head, sep, rest = name.partition("_")
    return GREEK.get(head, head) + sep + rest


def shade_modes(
    ax, result: Result, component: str, colours: Mapping[str, ColorType] | None = None
) -> None:
    """Shade the background of ``ax`` by the mode of ``component`` over time (``colours``:
    by mode; default :func:`mode_colours` of the component's modes)."""
    if colours is None:
        colours = mode_colours(_modes_of(result.automaton, component))
    for phase in component_phases(result.trace, component):
        colour = colours.get(phase.mode)
        if colour is not None:
            ax.axvspan(phase.t_start, phase.t_end, color=colour, alpha=0.12, lw=0)


def _shared_unit(names: Sequence[str], units: Mapping[str, str]) -> str:
    found = {units.get(name, "") for name in names}
    return found.pop() if len(found) == 1 else ""


def _with_unit(label: str, unit: str) -> str:
    return f"{label} ({unit})" if unit else label


def _y_range(ax, panel: Panel, values, times, units: Mapping[str, str]) -> None:
    """The y range of a time panel from the data after ``panel.settle`` (a value before it
    beyond the range is written in the panel), with room above for an inset."""
    after = times >= times[0] + panel.settle
    data = np.concatenate([np.asarray(values[n])[after] for n in panel.signals])
    lo, hi = float(np.nanmin(data)), float(np.nanmax(data))
    margin = 0.06 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.05
    lo, hi = lo - margin, hi + margin
    for name in panel.signals:
        early = np.asarray(values[name])[~after]
        if early.size and early.max() > hi:
            peak = int(np.argmax(early))
            text = (
                f"↑ {symbol_text(name)} up to {early[peak]:.3g} {units.get(name, '')} "
                f"at t = {times[~after][peak]:.3g} (start-up, off the scale)"
            )
            left = 0.15 if panel.inset is not None else 0.01  # right of the legend
            ax.annotate(text, (left, 0.97), xycoords="axes fraction", va="top", fontsize=7)
    if panel.inset is not None:
        hi = lo + (hi - lo) / (1 - INSET_SHARE)
    ax.set_ylim(lo, hi)


def _draw(ax, panel: Panel, values, times, result, shade, units: Mapping[str, str]) -> None:
    if panel.against is not None:
        ax.plot(values[panel.against], values[panel.signals[0]], "-", lw=0.8)
        ax.set_xlabel(_with_unit(panel.xlabel, units.get(panel.against, "")))
    else:
        if shade is not None:
            shade_modes(ax, result, shade)
        for name, style in zip(panel.signals, panel.styles):
            ax.plot(times, values[name], style, lw=1.0, label=symbol_text(name))
        ax.set_xlabel(_with_unit(panel.xlabel, units.get("t", "s")))
        ax.set_xlim(times[0], times[-1])
        _y_range(ax, panel, values, times, units)
        if len(panel.signals) > 1:
            where = "upper left" if panel.inset is not None else "upper right"
            ax.legend(loc=where, fontsize=8, framealpha=0.8)
    ax.set_ylabel(_with_unit(panel.ylabel, _shared_unit(panel.signals, units)))


def plot_panels(
    result: Result,
    panels: Sequence[Panel],
    path: str | os.PathLike,
    *,
    title: str = "",
    aliases: Mapping[str, str] | None = None,
    shade: str | None = "bit",
    samples: int = 4001,
    units: Mapping[str, str] | None = None,
) -> Figure:
    """Draw ``panels`` of a run one above the other and write the figure to ``path``.

    Parameters
    ----------
    result : Result
        A run that kept its dense output.
    panels : sequence of Panel
    path : path-like
        The file (PNG) to write.
    title : str
    aliases : mapping, optional
        The model's ``[outputs]``.
    shade : str or None
        The component whose modes shade the time panels (its stick, transition and slip).
    samples : int
        Uniform samples of the run (the solver's steps are added, so kinks are drawn sharp).
    units : mapping, optional
        The unit of each signal and of ``t`` (:func:`hybridrill.units.signal_units`), added
        to the axis labels.

    Returns
    -------
    matplotlib.figure.Figure
        The figure written (closed), for its axes: ``fig.axes[i]`` is panel ``i``, its inset
        among ``fig.axes[i].child_axes``.
    """
    units = units or {}
    times = np.union1d(np.linspace(result.t_start, result.t_final, samples), result.t)
    names: list[str] = []
    for panel in panels:
        for p in (panel, panel.inset):
            if p is not None:
                names.extend(p.signals)
                if p.against is not None:
                    names.append(p.against)
    values = signals(result, list(dict.fromkeys(names)), times, aliases)
    fig, axes = plt.subplots(len(panels), 1, figsize=(7.0, 2.6 * len(panels) + 0.4), squeeze=False)
    for ax, panel in zip(axes[:, 0], panels):
        _draw(ax, panel, values, times, result, shade, units)
        if panel.inset is not None:
            box = ax.inset_axes([0.6, 1 - INSET_SHARE + 0.04, 0.37, INSET_SHARE - 0.08])
            _draw(box, panel.inset, values, times, result, None, units)
            box.tick_params(labelsize=6)
            box.xaxis.label.set_size(7)
            box.yaxis.label.set_size(7)
    if shade is not None:
        handles = [
            matplotlib.patches.Patch(color=c, alpha=0.25, label=m) for m, c in MODE_COLOURS.items()
        ]
        fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return fig


def _kinds(model) -> dict[str, str]:
    """The physical kind of every signal of a model that has one (ports, and the states they
    give out: ``bit.omega`` is a speed)."""
    kinds: dict[str, str] = {}
    graph = getattr(model, "graph", None)
    if graph is not None:
        for name, sub in graph.components.items():
            for port in sub.outputs.values():
                kinds[f"{name}.{port.name}"] = port.kind
            for state, port in sub.state_ports().items():
                kinds[f"{name}.{state}"] = port.kind
    return kinds


def _modes_of(automaton, component: str) -> list[str]:
    """The modes of ``component`` of ``automaton`` (``"main"``: a raw automaton's)."""
    parts = getattr(automaton, "parts", None)
    if parts is None:
        return list(automaton.modes)
    return list(automaton.part(component).automaton.modes)


def mode_colours(modes: Sequence[str]) -> dict[str, ColorType]:
    """A colour for each mode: :data:`MODE_COLOURS` for the Karnopp modes, the others from a
    palette without those colours, in the order given (the same mode the same colour in
    every panel of a figure)."""
    palette = [plt.get_cmap("tab10")(i) for i in (0, 4, 5, 6, 7, 8, 9)]
    colours: dict[str, ColorType] = {}
    for mode in dict.fromkeys(modes):
        colour = MODE_COLOURS.get(mode)
        colours[mode] = colour if colour is not None else palette[len(colours) % len(palette)]
    return colours


def _switching(result: Result) -> list[str]:
    """The components whose mode changed in the run (all of them if none did)."""
    components = result.automaton.components
    return [c for c in components if len({s.label[c] for s in result.trace}) > 1] or list(
        components
    )


def _shaded(model, result: Result) -> str | None:
    """The component whose modes shade the time panels: the one of the model's stuck modes
    (``[analysis]``, a Karnopp bit), else the first whose mode changed, else none."""
    from .analysis import stick_modes

    chosen = stick_modes(model)
    if chosen is not None:
        return chosen[0]
    switching = [c for c in _switching(result) if len(_modes_of(result.automaton, c)) > 1]
    return switching[0] if switching else None


def _timeline(ax, result: Result, colours: Mapping[str, ColorType], time: str) -> None:
    components = _switching(result)
    shown: dict[str, ColorType] = {}
    for row, component in enumerate(components):
        for phase in component_phases(result.trace, component):
            ax.broken_barh(
                [(phase.t_start, phase.duration)], (row - 0.4, 0.8), color=colours[phase.mode]
            )
            shown[phase.mode] = colours[phase.mode]
    handles = [matplotlib.patches.Patch(color=c, label=m) for m, c in shown.items()]
    ax.legend(handles=handles, loc="upper right", fontsize=7, ncol=2, framealpha=0.8)
    ax.set_yticks(range(len(components)), components)
    ax.set_xlim(result.t_start, result.t_final)
    ax.set_xlabel(time)
    ax.set_title("mode timeline", fontsize=9)


def _groups(model, names: Sequence[str], units: Mapping[str, str]) -> dict[str, list[str]]:
    """The time panels of :func:`plot_run`: the signals by physical kind and unit, each group
    under its axis label (``speed (rad/s)``; a signal of no known kind under its own name)."""
    kinds = _kinds(model)
    groups: dict[tuple[str, str], list[str]] = {}
    for name in names:
        target = model.outputs.get(name, name)
        kind = kinds.get(target, "")
        if kind == "angle" and len(names) > 2:
            continue  # angles grow without bound: they say little against time
        groups.setdefault((kind, units.get(name, "")), []).append(name)
    labelled = {}
    for (kind, unit), members in groups.items():
        label = kind or ", ".join(members)
        labelled[f"{label} ({unit})" if unit else label] = members
    return labelled


def plot_run(model, result: Result, path: str | os.PathLike, *, samples: int = 4001) -> Figure:
    """Draw a run: its signals against time with the modes shaded, a mode timeline, and a
    phase portrait, and write the figure to ``path``.

    The signals are the model's ``[outputs]`` (its states if it has none), grouped by physical
    kind and unit (:func:`hybridrill.units.signal_units`: the components' ports and the file's
    ``[units]``), one panel per group, its axis labelled with the unit, sampled from the dense
    output (or, for a run that kept none, at the points it stored). The background shows the
    modes of the model's stuck component (``[analysis]``, the bit), else of the first
    component whose mode changed, raw automata included. The phase portrait is the bit torque
    against the bit speed where the model has them, else the second state against the first;
    a model of one state has none (the timeline takes the whole row).

    Returns
    -------
    matplotlib.figure.Figure
        The figure written (closed), for its axes.
    """
    from .units import signal_units, unit_text

    units = signal_units(model)
    names = list(model.outputs) or list(model.automaton.states)
    groups = _groups(model, names, units)
    shade = _shaded(model, result)
    if "omega_b" in model.outputs and "T_b" in model.outputs:
        portrait: tuple[str, ...] = ("omega_b", "T_b")
    else:
        portrait = tuple(model.automaton.states[:2])
    if len(portrait) < 2:
        portrait = ()
    wanted = list(dict.fromkeys([*names, *portrait]))
    if result.trajectory.interpolants is None:  # no dense output: the points the run stored
        times, values = stored_signals(result, wanted, None, model.outputs)
    else:
        times = np.union1d(np.linspace(result.t_start, result.t_final, samples), result.t)
        values = signals(result, wanted, times, model.outputs)
    modes = [m for c in _switching(result) for m in _modes_of(result.automaton, c)]
    colours = mode_colours([*(_modes_of(result.automaton, shade) if shade else ()), *modes])
    time = unit_text("time", {"time": units["t"]})
    fig = plt.figure(figsize=(9.0, 2.4 * len(groups) + 4.2))
    grid = fig.add_gridspec(len(groups) + 1, 2, height_ratios=[*[1] * len(groups), 1.4])
    for row, (label, members) in enumerate(groups.items()):
        ax = fig.add_subplot(grid[row, :])
        if shade is not None:
            shade_modes(ax, result, shade, colours)
        for name in members:
            ax.plot(times, values[name], lw=1.0, label=name)
        ax.set_xlim(result.t_start, result.t_final)
        ax.set_xlabel(time)
        ax.set_ylabel(label)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
    if shade is not None:
        whose = "the automaton" if shade == "main" else shade
        listed = ", ".join(_modes_of(result.automaton, shade))
        fig.axes[0].set_title(f"background: the mode of {whose} ({listed})", fontsize=8, loc="left")
    _timeline(fig.add_subplot(grid[-1, :] if not portrait else grid[-1, 0]), result, colours, time)
    if portrait:
        ax = fig.add_subplot(grid[-1, 1])
        ax.plot(values[portrait[0]], values[portrait[1]], lw=0.8)
        ax.set_xlabel(unit_text(portrait[0], units))
        ax.set_ylabel(unit_text(portrait[1], units))
        ax.set_title("phase portrait", fontsize=9)
    fig.suptitle(f"{model.name}: {result.status} at t = {result.t_final:g}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return fig
