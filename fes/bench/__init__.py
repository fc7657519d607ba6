"""The bench, above the pipeline: the virtual rig that writes synthetic logs
(:mod:`~fes.bench.virtual_rig`), a lab that runs a design on it (:mod:`~fes.bench.lab`), the
course's exercises (:mod:`~fes.bench.course`), data-folder templates
(:mod:`~fes.bench.template`) and the controller's C export for a real bench
(:mod:`~fes.bench.export`).

The virtual rig itself imports only :mod:`fes.lti`, :mod:`fes.folder`, :mod:`fes.modelling` and
:mod:`fes.sim`; the rest of the bench may import :mod:`fes.pipeline`.
"""
