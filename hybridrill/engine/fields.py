"""Reading the engine's structures without counting references: :func:`field`, :func:`borrow`.

A compiled function that reads an array field of a ``StructRef`` (``mo.inst``) takes a new
reference to it, and gives it back when done: two atomic operations per read, which LLVM cannot
remove where a call comes between them. On the hot path (a flow evaluation reads a dozen
fields) they cost more than the arithmetic. The structures of a run are never changed while it
runs, and Python holds their arrays, so a read can *borrow* the array instead: :func:`field`
returns it as a view without an owner (a null meminfo), which numba never counts;
:func:`fields` reads several at once (``F, I, x = fields(run, "F I x")``).

The structures themselves are counted the same way: every call, inlined or not, that is given
a run or a model (or a tuple that holds one) takes a reference to it and gives it back, and so
does every read of ``run.model``: some thirty atomic operations per step of the native stepper,
more than its arithmetic on a small model. :func:`borrow` turns a structure into a
:class:`Borrowed` one, the bare pointer to its data, which numba does not count; the compiled
loop borrows its run once when it is called, and reads the run's model with
:func:`model_of`. :func:`field`, :func:`fields` and :func:`model_of` take either kind.
"""

from llvmlite import ir
from numba import types
from numba.core import cgutils, errors
from numba.core.extending import intrinsic, models, register_model
from numba.experimental.structref import _Utils

__all__ = ["field", "fields", "borrow", "model_of", "Borrowed"]


class Borrowed(types.Type):
    """A structure (:class:`~hybridrill.engine.state.Model` or ``Run``) read through the
    pointer to its data, without counting references: valid while its owner (the Python
    object that the compiled loop was called with) lives."""

    def __init__(self, struct):
        self.struct = struct
        super().__init__(name=f"Borrowed({struct})")


register_model(Borrowed)(models.OpaqueModel)


def _kind(structure):
    """The structure type of ``structure`` (borrowed or not)."""
    return structure.struct if isinstance(structure, Borrowed) else structure


def _pointer(context, builder, structure, value):
    """The pointer to the data of ``value``, a structure of type ``structure``."""
    if isinstance(structure, Borrowed):
        return value
    data = _Utils(context, builder, structure).get_data_pointer(value)
    return builder.bitcast(data, ir.IntType(8).as_pointer())


def _data(context, builder, structure, value):
    """The data of ``value`` (a structure of type ``structure``, borrowed or not)."""
    if not isinstance(structure, Borrowed):
        return _Utils(context, builder, structure).get_data_struct(value)
    kind = structure.struct.get_data_type()
    alloc = context.data_model_manager[kind].get_value_type()
    pointer = builder.bitcast(value, alloc.as_pointer())
    return cgutils.create_struct_proxy(kind)(context, builder, ref=pointer)


@intrinsic
def borrow(typingctx, structure):
    """``borrow(run)``: ``run`` (or a model) as a :class:`Borrowed` structure."""
    if not isinstance(structure, types.StructRef):
        raise errors.TypingError(f"expected a structure, got {structure}")

    def codegen(context, builder, signature, arguments):
        return _pointer(context, builder, structure, arguments[0])

    return Borrowed(structure)(structure), codegen


@intrinsic
def model_of(typingctx, run):
    """``model_of(run)``: the model of ``run`` (borrowed or not), borrowed."""
    kind = _kind(run).field_dict["model"]

    def codegen(context, builder, signature, arguments):
        model = _data(context, builder, run, arguments[0]).model
        return _pointer(context, builder, kind, model)

    return Borrowed(kind)(run), codegen


def _borrowed(context, builder, structure, value, name: str):
    kind = _kind(structure).field_dict[name]
    data = _data(context, builder, structure, value)
    array = context.make_array(kind)(context, builder, value=getattr(data, name))
    array.meminfo = cgutils.get_null_value(array.meminfo.type)
    return array._getvalue()


def _array_field(structure, name: str):
    kind = _kind(structure).field_dict[name]
    if not isinstance(kind, types.Array):
        raise TypeError(f"field {name!r} is not an array")
    return kind


@intrinsic
def fields(typingctx, structure, names):
    """``fields(structure, "a b c")``: the array fields ``a``, ``b``, ``c`` of ``structure``
    as a tuple, each borrowed (see :func:`field`)."""
    if not isinstance(names, types.StringLiteral):
        raise errors.RequireLiteralValue("the field names must be a string literal")
    wanted = names.literal_value.split()
    kinds = types.Tuple([_array_field(structure, name) for name in wanted])

    def codegen(context, builder, signature, arguments):
        values = [_borrowed(context, builder, structure, arguments[0], n) for n in wanted]
        return context.make_tuple(builder, kinds, values)

    return kinds(structure, names), codegen


@intrinsic
def field(typingctx, structure, name):
    """``field(structure, "name")``: the array field ``name`` of ``structure``, borrowed (see
    the module docstring)."""
    if not isinstance(name, types.StringLiteral):
        raise errors.RequireLiteralValue("the field name must be a string literal")
    kind = _array_field(structure, name.literal_value)

    def codegen(context, builder, signature, arguments):
        return _borrowed(context, builder, structure, arguments[0], name.literal_value)

    return kind(structure, name), codegen
