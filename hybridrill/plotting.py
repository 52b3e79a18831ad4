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
    from matplotlib.typing import ColorType

__all__ = [
    "Panel",
    "MODE_COLOURS",
    "CLASS_COLOURS",
    "shade_modes",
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
    against : str or None
        The signal on the horizontal axis of a phase portrait.
    xlabel : str
    inset : Panel or None
        A small phase portrait drawn inside this panel (the paper's "small box").
    styles : sequence of str
        Line styles, one per signal (the paper draws its second signal dashed).
    """

    signals: Sequence[str]
    ylabel: str
    against: str | None = None
    xlabel: str = "Time (s)"
    inset: Panel | None = None
    styles: Sequence[str] = field(default_factory=lambda: ("-", "--", ":"))


def shade_modes(ax, result: Result, component: str, colours: Mapping[str, str] = MODE_COLOURS):
    """Shade the background of ``ax`` by the mode of ``component`` over time."""
    for phase in component_phases(result.trace, component):
        colour = colours.get(phase.mode)
        if colour is not None:
            ax.axvspan(phase.t_start, phase.t_end, color=colour, alpha=0.12, lw=0)


def _draw(ax, panel: Panel, values, times, result, shade: str | None) -> None:
    if panel.against is not None:
        ax.plot(values[panel.against], values[panel.signals[0]], "-", lw=0.8)
        ax.set_xlabel(panel.xlabel)
    else:
        if shade is not None:
            shade_modes(ax, result, shade)
        for name, style in zip(panel.signals, panel.styles):
            ax.plot(times, values[name], style, lw=1.0, label=name)
        ax.set_xlabel(panel.xlabel)
        ax.set_xlim(times[0], times[-1])
        if len(panel.signals) > 1:
            where = "lower right" if panel.inset is not None else "upper right"
            ax.legend(loc=where, fontsize=8, framealpha=0.8)
    ax.set_ylabel(panel.ylabel)


def plot_panels(
    result: Result,
    panels: Sequence[Panel],
    path: str | os.PathLike,
    *,
    title: str = "",
    aliases: Mapping[str, str] | None = None,
    shade: str | None = "bit",
    samples: int = 4001,
) -> None:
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
    """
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
        _draw(ax, panel, values, times, result, shade)
        if panel.inset is not None:
            box = ax.inset_axes([0.62, 0.55, 0.33, 0.4])
            _draw(box, panel.inset, values, times, result, None)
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


def _kinds(model) -> dict[str, str]:
    """The physical kind of every signal of a model that has one (ports, speeds, angles)."""
    kinds: dict[str, str] = {}
    graph = getattr(model, "graph", None)
    if graph is not None:
        for name, sub in graph.components.items():
            for port in sub.outputs.values():
                kinds[f"{name}.{port.name}"] = port.kind
    for state in model.automaton.states:
        if state.endswith(("omega", "speed")):
            kinds.setdefault(state, "speed")
        elif state.endswith(("phi", "angle")):
            kinds.setdefault(state, "angle")
    return kinds


def _timeline(ax, result: Result) -> None:
    components = [
        c for c in result.automaton.components if len({s.label[c] for s in result.trace}) > 1
    ] or list(result.automaton.components)
    palette = [plt.get_cmap("tab10")(i) for i in (0, 4, 5, 6, 7, 8, 9)]  # not the mode colours
    seen: dict[str, int] = {}
    legend: dict[str, ColorType] = {}
    for row, component in enumerate(components):
        for phase in component_phases(result.trace, component):
            colour: ColorType | None = MODE_COLOURS.get(phase.mode)
            if colour is None:
                colour = palette[seen.setdefault(phase.mode, len(seen)) % len(palette)]
            ax.broken_barh([(phase.t_start, phase.duration)], (row - 0.4, 0.8), color=colour)
            legend[phase.mode] = colour
    handles = [matplotlib.patches.Patch(color=c, label=m) for m, c in legend.items()]
    ax.legend(handles=handles, loc="upper right", fontsize=7, ncol=2, framealpha=0.8)
    ax.set_yticks(range(len(components)), components)
    ax.set_xlim(result.t_start, result.t_final)
    ax.set_xlabel("Time")
    ax.set_title("mode timeline", fontsize=9)


def plot_run(model, result: Result, path: str | os.PathLike, *, samples: int = 4001) -> None:
    """Draw a run: its signals against time with the modes shaded, a mode timeline, and a
    phase portrait, and write the figure to ``path``.

    The signals are the model's ``[outputs]`` (its states if it has none), grouped by physical
    kind (speeds, torques, ...), one panel per kind, sampled from the dense output (or, for a
    run that kept none, at the points it stored). The phase portrait is the bit torque against
    the bit speed where the model has them, else the second state against the first.
    """
    names = list(model.outputs) or list(model.automaton.states)
    kinds = _kinds(model)
    groups: dict[str, list[str]] = {}
    for name in names:
        kind = kinds.get(model.outputs.get(name, name), "value")
        if kind == "angle" and len(names) > 2:
            continue  # angles grow without bound: they say little against time
        groups.setdefault(kind, []).append(name)
    shade = "bit" if "bit" in model.automaton.components else None
    if "omega_b" in model.outputs and "T_b" in model.outputs:
        portrait = ("omega_b", "T_b")
    else:
        portrait = tuple(model.automaton.states[:2])
    wanted = list(dict.fromkeys([*names, *portrait]))
    if result.trajectory.interpolants is None:  # no dense output: the points the run stored
        times, values = stored_signals(result, wanted, None, model.outputs)
    else:
        times = np.union1d(np.linspace(result.t_start, result.t_final, samples), result.t)
        values = signals(result, wanted, times, model.outputs)
    fig = plt.figure(figsize=(9.0, 2.4 * len(groups) + 4.2))
    grid = fig.add_gridspec(len(groups) + 1, 2, height_ratios=[*[1] * len(groups), 1.4])
    for row, (kind, members) in enumerate(groups.items()):
        ax = fig.add_subplot(grid[row, :])
        if shade is not None:
            shade_modes(ax, result, shade)
        for name in members:
            ax.plot(times, values[name], lw=1.0, label=name)
        ax.set_xlim(result.t_start, result.t_final)
        ax.set_ylabel(kind)
        ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
    _timeline(fig.add_subplot(grid[-1, 0]), result)
    ax = fig.add_subplot(grid[-1, 1])
    if len(portrait) == 2:
        ax.plot(values[portrait[0]], values[portrait[1]], lw=0.8)
        ax.set_xlabel(portrait[0])
        ax.set_ylabel(portrait[1])
    ax.set_title("phase portrait", fontsize=9)
    fig.suptitle(f"{model.name}: {result.status} at t = {result.t_final:g}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
