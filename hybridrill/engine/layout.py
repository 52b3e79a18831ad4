"""The layout of a model for the engine: instances, their slices, the wiring, the order.

A run sees a model (a raw :class:`~hybridrill.automaton.HybridAutomaton`, which is a component
of its own, or a :class:`~hybridrill.compose.Composition`) as **instances** of **definitions**:
each instance has a kernel (shared by every instance of its definition,
:func:`hybridrill.kernels.kernel_of`), a mode, and a slice of each of the run's vectors: the
state ``x``, the parameters ``p``, the inputs ``u``, the outputs ``y``, the branches ``s`` of
its surfaces, and the raw event functions ``r`` (its edges' guards, then its surfaces). Every
table here is a NumPy array, so that the engine, compiled once, runs any model:

``inst`` (per instance, columns :data:`INSTANCE_COLUMNS`)
    its definition and the offset and size of each of its slices;
``usrc``, ``udef`` (per input)
    the output that drives it (its index in ``y``) or -1, and its default;
``dmode``, ``dedge``, ``dsurf`` (per definition, padded)
    the kernels' mode, edge and surface tables (:class:`hybridrill.kernels.Kernel`);
``lmap``
    the synchronisation label of each instance's local labels (global label numbers);
``kern`` (per definition, its kernel's address)
    the address of the kernel's C function (:mod:`hybridrill.kernels.abi`);
``members``, ``bounds``, ``evaluator``
    the plan of the model's fused evaluator and its address (:mod:`hybridrill.kernels.fused`).

:class:`Layout` builds them and :attr:`Layout.tables` is the tuple the engine takes.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence

import numpy as np

from ..automaton import Automaton, HybridAutomaton
from ..compose import Composition
from ..errors import ModelError
from ..kernels.cache import Kernel, evaluator_of, kernel_of
from ..kernels.fused import plan

__all__ = ["Layout", "INSTANCE_COLUMNS", "layout_of"]

INSTANCE_COLUMNS: tuple[str, ...] = ("def", "xo", "nx", "po", "np", "uo", "nu", "yo", "ny")
INSTANCE_COLUMNS += ("so", "ns", "ro", "nr", "lo", "nl")
(I_DEF, I_XO, I_NX, I_PO, I_NP, I_UO, I_NU, I_YO, I_NY, I_SO, I_NS, I_RO, I_NR, I_LO, I_NL) = range(
    len(INSTANCE_COLUMNS)
)
MAX_EDGES = 63
"""The most edges a mode may have (the loop marks a mode's edges in the bits of an int64)."""
# the kernels' tables (hybridrill.kernels.cache.Kernel)
M_EDGES, M_SURFACES, M_INVARIANT = range(3)
E_TARGET, E_DIRECTION, E_PRIORITY, E_RESET, E_CONDITION, E_GUARD, E_SYNC, E_INDEX = range(8)
S_DYNAMIC, S_AFFINE, S_COUPLED, S_LOCAL = range(4)
TABLES: tuple[str, ...] = ("inst", "usrc", "udef", "dmode", "dedge", "dsurf", "lmap", "kern")
TABLES += ("members",)
TABLES += ("bounds", "evaluator")
"""The names of :attr:`Layout.tables`, in order."""


class Layout:
    """The engine's view of a model (see the module docstring).

    Parameters
    ----------
    automaton : Automaton
        A raw automaton (one instance, ``"main"``) or a composition.

    Attributes
    ----------
    automaton : Automaton
    names : tuple of str
        The instances (the automaton's components).
    kernels : list of Kernel
        One per definition.
    definition : numpy.ndarray
        The definition of each instance.
    tables : tuple
        What the engine takes (see the module docstring).
    n_x, n_p, n_u, n_y, n_s, n_r : int
        The sizes of the run's vectors.
    max_edges : int
        The most edges leaving a mode of any definition.
    sync_labels : tuple of str
        The synchronisation labels (their global numbers index this).
    """

    def __init__(self, automaton: Automaton):
        if automaton.inputs:
            raise ModelError(
                f"automaton {automaton.name!r} has inputs ({', '.join(automaton.inputs)}) that "
                "nothing drives; connect it in a port graph before simulating it"
            )
        if not automaton.states:
            raise ModelError(f"automaton {automaton.name!r} has no states to integrate")
        self.automaton = automaton
        self.composition = automaton if isinstance(automaton, Composition) else None
        composition = self.composition
        if composition is not None:
            parts = [p.automaton for p in composition.parts]
            self.names: tuple[str, ...] = composition.components
        elif isinstance(automaton, HybridAutomaton):
            parts = [automaton]
            self.names = ("main",)
        else:
            raise TypeError(f"cannot simulate a {type(automaton).__name__}")
        single = composition is None
        self.single = single
        kernels: list[Kernel] = []
        index: dict[str, int] = {}
        definition = []
        for a in parts:
            k = kernel_of(a)
            if k.key not in index:
                index[k.key] = len(kernels)
                kernels.append(k)
            definition.append(index[k.key])
        self.kernels = kernels
        self.definition = np.array(definition, dtype=np.int64)
        labels: dict[str, int] = {}
        inst = np.zeros((len(parts), len(INSTANCE_COLUMNS)), dtype=np.int64)
        lmap: list[int] = []
        sizes = dict.fromkeys(("x", "p", "u", "y", "s", "r"), 0)
        for i, d in enumerate(definition):
            k = kernels[d]
            counts = {
                "x": len(k.states),
                "p": len(k.parameters),
                "u": len(k.inputs),
                "y": len(k.outputs),
                "s": int(k.modes[:, 1].max(initial=0)),
                "r": k.max_raw,
            }
            row = [d]
            for name in ("x", "p", "u", "y", "s", "r"):
                row += [sizes[name], counts[name]]
                sizes[name] += counts[name]
            row += [len(lmap), len(k.sync)]
            lmap += [labels.setdefault(label, len(labels)) for label in k.sync]
            inst[i] = row
        self.n_x, self.n_p, self.n_u = sizes["x"], sizes["p"], sizes["u"]
        self.n_y, self.n_s, self.n_r = sizes["y"], sizes["s"], sizes["r"]
        self.sync_labels = tuple(labels)
        self.inst = inst
        self.max_edges = max(int(k.modes[:, 0].max(initial=0)) for k in kernels)
        if self.max_edges > MAX_EDGES:  # the loop keeps a mode's edges as bits of one integer
            worst = max(kernels, key=lambda k: int(k.modes[:, 0].max(initial=0)))
            raise ModelError(
                f"a mode of {worst.name!r} has {self.max_edges} edges; the event loop takes at "
                f"most {MAX_EDGES} per mode"
            )
        usrc = np.full(self.n_u, -1, dtype=np.int64)
        udef = np.zeros(self.n_u)
        if composition is None:
            levels = [(0, o, 0) for o in range(len(kernels[0].outputs))]
        else:
            position = {name: i for i, name in enumerate(self.names)}
            levels = [
                (position[c], kernels[definition[position[c]]].outputs.index(o), level)
                for (c, o), level in composition.levels.items()
            ]
            graph = composition.graph
            for i, part in enumerate(composition.parts):
                k = kernels[definition[i]]
                subsystem = graph.subsystem(part.name)
                for q, name in enumerate(k.inputs):
                    driver = graph.driver(part.name, name)
                    slot = inst[i, I_UO] + q
                    if driver is None:
                        udef[slot] = subsystem.inputs[name].default
                    else:
                        j = position[driver[0]]
                        source = kernels[definition[j]].outputs.index(driver[1])
                        usrc[slot] = inst[j, I_YO] + source
        self.plan = plan(
            levels,
            definition,
            [len(k.states) for k in kernels],
            [k.max_raw if int(k.modes[:, :2].sum()) else 0 for k in kernels],
            inst,
            usrc,
            [k.copies for k in kernels],
        )
        self.tables = (
            inst,
            usrc,
            udef,
            _stack([k.modes for k in kernels], 0),
            _stack([k.edges for k in kernels], -1),
            _stack([k.surfaces for k in kernels], 0),
            np.array(lmap + [0], dtype=np.int64),
            np.array([[k.address] for k in kernels], dtype=np.int64),
            self.plan.members,
            self.plan.bounds,
            np.array([evaluator_of(self.plan, kernels, automaton.name)], dtype=np.int64),
        )
        self._mode_index = [
            {name: m for m, name in enumerate(kernels[d].mode_names)} for d in definition
        ]

    # -- what a run gives -----------------------------------------------------------------
    def parameters(self, values: Mapping[str, float]) -> np.ndarray:
        """The instances' parameter vector for the automaton's parameter ``values``."""
        if self.composition is None:
            return np.array([float(values[n]) for n in self.automaton.parameters])
        return self.composition.part_values(values)

    def mode_vector(self, key: Hashable) -> np.ndarray:
        """The mode of each instance for the automaton's mode ``key``.

        Raises
        ------
        ModelError
            For an unknown mode.
        """
        names = (key,) if self.composition is None else self.composition.check_key(key)
        try:
            modes = [self._mode_index[i][name] for i, name in enumerate(names)]
        except (KeyError, TypeError):
            self.automaton.mode(key)  # raises with the automaton's message
            raise
        return np.array(modes, dtype=np.int64)

    def mode_key(self, modes: Sequence[int]) -> Hashable:
        """The automaton's key of a mode vector."""
        names = tuple(
            self.kernels[d].mode_names[m] for d, m in zip(self.definition.tolist(), modes)
        )
        return names[0] if self.single else names

    def label(self, modes: Sequence[int]) -> dict[str, str]:
        """A mode vector as ``{component: mode name}``."""
        return {
            name: self.kernels[d].mode_names[m]
            for name, d, m in zip(self.names, self.definition.tolist(), list(modes))
        }

    def kernel(self, instance: int) -> Kernel:
        """The kernel of ``instance``."""
        return self.kernels[self.definition[instance]]

    def mode_name(self, instance: int, mode: int) -> str:
        return self.kernel(instance).mode_names[mode]

    def edge_label(self, instance: int, mode: int, j: int) -> str:
        """The label of edge ``j`` of ``mode`` of ``instance`` in the automaton's terms
        (``component.edge`` in a composition)."""
        a = self.part(instance)
        edge = a.edges[self.kernel(instance).edges[mode, j, E_INDEX]]
        return edge.label if self.single else f"{self.names[instance]}.{edge.label}"

    def part(self, instance: int) -> HybridAutomaton:
        """The definition's automaton of ``instance``."""
        if self.composition is None:
            assert isinstance(self.automaton, HybridAutomaton)  # by __init__
            return self.automaton
        return self.composition.parts[instance].automaton


def _stack(arrays: Sequence[np.ndarray], fill: int) -> np.ndarray:
    """Arrays of one rank, padded with ``fill`` to a common shape and stacked."""
    shape = tuple(max(a.shape[k] for a in arrays) for k in range(arrays[0].ndim))
    out = np.full((len(arrays), *shape), fill, dtype=np.int64)
    for d, a in enumerate(arrays):
        out[d][tuple(slice(0, n) for n in a.shape)] = a
    return out


def layout_of(automaton: Automaton) -> Layout:
    """The layout of ``automaton``, made on first use and kept for it."""
    found = automaton.__dict__.get("_layout")
    if found is None:
        found = automaton.__dict__["_layout"] = Layout(automaton)
    return found
