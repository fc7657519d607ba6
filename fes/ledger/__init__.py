"""The ledger: the thesis's numbers beside ours. The claims registry
(:mod:`~fes.ledger.claims`), the values each claim reads from the pipeline's results
(:mod:`~fes.ledger.values`), the pins and their tolerances (:mod:`~fes.ledger.pins`) and the
verdicts on the thesis's conclusions (:mod:`~fes.ledger.verdicts`).

Imports the layers below it; :mod:`fes.pipeline` imports it (``values`` names the pipeline's
result types for type checkers only).
"""
