"""Controller design and its analysis (thesis chapter 4): H-infinity synthesis
(:mod:`~fes.design.synthesis`), feedforward (:mod:`~fes.design.feedforward`), the reconstruction
of the thesis's printed controller (:mod:`~fes.design.reconstruction`), the cancellation study
(:mod:`~fes.design.cancellation`), mu analysis (:mod:`~fes.design.robust`), the sampled loop
(:mod:`~fes.design.sampled`) and the tuning sweep behind the explore page
(:mod:`~fes.design.explore`).

Imports the layers below: :mod:`fes.lti`, :mod:`fes.folder`, :mod:`fes.modelling`.
"""
