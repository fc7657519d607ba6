"""What ``book/ledger.ipynb`` computes: each thesis claim beside our value, and what it rests on.

The page shows the numerics and their tolerances (:mod:`fes.ledger.pins`), the counts of the
ledger by outcome and by basis, the agreements that rest on the calibration of appendix A, the
ledger itself with its statuses coloured, our findings and this rig's requirements. Its hidden
check is :func:`check_ledger`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pandas as pd
from IPython.display import Markdown

from fes import pipeline
from fes.book import prose
from fes.book.notebook import Checks
from fes.book.notebook import glue_all  # noqa: F401 (the notebook calls page.glue_all)
from fes.folder.data import DataFolder
from fes.ledger import claims, pins

if TYPE_CHECKING:
    from pandas.io.formats.style import Styler

STATUS_COLOURS = {
    "reproduced": "#dff0d8",
    "consistent": "#e7f0f7",
    "differs": "#f2dede",
    "pending": "#f5f5f5",
    "n/a": "#fcf8e3",
    "no data": "#e8eef7",
    "invalid": "#f0ad4e",
}
"""The background of each outcome's cell in the ledger's *status* column."""

RECOVERED = "recovered"
"""The kind of input (:func:`fes.pipeline.provenance`) of the lead and spring that appendix A
recovers from the printed controller."""


def numerics_table() -> pd.DataFrame:
    """The kinds of computation, their relative tolerances and the digits each prints.

    Returns
    -------
    pandas.DataFrame
        One row for each of :data:`fes.ledger.pins.NUMERICS`, indexed by its name.
    """
    return pd.DataFrame([{"numerics": n.name, "relative tolerance": f"{n.relative:g}",
                          "digits printed": pins.significant_digits(n),
                          "how the value is computed": n.how}
                         for n in pins.NUMERICS.values()]).set_index("numerics")


def _glue_name(label: str) -> str:
    """A count's label as part of a glue name: ``n/a`` -> ``na``, ``no data`` -> ``no_data``."""
    return label.replace("/", "").replace(" ", "_")


def ledger_glue(rig: DataFolder, ledger: claims.Ledger) -> dict[str, object]:
    """The numbers and sentences the page's opening glues: the counts by outcome
    (``count_...``) and by basis (``headline_...``), the basis rule and the data folder.

    Parameters
    ----------
    rig : DataFolder
        The data folder the ledger was built on.
    ledger : Ledger
        Its ledger (:func:`fes.pipeline.ledger`).

    Returns
    -------
    dict
        Glue name to value, in the order the page glued them.
    """
    records = ledger.records()
    values: dict[str, object] = {f"count_{_glue_name(status)}": count
                                 for status, count in ledger.counts().items()}
    values |= {f"headline_{_glue_name(name)}": count
               for name, count in claims.headline_counts(records).items()}
    return values | {
        "count_total": len(ledger.results),
        "basis_headline": claims.basis_headline(records),
        "basis_rule": claims.BASIS_RULE,
        "data_folder": str(rig.directory.name),
        "data_kind": ("the thesis reference data" if rig.is_reference
                      else "not the thesis reference data"),
    }


def identified_models_note(rig: DataFolder) -> Markdown:
    """The note on the two fits of Kp above the ledger (:func:`fes.book.prose.identified_models`),
    or, for a folder without identification logs, that the design uses the nominal model.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    IPython.display.Markdown
        The note.
    """
    if not rig.identification:
        return Markdown("This folder has no identification logs: the design uses the nominal "
                        "process model of its rig.toml.")
    return Markdown("**One Kp, two fits.** The `ident.` claims below compare the thesis's numbers "
                    "with the fit of the thesis's own structure; the design of chapter 4 uses the "
                    "model with Coulomb friction. "
                    + prose.identified_models(pipeline.compute_values(rig)))


def basis_table(ledger: claims.Ledger) -> pd.DataFrame:
    """The claims counted by basis and outcome (:func:`fes.ledger.claims.basis_counts`), without
    the outcomes no claim has.

    Parameters
    ----------
    ledger : Ledger
        The ledger.

    Returns
    -------
    pandas.DataFrame
        One row a basis, one column an outcome that occurs.
    """
    table = pd.DataFrame(claims.basis_counts(ledger.records())).T
    table = table.loc[:, (table != 0).any(axis=0)]
    table.index.name = "basis"
    return table


def calibration_table(rig: DataFolder, ledger: claims.Ledger) -> pd.DataFrame | Markdown:
    """Every claim whose value reads the recovered lead and spring, at the two ends of the
    reconstruction's search (:data:`fes.pipeline.PRIOR_LEADS_MM`) beside the rig file's point,
    and whether its outcome changes over them (:data:`fes.ledger.claims.BASIS_RULE`, step 3).

    Parameters
    ----------
    rig : DataFolder
        The data folder.
    ledger : Ledger
        Its ledger.

    Returns
    -------
    pandas.DataFrame or IPython.display.Markdown
        The table, indexed by claim; on a folder that is not the thesis reference, the sentence
        that no agreement rests on the calibration there.
    """
    prior = pipeline.prior_range_values(rig) if rig.is_reference else None
    if prior is None:
        return Markdown("On a folder that is not the thesis reference no claim is compared, so no "
                        "agreement rests on the calibration.")
    changes = pipeline.outcome_changes_over_prior_range(rig)
    rows = []
    for result in ledger.results:
        claim = result.claim
        if RECOVERED not in pipeline.provenance(claim.value).kinds or claim.counted_in:
            continue
        at = {lead: prior[lead].get(claim.value) for lead in prior}
        rows.append({"claim": claim.id,
                     "thesis": claims.thesis_text(claim.relation, claim.printed, claim.unit),
                     **{f"at {lead}": "" if value is None else f"{value:.4g}"
                        for lead, value in at.items()},
                     "at the rig file's point": result.ours_text,
                     "outcome changes": "yes" if changes[claim.id] else "no",
                     "basis": claim.basis})
    return pd.DataFrame(rows).set_index("claim")


def ledger_styler(ledger: claims.Ledger) -> Styler:
    """The ledger as the page shows it: one row a claim, its status cell coloured
    (:data:`STATUS_COLOURS`).

    Parameters
    ----------
    ledger : Ledger
        The ledger.

    Returns
    -------
    pandas.io.formats.style.Styler
        :meth:`fes.ledger.claims.Ledger.display_rows`, styled.
    """
    return (pd.DataFrame(ledger.display_rows()).style.hide(axis="index")
            .map(lambda status: f"background-color: {STATUS_COLOURS[status]}", subset=["status"])
            .set_properties(**{"font-size": "0.85em", "text-align": "left"})
            .set_properties(subset=["claim"], **{"overflow-wrap": "anywhere", "min-width": "9em"})
            .set_properties(subset=["quantity", "note"], **{"min-width": "12em"}))


def findings_table(rig: DataFolder) -> pd.DataFrame:
    """Our findings (:data:`fes.ledger.claims.FINDINGS`), each with our value and its evidence.

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    pandas.DataFrame
        Indexed by the finding's statement; ``ours`` reads "not computed" for a value the
        pipeline did not compute.
    """
    values = pipeline.compute_values(rig)
    return pd.DataFrame([{
        "finding": finding.statement,
        "ours": f"{values[finding.value]:.6g} {finding.unit}".strip()
        if finding.value in values else "not computed",
        "evidence": finding.evidence,
    } for finding in claims.FINDINGS]).set_index("finding")


def requirements_table(rig: DataFolder) -> pd.DataFrame:
    """This rig's requirements (thesis section 3.1.2, or its ``[requirements]``) against its
    simulated results (:func:`fes.pipeline.requirement_results`).

    Parameters
    ----------
    rig : DataFolder
        The data folder.

    Returns
    -------
    pandas.DataFrame
        Indexed by requirement: its bound, where it comes from, ours, and whether it is met.
    """
    return pd.DataFrame([{
        "requirement": r.requirement.description,
        "bound": f"{'at least' if r.requirement.relation == '>=' else 'at most'} "
                 f"{r.requirement.bound:g} {r.requirement.unit}",
        "from": "thesis section 3.1.2" if r.requirement.thesis else r.requirement.source
        or "this rig's rig.toml",
        "ours": f"{r.ours:.4g} {r.requirement.unit}",
        "met": "yes" if r.met else "no",
    } for r in pipeline.requirement_results(rig)]).set_index("requirement")


def check_ledger(check: Checks, ledger: claims.Ledger) -> None:
    """Every computed claim has the status the registry expects (on another rig every claim
    reads n/a, which the claims' check allows), and the ledger counts every registered claim
    once.

    Parameters
    ----------
    check : Checks
        The cell's checks, to add to.
    ledger : Ledger
        The ledger.
    """
    check.claims(ledger)
    check.that(sum(ledger.counts().values()) == len(claims.CLAIMS),
               "the ledger's outcome counts add up to the number of registered claims")
