"""Models of the rig: the force plant and its two transfer functions P1, P2
(:mod:`~fes.modelling.model`, thesis chapter 3), the coupled two-mass plant in state space
(:mod:`~fes.modelling.plant`), and the identification of section 3.3
(:mod:`~fes.modelling.ident`).

Imports :mod:`fes.lti` and :mod:`fes.folder`.
"""
