"""The decorator of the step loop's kernels: compiled once (cached on disk), and allocation-free.

``kernel`` is ``numba.njit(cache=True, _nrt=False)``. Without numba's reference-counting runtime
(NRT) a compiled function cannot allocate arrays, which a per-step kernel must not do anyway (it
works on preallocated arrays), and, what matters for speed, it passes arrays to the kernels it
calls without an atomic incref/decref per array argument: with NRT those cost ~5 ns each, about
0.5 us per step over the ~60 arrays that the fused loop hands to its kernels, as much as the
kernels' own arithmetic. (``_nrt`` is the option that numba's own ``register_jitable`` documents
for the same purpose.) A kernel that tries to allocate fails to compile, with numba's error.
"""

from __future__ import annotations

from numba import njit


def kernel(fn):
    """Compile ``fn`` as a step-loop kernel (nopython, cached, no allocation); callable from Python too."""
    return njit(cache=True, _nrt=False)(fn)
