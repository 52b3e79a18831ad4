"""The fused evaluator of a model: its kernels inlined, in the order of the port graph.

A model is evaluated many times per step (a flow evaluation per Runge-Kutta stage, its events
at every step), and a call of a kernel through its address per output and per instance costs
more than the arithmetic of most components. So the passes over a whole model
(:data:`PASSES`: the outputs, the flow, the rates, ...) are one function per model, the
**evaluator**, in which LLVM inlines the kernels' C functions:

* its **plan** (:class:`Plan`, :func:`plan`) lists the evaluation in groups: the outputs, level
  by level (an output's level is one more than the highest level of the outputs it depends on
  directly, so the outputs of one level are independent), each group one output of one
  definition for a list of instances; then the flows and the raw event functions, one group
  per definition; last, the instances whose inputs are gathered once more after all the
  outputs (those whose inputs the gathering before their own outputs does not leave final);
* :func:`evaluator` writes the evaluator in LLVM's IR (a loop per group over its instances,
  whose lists are data given at run time), links in the IR of the kernels it calls (kept with
  the kernels, :mod:`hybridrill.kernels.cache`), lets LLVM inline and optimise them, and
  compiles it, without numba: a new model costs LLVM's time only.

A large model's evaluator (beyond :data:`UNROLL` group members) depends on the definitions and
the sequence of groups, not on the number of instances: strings of 100 and of 1,000 inertias
share one; a small model's is unrolled, with its instances as constants. Its object code is kept
in the
kernel cache under the hash of what it depends on. Every pass computes what the kernels of the
instances compute, in the same order (:mod:`hybridrill.engine.model`).
"""

from __future__ import annotations

import hashlib
import os
import pathlib
import re
from collections.abc import Sequence
from dataclasses import dataclass

import llvmlite.binding as llvm
import numpy as np
from llvmlite import ir

from . import abi

__all__ = ["Plan", "plan", "evaluator", "PASSES"]

PASS_OUTPUTS, PASS_FLOW, PASS_RATES, PASS_SECOND, PASS_EXACT, PASS_RAW, PASS_RATES_AT = range(7)
PASSES = {
    "outputs": PASS_OUTPUTS,
    "flow": PASS_FLOW,
    "rates": PASS_RATES,
    "second": PASS_SECOND,
    "exact": PASS_EXACT,
    "raw": PASS_RAW,
    "rates_at": PASS_RATES_AT,
}
"""The passes of an evaluator, its argument ``what``:

``outputs``
    every output that an input reads into ``y`` in the port order, its inputs gathered from
    ``y`` into ``u`` before each (then every input);
``flow``
    ``outputs``, then every instance's flow into ``out``;
``rates``
    ``flow`` into ``xd``, every output's time derivative into ``yd`` (inputs' into ``ud``), and
    every instance's raw event functions' time derivatives into ``out``;
``second``
    the flow's time derivative into ``xdd``, the outputs' second derivatives into ``ydd``
    (``udd``); after ``rates``;
``exact``
    every output, wired or not, as written (not frozen) into ``y`` (``u`` gathered): what the
    user samples (:func:`hybridrill.engine.model.sample`);
``raw``
    quantity ``j`` (``EVENTS``, ``EVENT_RATES``, ``EVENT_RATES2``, ``SIZES``,
    ``CONDITIONS``) of every instance's raw event functions into ``out``;
``rates_at``
    ``rates`` without its ``flow``: the outputs (``y``, ``u``) and the flow (``xd``) are
    those a ``flow`` pass at the same instant and state left (the end of an integrator's step:
    its last stage).
"""
RAW = (abi.EVENTS, abi.EVENT_RATES, abi.EVENT_RATES2, abi.SIZES, abi.CONDITIONS)
HOT = (abi.OUTPUTS, abi.FLOW, abi.OUTPUT_RATES, abi.EVENTS, abi.EVENT_RATES, abi.EXACT_OUTPUTS)
"""The quantities evaluated at every stage or step, or at every sample of a signal, inlined;
the others (second derivatives, tolerances, conditions: at events only) call the kernel."""
UNROLL = 128
"""A plan of at most this many group members is unrolled (see :attr:`Plan.unrolled`): some
3x faster per component than the loops (5 against 17 ns per component and flow evaluation on
drillstring(20)), at a compile time that grows with the members (1.3 s for drillstring(20)'s
109), where the loops' stays at about 0.5 s whatever the size."""
# the columns of the layout's instance table (hybridrill.engine.layout.INSTANCE_COLUMNS)
C_DEF, C_XO, C_PO, C_UO, C_NU, C_YO, C_SO, C_RO, N_COLUMNS = 0, 1, 3, 5, 6, 7, 9, 11, 15


@dataclass(frozen=True)
class Plan:
    """The evaluation of a model, in groups (see the module docstring).

    Attributes
    ----------
    outputs : tuple of (int, int)
        Per output group: the definition and the output (its index in the definition).
    flows, raws : tuple of int
        The definitions of the flow groups and of the raw-event groups.
    members : numpy.ndarray
        The instances of every group, group after group (outputs, flows, raws).
    bounds : numpy.ndarray
        Where each group's instances start in ``members`` (and, last, their number).
    inst, usrc : numpy.ndarray
        The layout's instance table and wiring, which an unrolled evaluator has as constants.
    copies : tuple of int
        Per output group: the state its output is in every mode (its index among the
        definition's states), or -1. Its value is then a copy of the state, without a call of
        the kernel or a gathering of inputs.
    """

    outputs: tuple[tuple[int, int], ...]
    flows: tuple[int, ...]
    raws: tuple[int, ...]
    members: np.ndarray
    bounds: np.ndarray
    inst: np.ndarray
    usrc: np.ndarray
    copies: tuple[int, ...] = ()

    @property
    def gathered(self) -> int:
        """The group of the instances whose inputs are gathered after every output: the
        others' inputs were gathered before their last output, after all their drivers."""
        return len(self.outputs) + len(self.flows) + len(self.raws)

    @property
    def unrolled(self) -> bool:
        """Whether the evaluator names every instance (a small model: its loops unrolled,
        every offset a constant), rather than looping over the lists it is given."""
        return int(self.bounds[self.gathered]) <= UNROLL

    def key(self, kernels: Sequence[str]) -> str:
        """The name of the evaluator: the definitions' keys and the groups (and, unrolled,
        their instances)."""
        fixed = None
        if self.unrolled:
            fixed = (self.members.tolist(), self.inst.tolist(), self.usrc.tolist())
        text = repr((tuple(kernels), self.outputs, self.flows, self.raws, self.copies, fixed))
        return hashlib.sha256(text.encode()).hexdigest()[:24]


def plan(levels, definition, n_states, n_raw, inst, usrc, copies=None) -> Plan:
    """The plan of a model.

    Parameters
    ----------
    levels : sequence of (int, int, int)
        Every output as ``(instance, output, level)``.
    definition : sequence of int
        The definition of each instance.
    n_states, n_raw : sequence of int
        Each definition's number of states and of raw event functions.
    inst, usrc : numpy.ndarray
        The layout's instance table and wiring.
    copies : sequence of sequence of int, optional
        Per definition and output, the state the output is (:attr:`Plan.copies`), or -1.
    """
    ranked = sorted(levels, key=lambda e: (e[2], definition[e[0]], e[1], e[0]))
    outputs: list[tuple[int, int]] = []
    members: list[int] = []
    bounds: list[int] = []
    last = None
    for i, o, level in ranked:
        if (level, definition[i], o) != last:
            outputs.append((definition[i], o))
            bounds.append(len(members))
            last = (level, definition[i], o)
        members.append(i)
    flows = [d for d in range(len(n_states)) if n_states[d]]
    raws = [d for d in range(len(n_raw)) if n_raw[d]]
    for d in (*flows, *raws):
        bounds.append(len(members))
        members.extend(i for i, di in enumerate(definition) if di == d)
    bounds.append(len(members))
    members.extend(_gathered_last(levels, definition, inst, usrc, copies))
    bounds.append(len(members))
    return Plan(
        tuple(outputs),
        tuple(flows),
        tuple(raws),
        np.array(members + [0], dtype=np.int64),
        np.array(bounds, dtype=np.int64),
        inst,
        usrc,
        tuple(copies[d][o] if copies is not None else -1 for d, o in outputs),
    )


def _gathered_last(levels, definition, inst, usrc, copies) -> list[int]:
    """The instances whose inputs must be gathered after all the outputs: those that have no
    output gathering its inputs before it in every pass (an output some input reads, not a
    copy of a state), or whose last such output comes before one of its drivers (a driver
    of its level or higher). The others' inputs are final once their last output is."""
    wired = {int(r) for r in np.asarray(usrc).tolist() if r >= 0}
    level_of = {int(inst[i, C_YO]) + o: level for i, o, level in levels}
    last: dict[int, int] = {}
    for i, o, level in levels:
        copy = copies[definition[i]][o] if copies is not None else -1
        if copy < 0 and int(inst[i, C_YO]) + o in wired:
            last[i] = max(last.get(i, -1), level)
    out = []
    for i in range(len(definition)):
        uo, nu = int(inst[i, C_UO]), int(inst[i, C_NU])
        drivers = [level_of[int(r)] for r in np.asarray(usrc)[uo : uo + nu].tolist() if r >= 0]
        if nu and (i not in last or any(level >= last[i] for level in drivers)):
            out.append(i)
    return out


_I64 = ir.IntType(64)
_F64 = ir.DoubleType()
_PD = _F64.as_pointer()
_PI = _I64.as_pointer()
_ARGS: tuple[str, ...] = ("what", "j", "n_u", "t", "x", "xd", "xdd", "u", "ud", "udd", "y")
_ARGS += ("yd", "ydd", "s")
_ARGS += ("m", "p", "out", "inst", "usrc", "udef", "members", "bounds")
_TYPES = [_I64, _I64, _I64, _F64] + [_PD] * 10 + [_PI, _PD, _PD, _PI, _PI, _PD, _PI, _PI]
SIGNATURE = ir.FunctionType(ir.VoidType(), _TYPES)
"""The C signature of an evaluator: ``evaluator(what, j, n_u, t, x, xd, xdd, u, ud, udd, y, yd,
ydd, s, m, p, out, inst, usrc, udef, members, bounds)``: pass ``what`` (:data:`PASSES`) with
the run's vectors, ``n_u`` inputs, the layout's ``inst``, ``usrc``, ``udef``
(:mod:`hybridrill.engine.layout`) and the plan's ``members`` and ``bounds``. The vectors must
not overlap (they are ``noalias``), but for ``out`` in a pass that does not use it."""
_KERNEL = ir.FunctionType(ir.VoidType(), [_I64, _I64, _I64, _F64] + [_PD] * 9)


class _Writer:
    """The IR of one evaluator (see :func:`evaluator`)."""

    def __init__(self, p: Plan, kernels):
        self.plan, self.kernels = p, kernels
        self.module = ir.Module(name="hybridrill_evaluator")
        self.called: dict[int, ir.Function] = {}  # the kernel of each definition called
        self.function = ir.Function(self.module, SIGNATURE, name="evaluator")
        for argument in self.function.args:  # the vectors do not overlap (see SIGNATURE)
            if isinstance(argument.type, ir.PointerType):
                argument.add_attribute("noalias")
        self.a = dict(zip(_ARGS, self.function.args))
        self.wired = {int(r) for r in p.usrc.tolist() if r >= 0}  # the outputs inputs read
        self.b = ir.IRBuilder(self.function.append_basic_block("entry"))

    def kernel(self, d: int) -> ir.Function:
        """The kernel of definition ``d``, declared (its IR is linked in later)."""
        if d not in self.called:
            self.called[d] = ir.Function(self.module, _KERNEL, name=self.kernels[d].ir[1])
        return self.called[d]

    def loop(self, start, stop, body) -> None:
        """``for k in range(start, stop): body(k)``."""
        b = self.b
        before = b.block
        head = self.function.append_basic_block("loop")
        inside = self.function.append_basic_block("body")
        after = self.function.append_basic_block("next")
        b.branch(head)
        b.position_at_end(head)
        k = b.phi(_I64)
        k.add_incoming(start, before)
        b.cbranch(b.icmp_signed("<", k, stop), inside, after)
        b.position_at_end(inside)
        body(k)
        k.add_incoming(b.add(k, _I64(1)), b.block)
        b.branch(head)
        b.position_at_end(after)

    def at(self, vector, index):
        return self.b.load(self.b.gep(vector, [index]))

    def gather(self, start, stop, source, target, defaults: bool) -> None:
        """Inputs ``start`` to ``stop`` from the outputs that drive them (constants of an
        unrolled plan: the wiring too)."""
        b, a = self.b, self.a
        if self.plan.unrolled:
            for q in range(start, stop):
                r = int(self.plan.usrc[q])
                if r >= 0:
                    value = self.at(source, _I64(r))
                else:
                    value = self.at(a["udef"], _I64(q)) if defaults else _F64(0.0)
                b.store(value, b.gep(target, [_I64(q)]))
            return

        def body(q):
            r = self.at(a["usrc"], q)
            driven = b.icmp_signed(">=", r, _I64(0))
            safe = b.select(driven, r, _I64(0))
            value = self.at(source, safe)
            default = self.at(a["udef"], q) if defaults else _F64(0.0)
            b.store(b.select(driven, value, default), b.gep(target, [q]))

        self.loop(start, stop, body)

    def group(self, g: int, body) -> None:
        """``body(row, i)`` for each instance ``i`` of group ``g`` (``row``: a pointer to its
        row of the instance table)."""
        a, b, p = self.a, self.b, self.plan
        if p.unrolled:
            for i in p.members[p.bounds[g] : p.bounds[g + 1]].tolist():
                body(i, _I64(i))
            return
        start = self.at(a["bounds"], _I64(g))
        stop = self.at(a["bounds"], _I64(g + 1))

        def each(k):
            i = self.at(a["members"], k)
            row = b.gep(a["inst"], [b.mul(i, _I64(N_COLUMNS))])
            body(row, i)

        self.loop(start, stop, each)

    def column(self, row, c):
        """Column ``c`` of the instance table for ``row`` (an unrolled plan's row is the
        instance's number, and the value a constant)."""
        if isinstance(row, int):
            return _I64(int(self.plan.inst[row, c]))
        return self.at(row, _I64(c))

    def call(self, d, what, j, row, i, vectors, out, column, plus=0) -> None:
        """A call of definition ``d``'s quantity ``what`` for the instance of ``row``."""
        a, b = self.a, self.b
        col = lambda c: self.column(row, c)  # noqa: E731
        xo, uo, po, so = col(C_XO), col(C_UO), col(C_PO), col(C_SO)
        x, xd, xdd, u, ud, udd = (a[v] for v in vectors)
        offset = col(column)
        if plus:
            offset = b.add(offset, _I64(plus))
        pointers = [b.gep(x, [xo]), b.gep(xd, [xo]), b.gep(xdd, [xo]), b.gep(u, [uo])]
        pointers += [b.gep(ud, [uo]), b.gep(udd, [uo]), b.gep(a["p"], [po])]
        pointers += [b.gep(a["s"], [so]), b.gep(a[out], [offset])]
        mode = self.at(a["m"], i)
        cold = () if what in HOT else ("noinline",)  # a call of its own: less to compile
        b.call(self.kernel(d), [_I64(what), mode, j, a["t"], *pointers], attrs=cold)

    def outputs(self, what, vectors, y, source, target, defaults, wired=True) -> None:
        """Every output (``wired``: only those some input reads) into ``y``, with its
        instance's inputs gathered before it; then every input."""
        a, p = self.a, self.plan
        for g, (d, o) in enumerate(p.outputs):
            members = p.members[p.bounds[g] : p.bounds[g + 1]].tolist()
            if wired and not any(int(p.inst[i, C_YO]) + o in self.wired for i in members):
                continue

            copy = p.copies[g] if p.copies and what in (abi.OUTPUTS, abi.EXACT_OUTPUTS) else -1

            def body(row, i, d=d, o=o, copy=copy):
                if copy >= 0:  # a state: copied, no inputs needed
                    if isinstance(row, int) and wired:
                        if int(self.plan.inst[row, C_YO]) + o not in self.wired:
                            return
                    self.copy(row, a[vectors[0]], copy, a[y], o)
                    return
                if isinstance(row, int):
                    if wired and int(self.plan.inst[row, C_YO]) + o not in self.wired:
                        return
                self.inputs_of(row, a[source], a[target], defaults)
                self.call(d, what, _I64(o), row, i, vectors, y, C_YO, o)

            self.group(g, body)
        # the inputs not final yet
        self.group(p.gathered, lambda row, i: self.inputs_of(row, a[source], a[target], defaults))

    def inputs_of(self, row, source, target, defaults: bool) -> None:
        """Gather the inputs of the instance of ``row``."""
        if isinstance(row, int):
            uo, nu = (int(self.plan.inst[row, c]) for c in (C_UO, C_NU))
            self.gather(uo, uo + nu, source, target, defaults)
        else:
            uo, nu = self.at(row, _I64(C_UO)), self.at(row, _I64(C_NU))
            self.gather(uo, self.b.add(uo, nu), source, target, defaults)

    def copy(self, row, x, k: int, y, o: int) -> None:
        """``y[yo + o] = x[xo + k]`` for the instance of ``row``."""
        b = self.b
        xo, yo = self.column(row, C_XO), self.column(row, C_YO)
        value = self.at(x, b.add(xo, _I64(k)))
        b.store(value, b.gep(y, [b.add(yo, _I64(o))]))

    def each(self, groups, first, what, j, vectors, out, column) -> None:
        for n, d in enumerate(groups):
            self.group(
                first + n, lambda row, i, d=d: self.call(d, what, j, row, i, vectors, out, column)
            )

    def write(self) -> ir.Module:
        b, a, p = self.b, self.a, self.plan
        n_out = len(p.outputs)
        plain = ("x", "x", "x", "u", "u", "u")
        rated = ("x", "xd", "xd", "u", "ud", "ud")
        second = ("x", "xd", "xdd", "u", "ud", "udd")
        blocks = {w: self.function.append_basic_block(name) for name, w in PASSES.items()}
        done = self.function.append_basic_block("done")
        switch = b.switch(a["what"], done)
        for w, block in blocks.items():
            switch.add_case(_I64(w), block)
        flows, raws = n_out, n_out + len(p.flows)
        zero = _I64(0)
        for w, block in blocks.items():
            b.position_at_end(block)
            if w in (PASS_OUTPUTS, PASS_FLOW, PASS_RATES):
                self.outputs(abi.OUTPUTS, plain, "y", "y", "u", True)
            if w == PASS_FLOW:
                self.each(p.flows, flows, abi.FLOW, zero, plain, "out", C_XO)
            if w == PASS_RATES:
                self.each(p.flows, flows, abi.FLOW, zero, plain, "xd", C_XO)
            if w in (PASS_RATES, PASS_RATES_AT):
                self.outputs(abi.OUTPUT_RATES, rated, "yd", "yd", "ud", False)
                self.each(p.raws, raws, abi.EVENT_RATES, zero, rated, "out", C_RO)
            if w == PASS_SECOND:
                self.each(p.flows, flows, abi.FLOW_RATES, zero, rated, "xdd", C_XO)
                self.outputs(abi.OUTPUT_RATES2, second, "ydd", "ydd", "udd", False)
            if w == PASS_EXACT:
                self.outputs(abi.EXACT_OUTPUTS, plain, "y", "y", "u", True, wired=False)
            if w == PASS_RAW:
                inner = self.function.append_basic_block("raw_done")
                which = b.switch(a["j"], inner)
                for quantity in RAW:
                    case = self.function.append_basic_block(f"raw{quantity}")
                    which.add_case(_I64(quantity), case)
                    b.position_at_end(case)
                    self.each(p.raws, raws, quantity, zero, second, "out", C_RO)
                    b.branch(inner)
                b.position_at_end(inner)
            b.branch(done)
        b.position_at_end(done)
        b.ret_void()
        return self.module


_ENGINES: dict[str, llvm.ExecutionEngine] = {}
_TARGET: list = []


def _target_machine():
    if not _TARGET:
        llvm.initialize_native_target()
        llvm.initialize_native_asmprinter()
        target = llvm.Target.from_default_triple()
        _TARGET.append(
            target.create_target_machine(
                opt=3, cpu=llvm.get_host_cpu_name(), features=llvm.get_host_cpu_features().flatten()
            )
        )
    return _TARGET[0]


def _inlinable(text: str) -> str:
    """A kernel's IR with its inner function free to be inlined: numba's ``cfunc`` wrapper
    calls the function it wraps with a ``noinline`` call-site attribute, which would keep
    every kernel a call of its own (and the evaluator some six times slower)."""
    return re.sub(r"\{ noinline \}", "{ alwaysinline }", text)


def evaluator(p: Plan, kernels, folder: pathlib.Path, key: str) -> tuple[int, bool]:
    """The address of the evaluator of plan ``p`` over ``kernels`` (one per definition, in
    order), named ``key`` (:meth:`Plan.key`), and whether it was compiled now (else loaded
    from ``folder`` or this process)."""
    tm = _target_machine()
    if key in _ENGINES:
        return _ENGINES[key].get_function_address("evaluator"), False
    path = folder / f"hybridrill_evaluator_{key}-{llvm.get_host_cpu_name()}.o"
    engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), tm)
    compiled = False
    if path.exists():
        engine.add_object_file(llvm.ObjectFileRef.from_data(path.read_bytes()))
    else:
        writer = _Writer(p, kernels)
        module = llvm.parse_assembly(str(writer.write()))
        for d in writer.called:
            module.link_in(llvm.parse_assembly(_inlinable(kernels[d].ir[0])))
        for f in module.functions:  # the kernels are the evaluator's own: inline them
            if f.name != "evaluator" and not f.is_declaration:
                f.linkage = "internal"
        options = llvm.create_pipeline_tuning_options(speed_level=3)
        # the loops over a group's instances gather and scatter through the layout's tables:
        # vectorising or unrolling them gains nothing and costs most of the compile time
        options.loop_vectorization = options.slp_vectorization = False
        options.loop_unrolling = False
        builder = llvm.create_pass_builder(tm, options)
        builder.getModulePassManager().run(module, builder)
        data = tm.emit_object(module)
        partial = path.with_suffix(f".{os.getpid()}.tmp")
        partial.write_bytes(data)
        partial.replace(path)
        engine.add_object_file(llvm.ObjectFileRef.from_data(data))
        compiled = True
    engine.finalize_object()
    _ENGINES[key] = engine
    return engine.get_function_address("evaluator"), compiled
