"""fes: the executable companion to the MSc thesis *Electromechanical Ballscrew Force Excitation
System: Dynamic Modeling and Control* (B. Denizhan, supervised by Y. Yazicioglu).

The package is a one-way pipeline of small, pure stages, wired by :mod:`fes.pipeline` and
cached on disk by :mod:`fes.cache`. Its subpackages are the layers, from the bottom up; a layer
imports only the layers below it (``tests/test_architecture.py`` checks this)::

    fes.settings   every FES_* environment variable, read in one place
    fes.lti        frequency grids, LFTs, loop margins, signals, weights (no fes imports)
    fes.folder     the data folder: constants, design choices, requirements, logs -> DataFolder
    fes.modelling  force plant, coupled plant, identification of section 3.3      -> Identification
    fes.design     H-infinity design of chapter 4, mu analysis of section 4.7     -> Design
    fes.sim        sampled closed loop and the simulations of chapter 5           -> Simulations
    fes.ledger     the thesis's numbers beside ours, the pins                     -> Ledger
    fes.pipeline   the stages wired and cached (fes.cache)
    fes.bench      the virtual rig, the lab, the course, templates, the C export
    fes.book       the book's front end: one page module per notebook, lesson pins, plots,
                   prose, notebook helpers, Sphinx extension (in no stage's cache key)
    fes.cli        ``python -m fes``, the same functions from the command line

The old flat names stay importable: ``from fes import claims``, ``import fes.claims`` and
``from fes.claims import check`` give the module ``fes.ledger.claims`` itself (one module object,
not a copy), through :data:`MOVED`; ``fes.rig`` is :mod:`fes.bench.virtual_rig`.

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

import importlib as _importlib
import importlib.abc as _importlib_abc
import importlib.util as _importlib_util
import os as _os
import sys as _sys

__version__ = "0.1.0"

#: The flat module names of before the layers, each to the module it now is. Imported on first use
#: (``import fes`` stays light), and registered in ``sys.modules`` under both names.
MOVED = {
    "freq": "fes.lti.freq", "lft": "fes.lti.lft", "loop": "fes.lti.loop",
    "signals": "fes.lti.signals", "weights": "fes.lti.weights",
    "params": "fes.folder.params", "choices": "fes.folder.choices",
    "requirements": "fes.folder.requirements", "data": "fes.folder.data",
    "model": "fes.modelling.model", "plant": "fes.modelling.plant",
    "ident": "fes.modelling.ident",
    "synthesis": "fes.design.synthesis", "feedforward": "fes.design.feedforward",
    "reconstruction": "fes.design.reconstruction", "cancellation": "fes.design.cancellation",
    "robust": "fes.design.robust", "sampled": "fes.design.sampled",
    "explore": "fes.book.explore_panel",
    "simulate": "fes.sim.simulate", "scenarios": "fes.sim.scenarios",
    "observer": "fes.sim.observer",
    "pins": "fes.ledger.pins", "claims": "fes.ledger.claims", "verdicts": "fes.ledger.verdicts",
    "values": "fes.ledger.values",
    "rig": "fes.bench.virtual_rig", "lab": "fes.bench.lab", "course": "fes.bench.course",
    "template": "fes.bench.template", "export": "fes.bench.export",
    "sphinxext": "fes.book.sphinxext", "hosted": "fes.book.hosted",
    "notebook": "fes.book.notebook", "plots": "fes.book.plots", "prose": "fes.book.prose",
    "pdf": "fes.book.pdf",
}


class _MovedModule(_importlib_abc.MetaPathFinder, _importlib_abc.Loader):
    """Finds ``fes.<old name>`` and loads it as the module it moved to (the same object)."""

    def find_spec(self, fullname, path=None, target=None):
        package, _, name = fullname.partition(".")
        if package != __name__ or name not in MOVED:
            return None
        return _importlib_util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        module = _importlib.import_module(MOVED[spec.name.partition(".")[2]])
        spec.loader_state = module.__spec__
        return module

    def exec_module(self, module):
        # The module ran when it was imported under its own name; importlib has just set its
        # __spec__ to the old name's, so give it back its own.
        module.__spec__ = module.__spec__.loader_state


_sys.meta_path.append(_MovedModule())


def __getattr__(name: str):
    """``fes.claims`` and ``from fes import claims`` for the moved modules (:data:`MOVED`)."""
    if name in MOVED:
        return _importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _one_blas_thread() -> None:
    chosen_by_user = any(variable in _os.environ for variable in BLAS_THREAD_VARIABLES)
    for variable in BLAS_THREAD_VARIABLES:
        _os.environ.setdefault(variable, "1")
    if not chosen_by_user:
        import threadpoolctl

        threadpoolctl.threadpool_limits(limits=1, user_api="blas")


_one_blas_thread()
