"""The book's front end: helpers for notebooks (:mod:`~fes.book.notebook`), figures
(:mod:`~fes.book.plots`), sentences chosen from computed values (:mod:`~fes.book.prose`), the
Sphinx extension (:mod:`~fes.book.sphinxext`), the hosted setup cell (:mod:`~fes.book.hosted`)
and the PDF edition (:mod:`~fes.book.pdf`).

The top layer with :mod:`fes.cli`: nothing below imports it.
"""
