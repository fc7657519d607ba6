"""What each page of the book computes for its figures, tables and hidden checks.

One module per notebook: ``fes.book.pages.ch04_design`` serves ``book/ch04_design.ipynb``. A page
module reads the pipeline's stages (:mod:`fes.pipeline`) and the layers below, and returns frozen
results, tables and figures drawn with :mod:`fes.book.plots`; the notebook narrates and calls.
A page's hidden checks are named functions here, each failure one sentence
(:class:`fes.book.notebook.Checks`), with thresholds as named constants and numbers of the
reference data as pinned lesson values (:mod:`fes.book.lessons`).

Exercise solutions stay in the notebooks, where the student edition removes them: nothing here
computes an exercise's answer.

The pages are front ends: no stage imports them, so a change here recomputes nothing of the
pipeline (:data:`fes.cache.FRONT_ENDS`).
"""
