"""fes: the executable companion to the MSc thesis *Electromechanical Ballscrew Force Excitation
System: Dynamic Modeling and Control* (B. Denizhan, supervised by Y. Yazicioglu).

The package is a one-way pipeline of small, pure stages, wired by :mod:`fes.pipeline` and
cached on disk by :mod:`fes.cache`::

    fes.data      load and validate a data folder      -> RigData
    fes.ident     identification of section 3.3        -> Identification
    fes.synthesis H-infinity design of chapter 4       -> Design
    fes.robust    mu analysis of section 4.7           -> StabilityReport, PerformanceReport
    fes.scenarios simulations of chapter 5             -> Simulations
    fes.claims    the thesis's numbers beside ours     -> Ledger

``python -m fes`` runs the same functions from the command line.

One BLAS thread per process. Importing ``fes`` sets ``OPENBLAS_NUM_THREADS``,
``OMP_NUM_THREADS`` and ``MKL_NUM_THREADS`` to 1 unless they are set already, and limits the
BLAS libraries already loaded to one thread (threadpoolctl). Two reasons, both measured here:
multi-threaded BLAS sums in another order, so the last bits of a result (and, through the
virtual bench's friction and quantization, the 5th decimal of a synthetic log) would depend on the
machine's core count and the stage cache would share results that another machine cannot
reproduce (another processor still gives other last bits: the pinned values hold to tolerances,
:mod:`fes.pins`); and the book runs one kernel per core, where BLAS threads spinning on small matrices
only take cores from the other kernels. Set the variables yourself to choose otherwise.
"""

import os as _os

__version__ = "0.1.0"

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _one_blas_thread() -> None:
    chosen_by_user = any(variable in _os.environ for variable in BLAS_THREAD_VARIABLES)
    for variable in BLAS_THREAD_VARIABLES:
        _os.environ.setdefault(variable, "1")
    if not chosen_by_user:
        import threadpoolctl

        threadpoolctl.threadpool_limits(limits=1, user_api="blas")


_one_blas_thread()
