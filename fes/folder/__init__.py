"""The data folder: what a rig is (:mod:`~fes.folder.params`, its constants and the force
plant's parameters), what its engineer wants of it (:mod:`~fes.folder.choices`,
:mod:`~fes.folder.requirements`), and its logs read and checked against the contract
(:mod:`~fes.folder.data`: :func:`~fes.folder.data.load` gives a ``DataFolder``).

Imports :mod:`fes.lti` only; loading and validating a folder does not import python-control.
"""
