"""One BLAS thread for the slab model's dense products and solves.

The slab model's factorisations, triangular solves and products run on one BLAS and
LAPACK thread: the numbers are then the same to the bit whatever the machine's cores and
thread settings (OpenBLAS's threaded LU and products round differently: 5e-13 relative in
the influence functions with two threads), many small block-size products do not wait
for each other (two threads made 181 right-hand sides 20x slower, 4 s against 0.2 s), and
a study's client building slab models beside its workers does not oversubscribe the
cores.

The limit is a block: the setting before it comes back when it ends. The BLAS libraries
are looked up once per process: a fresh ``threadpoolctl.threadpool_limits`` reads the
process's memory map each time, about 4 ms, which the contact solver's two thousand
small solves per base-case build paid as 8 s. Like threadpoolctl's own blocks, the limit
is the process's: a block ending on one thread ends it for a block still running on
another (the slab model's blocks run on one thread at a time).
"""

from __future__ import annotations

import functools
from contextlib import contextmanager

from threadpoolctl import ThreadpoolController


@functools.cache
def _controller() -> ThreadpoolController:
    """The process's BLAS libraries (looked up at the first block)."""
    return ThreadpoolController()


@contextmanager
def one_blas_thread():
    """A block in which BLAS and LAPACK run on one thread."""
    limiter = _controller().limit(limits=1, user_api="blas")
    try:
        yield
    finally:
        limiter.restore_original_limits()
