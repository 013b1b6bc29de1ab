"""One BLAS thread per process: ktdsl's matrices are small, and OpenBLAS's helper threads spin."""

from __future__ import annotations

import os

from threadpoolctl import threadpool_limits


def use_one_blas_thread() -> None:
    """Make every BLAS call of this process (and of the worker processes it forks) single-threaded.

    The largest products ktdsl makes are a DMP fit's Gram matrices (a few thousand samples by at most
    100 basis functions), which gain nothing from a second thread. OpenBLAS's helper threads busy-wait
    for work, though: two forked bench jobs on a loaded 2-core machine each spent 10 CPU minutes in
    ``fit_weights`` on a teaching that takes 12 s alone. One thread gives the same results, as each
    product's sums run in the same order.
    """
    # threadpoolctl limits the libraries loaded now; SciPy's own OpenBLAS, which numba's eigh loads at the
    # first impedance design, reads the variable when it loads.
    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    threadpool_limits(limits=1, user_api="blas")
