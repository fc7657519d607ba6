"""Execute a build's notebooks on a few long-lived kernels instead of one new kernel each.

A new kernel costs seconds before a notebook's first line of its own runs: the kernel starts,
then python-control imports ``scipy.signal`` and ``scipy.stats``, then matplotlib, pandas and
``fes``, and the data folder is read (about 5 s of CPU each on the machine the book is built
on). A build executes its notebooks ``jobs`` at a time, so ``jobs`` kernels suffice: each runs
one notebook after another, and before each next one its namespace is cleared (``%reset -f``),
its figures closed and its working directory set, so that a notebook sees only the modules the
last one imported, never its variables. What stays is what a module keeps across imports: the
in-memory stage cache of :mod:`fes.cache`, keyed by the same inputs, which only saves reading a
stage from disk again.

A notebook that fails takes its kernel with it: the next notebook gets a new kernel, so a broken
kernel state never leaks into a page.
"""

from __future__ import annotations

import asyncio
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

#: Run in a reused kernel before the next notebook: no variable of the last notebook survives,
#: no figure is left open, and the working directory is the notebook's.
RESET_SOURCE = """\
%reset -f
import matplotlib.pyplot as _fes_plt
_fes_plt.close("all")
del _fes_plt
import os as _fes_os
_fes_os.chdir({cwd!r})
del _fes_os
"""


@dataclass(frozen=True)
class Executed:
    """One notebook's execution: the notebook (executed in place), how long it took, and the
    error that stopped it (``None`` on success)."""

    docname: str
    path: Path
    notebook: object
    seconds: float
    error: BaseException | None


def _limits(notebook, timeout: int | None, allow_errors: bool) -> tuple[int | None, bool]:
    """A notebook's own ``execution`` metadata overrides the build's timeout and allow_errors
    (as jupyter-cache's ``single_nb_execution`` does)."""
    execution = notebook.metadata.get("execution", {})
    return execution.get("timeout", timeout), execution.get("allow_errors", allow_errors)


async def _reset(kernel_manager, cwd: Path, timeout: int | None) -> None:
    import nbformat
    from nbclient import NotebookClient

    reset = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        RESET_SOURCE.format(cwd=str(cwd)))])
    client = NotebookClient(reset, km=kernel_manager, timeout=timeout, record_timing=False)
    try:
        await client.async_execute(cleanup_kc=False)
    finally:
        if client.kc is not None:
            client.kc.stop_channels()


async def _execute_all(items: list[tuple[str, Path, object]], jobs: int, timeout: int | None,
                       allow_errors: bool, done: Callable[[Executed], None]) -> None:
    from jupyter_client.manager import AsyncKernelManager
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    queue: asyncio.Queue = asyncio.Queue()
    for item in items:
        queue.put_nowait(item)

    async def worker() -> None:
        kernel_manager = None
        try:
            while True:
                try:
                    docname, path, notebook = queue.get_nowait()
                except asyncio.QueueEmpty:
                    return
                notebook_timeout, notebook_allow_errors = _limits(notebook, timeout, allow_errors)
                start = time.perf_counter()
                error = None
                client = None
                try:
                    if kernel_manager is None:
                        name = notebook.metadata.get("kernelspec", {}).get("name", "python3")
                        kernel_manager = AsyncKernelManager(kernel_name=name)
                        await kernel_manager.start_kernel(cwd=str(path.parent))
                    else:
                        await _reset(kernel_manager, path.parent, notebook_timeout)
                    client = NotebookClient(notebook, km=kernel_manager, timeout=notebook_timeout,
                                            allow_errors=notebook_allow_errors,
                                            # as jupyter-cache records it: no timings in the
                                            # cells, whose metadata the cache's match compares
                                            record_timing=False,
                                            resources={"metadata": {"path": str(path.parent)}})
                    await client.async_execute(cleanup_kc=False)
                except (CellExecutionError, CellTimeoutError, DeadKernelError, RuntimeError) as err:
                    error = err
                finally:
                    if client is not None and client.kc is not None:
                        client.kc.stop_channels()
                if error is not None and kernel_manager is not None:
                    await kernel_manager.shutdown_kernel(now=True)
                    kernel_manager = None
                done(Executed(docname, path, notebook, time.perf_counter() - start, error))
        finally:
            if kernel_manager is not None:
                await kernel_manager.shutdown_kernel(now=True)

    await asyncio.gather(*(worker() for _ in range(max(1, jobs))))


def execute_notebooks(items: Iterable[tuple[str, Path, object]], jobs: int, timeout: int | None,
                      allow_errors: bool, done: Callable[[Executed], None]) -> None:
    """Execute notebooks in place on ``jobs`` reused kernels, in the order given.

    Parameters
    ----------
    items : iterable of (str, pathlib.Path, nbformat.NotebookNode)
        Docname, source path and notebook, longest first for the best packing.
    jobs : int
        How many kernels run at once.
    timeout : int or None
        The per-cell timeout in seconds (a notebook's ``execution.timeout`` overrides it).
    allow_errors : bool
        Whether a cell's error lets the notebook go on (its ``execution.allow_errors``
        overrides it).
    done : callable
        Called with each :class:`Executed` as it finishes, one at a time, from the thread that
        runs the kernels' event loop.
    """
    from concurrent.futures import ThreadPoolExecutor

    # Its own thread, so that an event loop already running in the caller's does not matter.
    with ThreadPoolExecutor(1) as pool:
        pool.submit(asyncio.run, _execute_all(list(items), jobs, timeout, allow_errors,
                                              done)).result()
