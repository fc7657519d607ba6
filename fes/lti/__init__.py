"""The LTI kernel: frequency grids and responses (:mod:`~fes.lti.freq`), linear fractional
transformations (:mod:`~fes.lti.lft`), loop margins (:mod:`~fes.lti.loop`), excitation signals
(:mod:`~fes.lti.signals`) and the mixed-sensitivity weights (:mod:`~fes.lti.weights`).

The bottom layer: it imports nothing else of ``fes``.
"""
