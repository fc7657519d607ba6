"""End to end on a rig that is not the thesis's (appendix B, "Run it on your own rig").

A virtual rig with other constants (Kp = 600, Tp1 = 0.07 s, k = 250 N/mm) is written to a scratch
folder with the command a lab or a student would type, and every notebook of the book is run on it
with ``FES_DATA`` set. The numbers the notebooks glue into their prose must be the new rig's own
(identified, designed, analysed and simulated for it), and every thesis comparison must read n/a.
"""

from __future__ import annotations

import ast
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import nbformat
import pytest
import yaml
from nbclient import NotebookClient

from fes import claims, data, pipeline

ROOT = Path(__file__).resolve().parent.parent
OWN_RIG = ("--seed", "7", "--kp", "600", "--tp", "0.07", "--spring", "250")
KERNEL_WORKERS = 2
"""Notebooks run in their own kernels, two at a time (this machine has two cores)."""


def fes(*arguments: str) -> str:
    done = subprocess.run([sys.executable, "-m", "fes", *arguments], capture_output=True,
                          text=True, check=True, cwd=ROOT)
    return done.stdout


def book_notebooks() -> list[Path]:
    """Every notebook listed in ``_toc.yml``."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = []
    for part in toc["parts"]:
        for chapter in part["chapters"]:
            path = ROOT / f"{chapter['file']}.ipynb"
            if path.exists():
                files.append(path)
    return files


def glued(notebook: nbformat.NotebookNode) -> dict[str, object]:
    """The values a notebook glued (``fes.notebook.glue``), by name."""
    values = {}
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            name = output.get("metadata", {}).get("scrapbook", {}).get("name")
            if name is not None:
                text = output["data"]["application/papermill.record/text/plain"]
                try:
                    values[name] = ast.literal_eval(text)
                except (ValueError, SyntaxError):
                    values[name] = text
    return values


@pytest.fixture(scope="module")
def own_rig(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("own") / "my-rig"
    fes("rig", "--out", str(folder), *OWN_RIG)
    return folder


@pytest.fixture(scope="module")
def report(own_rig) -> dict:
    return json.loads(fes("report", "--data", str(own_rig), "--json"))


@pytest.fixture(scope="module")
def executed(own_rig, tmp_path_factory, timings) -> dict[str, dict[str, object]]:
    """Every notebook run on the own rig: its glued values by notebook name.

    The notebooks run from a scratch copy of ``book/``, so that what they write beside the book
    (the ledger page's ``_build/ledger.json``) stays out of the repository's build.
    """
    import time

    scratch_book = tmp_path_factory.mktemp("scratch") / "book"
    scratch_book.mkdir()

    def run(path: Path) -> tuple[str, dict[str, object]]:
        notebook = nbformat.read(path, as_version=4)
        NotebookClient(notebook, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(scratch_book)}}).execute()
        return path.stem, glued(notebook)

    previous = os.environ.get(data.ENVIRONMENT_VARIABLE)
    os.environ[data.ENVIRONMENT_VARIABLE] = str(own_rig)
    start = time.perf_counter()
    try:
        with ThreadPoolExecutor(KERNEL_WORKERS) as pool:
            results = dict(pool.map(run, book_notebooks()))
    finally:
        if previous is None:
            del os.environ[data.ENVIRONMENT_VARIABLE]
        else:
            os.environ[data.ENVIRONMENT_VARIABLE] = previous
    timings["every notebook on the own rig"] = (f"{time.perf_counter() - start:.0f} s in "
                                                f"{KERNEL_WORKERS} kernels at a time")
    return results


def test_own_rig_is_not_the_reference(own_rig):
    rig = data.load(own_rig)
    assert not rig.is_reference
    assert rig.constants.spring_constant_N_per_m == pytest.approx(250e3)


def test_identification_follows_the_new_rig(report):
    values = report["values"]
    assert values["ident.process_gain_rad_per_A_s"] == pytest.approx(600.0, rel=0.01)
    assert values["ident.process_time_constant_s"] == pytest.approx(0.07, rel=0.01)
    assert values["params.spring_constant_N_per_m"] == pytest.approx(250e3)


def test_every_thesis_comparison_reads_na(report):
    statuses = {record["status"] for record in report["claims"]}
    assert statuses == {"n/a"}
    assert len(report["claims"]) == len(claims.CLAIMS)


def test_design_robustness_and_simulation_follow_the_new_rig(report):
    """Our values on the new rig differ from the reference's, and each is consistent with the
    new plant rather than the thesis's."""
    own = report["values"]
    reference = pipeline.compute_values(data.load())
    changed = ["model.natural_frequency_rad_s", "design.optimal.gamma",
               "design.ours.gain_margin_dB", "design.ours.bandwidth_Hz",
               "robust.ours.rs_margin_lower_pct", "robust.ours.rp_margin_pct",
               "sim.disturbance_5mm_max_deviation_N", "exp.disturbance_5mm_max_deviation_N"]
    for key in changed:
        assert not math.isclose(own[key], reference[key], rel_tol=1e-3), key
    # The plant follows eq. (3.15) with the new constants: wn^2 = k c^2 / J + ... (its modes).
    parameters = pipeline.force_plant_parameters(data.load(report["data"]["directory"]))
    assert parameters.spring_constant_N_per_m == pytest.approx(250e3)
    assert parameters.process_gain_rad_per_A_s == pytest.approx(
        own["ident.process_gain_rad_per_A_s"])
    assert own["design.ours.internally_stable"] == 1.0


def test_every_notebook_runs_on_the_new_rig_and_shows_its_numbers(executed, report):
    values = report["values"]
    assert set(executed) == {path.stem for path in book_notebooks()}
    identification = executed["ch03_identification"]
    assert identification["kp"] == pytest.approx(values["ident.process_gain_rad_per_A_s"])
    assert identification["tp"] == pytest.approx(values["ident.process_time_constant_s"])
    design = executed["ch04_design"]
    assert design["gamma_opt"] == pytest.approx(values["design.optimal.gamma"])
    assert design["bw_ours"] == pytest.approx(values["design.ours.bandwidth_Hz"])
    robustness = executed["ch04_robustness"]
    assert robustness["rs_lower"] == pytest.approx(values["robust.ours.rs_margin_lower_pct"])
    assert robustness["rp_margin"] == pytest.approx(values["robust.ours.rp_margin_pct"])
    simulation = executed["ch05_simulation"]
    assert simulation["dev5"] == pytest.approx(values["sim.disturbance_5mm_max_deviation_N"])
    assert simulation["overshoot"] == pytest.approx(values["sim.step_overshoot_pct"])
    total = len(claims.CLAIMS)
    for page in ("ledger", "ch06_conclusions"):
        assert executed[page]["count_na"] == total, page
        assert executed[page]["count_reproduced"] == 0 and executed[page]["count_differs"] == 0
    assert executed["appB_own_rig"]["folder_kind"] == "not the thesis reference"
