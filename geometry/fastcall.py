"""Low-overhead numeric calls of CasADi functions through bound numpy buffers."""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

from geometry.rotations import Array


class BufferedFunction:
    """Calls a CasADi ``Function`` with dense inputs/outputs through ``Function.buffer``.

    Avoids the DM conversions of an ordinary call (≈10× less overhead). Outputs are returned
    as fresh numpy arrays (dense, Fortran order reshaped to the output's shape). One buffer
    set per thread, so instances can be shared between threads.
    """

    def __init__(self, fun: ca.Function) -> None:
        self.fun = fun
        self._local = threading.local()
        self._in_shapes = [fun.size_in(i) for i in range(fun.n_in())]
        self._out_shapes = [fun.size_out(i) for i in range(fun.n_out())]
        for i in range(fun.n_out()):
            if fun.nnz_out(i) != int(np.prod(self._out_shapes[i])):
                raise ValueError(f"output {i} of {fun.name()} must be dense")

    @property
    def in_shapes(self) -> list[tuple[int, int]]:
        """The ``(rows, columns)`` of every input."""
        return list(self._in_shapes)

    def _buffers(self) -> tuple[list[Array], list[Array], object]:
        """This thread's ``(inputs, outputs, evaluate)``, bound on its first call."""
        buf, ev = self.fun.buffer()
        ins = [np.zeros(int(np.prod(s))) for s in self._in_shapes]
        outs = [np.zeros(int(np.prod(s))) for s in self._out_shapes]
        for i, a in enumerate(ins):
            buf.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]
        for i, a in enumerate(outs):
            buf.set_res(i, memoryview(a))  # type: ignore[call-arg, arg-type]
        # views in CasADi's column-major layout: copying in and out is one assignment
        views = (
            [_view(a, s) for a, s in zip(ins, self._in_shapes, strict=True)],
            [_view(a, s) for a, s in zip(outs, self._out_shapes, strict=True)],
            ev,
        )
        self._local.buf, self._local.bound = buf, views
        return views

    def __call__(self, *args: Array | float) -> tuple[Array, ...]:
        try:
            ins, outs, ev = self._local.bound
        except AttributeError:  # this thread's first call
            ins, outs, ev = self._buffers()
        for dst, src in zip(ins, args, strict=True):
            try:
                dst[...] = src
            except ValueError:  # another layout of the same size, e.g. a column (k, 1)
                dst[...] = np.reshape(src, dst.shape, order="F")
        ev()
        return tuple(map(np.ndarray.copy, outs))


def _view(flat: Array, shape: tuple[int, int]) -> Array:
    """``flat`` as a column-major ``shape`` view, or itself for a column vector."""
    return flat if shape[1] == 1 else flat.reshape(shape, order="F")
