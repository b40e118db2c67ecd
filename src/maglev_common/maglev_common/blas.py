"""One BLAS thread in every process that computes maglev physics or a DN.

The lockstep network promises results bit-identical to the in-process run,
and a DN must read the same in the monitor, its workers, the offline analysis
and a local or Dask sweep. A multi-threaded BLAS splits some sums by thread
(least-squares fits, products of the guideway's matrices), so their last bits
depend on the thread count, and a DN, whose extrema follow those bits, then
differs by far more. The thread count of a process varies: Dask's workers run
one, a plain process as many as the machine has cores. So importing
``maglev_sim`` or ``maglev_monitor`` holds BLAS to one thread in its process;
maglev spreads its work over processes, never over BLAS threads.
"""

from __future__ import annotations


def hold_blas_to_one_thread() -> None:
    """Limit every BLAS loaded by NumPy and SciPy to one thread, in this process and the ones it forks."""
    import scipy.linalg  # noqa: F401  (loads SciPy's own BLAS, so that the limit reaches it too)
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1, user_api="blas")
