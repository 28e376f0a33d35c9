"""Arrays passed to compiled kernels by address.

A numba call checks and unboxes every array argument (about 50 ns each). The plant, the
observers and the VDC controller therefore hand their kernels one int64 array of the addresses
of their work arrays (and of Pinocchio's ``Data`` arrays), built once; a kernel rebuilds each
array with ``numba.carray(address(refs[i]), shape, dtype)``. The owner keeps every such array
alive and in place: it writes into them, never replaces them.

:func:`address` is an intrinsic: its code is generated into each kernel that calls it, so it
is deliberately the only compiled code outside the kernel modules (a three-line cast that has
no reason to change, which a stale on-disk cache of a caller would otherwise miss).
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def address(typingctx, value):
    """The ``void *`` of an integer address (inside a numba kernel)."""

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return types.voidptr(types.int64), codegen
