"""Views of the shared read-only tables that the compiled kernel does not reference-count.

Every compiled function that receives the launch parameters increfs and decrefs each of their
arrays (numba's reference counting, an atomic operation), and every design of a batch shares the
same valve and gas tables: on two threads their counters bounce between the cores' caches, which
cost the real-gas model, with three more arrays, three times the ideal model's time per design.
A view made with ``numba.carray`` from the data pointer has no reference count; the batch
kernel builds one per table and lets the parameters hold those (the tables outlive the batch).
"""

from __future__ import annotations

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic, overload


def unowned(array: np.ndarray) -> np.ndarray:
    """The array itself in Python; compiled, a view of its data without a reference count."""
    return array


@intrinsic
def _pointer(typingctx, address):
    pointer = types.CPointer(types.float64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(pointer))

    return pointer(address), codegen


@overload(unowned)
def _unowned(array):
    def implementation(array):
        return numba.carray(_pointer(array.ctypes.data), array.shape)

    return implementation
