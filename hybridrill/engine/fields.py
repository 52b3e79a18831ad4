"""Reading a field of the engine's structures without counting references: :func:`field`.

A compiled function that reads an array field of a ``StructRef`` (``mo.inst``) takes a new
reference to it, and gives it back when done: two atomic operations per read, which LLVM cannot
remove where a call comes between them. On the hot path (a flow evaluation reads a dozen
fields) they cost more than the arithmetic. The structures of a run are never changed while it
runs, and Python holds their arrays, so a read can *borrow* the array instead: :func:`field`
returns it as a view without an owner (a null meminfo), which numba never counts;
:func:`fields` reads several at once (``F, I, x = fields(run, "F I x")``).
"""

from numba import types
from numba.core import cgutils, errors
from numba.core.extending import intrinsic
from numba.experimental.structref import _Utils

__all__ = ["field", "fields"]


def _borrowed(context, builder, structure, value, name: str):
    kind = structure.field_dict[name]
    data = _Utils(context, builder, structure).get_data_struct(value)
    array = context.make_array(kind)(context, builder, value=getattr(data, name))
    array.meminfo = cgutils.get_null_value(array.meminfo.type)
    return array._getvalue()


def _array_field(structure, name: str):
    kind = structure.field_dict[name]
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
