"""Simulation (thesis chapter 5): the sampled closed loop on the coupled plant, batched
(:mod:`~fes.sim.simulate`), the scenarios, metrics and requirements of chapter 5
(:mod:`~fes.sim.scenarios`) and the force observer (:mod:`~fes.sim.observer`).

Imports the layers below it, from :mod:`fes.lti` to :mod:`fes.design`.
"""
