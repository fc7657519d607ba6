"""The book as readers and labs build it: ``jupyter-book build`` on the thesis reference data and
on another rig, again with nothing changed, after switching the data folder in the same tree, and
after switching back (appendix B).

Every notebook executes through the real build on both rigs, so the notebooks' hidden cells (which
assert the key numbers against the claims registry) run on the reference data, and every chapter
is shown to work on a rig that is not the thesis's. The other rig is a lab's first hour
(``conftest.make_lab_folder``, issue 23): ``python -m fes init``, the lab's own exports as its
logger writes them (a preamble line, tabs, German headers, ms, mA, encoder counts, kN,
micrometres, its own file names), untouched, read through a column map and ``skip_lines = 1``;
all five experiments; a measured spring and two assumed constants; no ``[design]``. Its truth is
not the thesis's (Kp = 1000, Tp1 = 0.08 s, kt = 0.9 N m/A, k = 380 N/mm, a 6 mm lead, Coulomb
friction, sampled at 1500 Hz), and its feedforward constant and gamma bound come from the
thesis's method on its own plant. The pages built on it must show its own numbers (identified,
designed, analysed, simulated for it), say which choices are the thesis's method, flag the
assumed constants, carry no text that is true only of the thesis's reference data, and every
sentence computed from the numbers must agree with them; every thesis comparison reads n/a.

The builds write to a scratch folder (``--path-output``) but share the stage cache and the
executed-notebook caches of ``_build/.fes-cache`` with the developer's and CI's own builds.
"""

from __future__ import annotations

import ast
import json
import math
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

from conftest import LAB_RIG, make_lab_folder
from fes import cache, claims, data, pipeline, prose, sphinxext
from sentences import check_sentences

ROOT = Path(__file__).resolve().parent.parent
JUPYTER_BOOK = Path(sys.executable).with_name("jupyter-book")


@dataclass(frozen=True)
class Build:
    """One ``jupyter-book build`` and what it left behind."""

    status: int
    log: str
    seconds: float
    ledger: dict
    pages: dict[str, str]

    @property
    def executed(self) -> list[str]:
        """The notebooks this build executed (the extension's log lines)."""
        return re.findall(r"fes: executed (\S+) in", self.log)


def book_notebooks() -> list[str]:
    """The docnames of every notebook listed in ``_toc.yml``."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    return [chapter["file"] for part in toc["parts"] for chapter in part["chapters"]
            if (ROOT / f"{chapter['file']}.ipynb").exists()]


def start_build(output: Path, data_dir: Path | None) -> tuple[subprocess.Popen, float]:
    """Start ``jupyter-book build . -W --keep-going`` into ``output``, with ``FES_DATA`` set or
    not."""
    environment = dict(os.environ)
    environment.pop(data.ENVIRONMENT_VARIABLE, None)
    if data_dir is not None:
        environment[data.ENVIRONMENT_VARIABLE] = str(data_dir)
    process = subprocess.Popen([str(JUPYTER_BOOK), "build", str(ROOT), "-W", "--keep-going",
                                "--path-output", str(output)], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, env=environment)
    return process, time.perf_counter()


def finish_build(started: tuple[subprocess.Popen, float], output: Path) -> Build:
    """Wait for a build and read what it left behind."""
    process, start = started
    log, _ = process.communicate(timeout=900)
    seconds = time.perf_counter() - start
    site = output / "_build"
    ledger_file = site / "ledger.json"
    ledger = json.loads(ledger_file.read_text()) if ledger_file.is_file() else {}
    pages = {path.stem: path.read_text(encoding="utf-8")
             for path in (site / "html" / "book").glob("*.html")}
    return Build(process.returncode, log, seconds, ledger, pages)


def build(output: Path, data_dir: Path | None) -> Build:
    """One build, start to finish."""
    return finish_build(start_build(output, data_dir), output)


def glued(notebook) -> dict[str, object]:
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


def executed_notebooks(stamp: str) -> dict[str, dict[str, object]]:
    """The glued values of every notebook in the executed-notebook cache of a build's inputs."""
    from jupyter_cache import get_cache

    store = get_cache(str(cache.cache_dir() / sphinxext.NOTEBOOKS_FOLDER / stamp[:20]))
    return {Path(record.uri).stem: glued(store.get_cache_bundle(record.pk).nb)
            for record in store.list_cache_records()}


@pytest.fixture(scope="module")
def own_rig(tmp_path_factory) -> Path:
    """Where the other rig goes; :func:`builds` makes it while the reference build runs."""
    return tmp_path_factory.mktemp("own") / "my-rig"


@pytest.fixture(scope="module")
def builds(own_rig, tmp_path_factory, timings) -> dict[str, Build]:
    """The builds, by name.

    ``reference`` (the thesis reference data) and ``own_first`` (the own rig, in another output
    folder) run at the same time, so that one build's serial phases and waits leave no core idle.
    Then, in the reference's tree: ``unchanged`` (nothing changed), ``own`` (after switching
    ``FES_DATA`` to the own rig) and ``back`` (after switching back). The own rig is made with
    the docs' commands while the reference build runs.
    """
    site, other = tmp_path_factory.mktemp("site"), tmp_path_factory.mktemp("site-own")
    started = {"reference": (start_build(site, None), site)}
    begun = time.perf_counter()
    make_lab_folder(own_rig, tmp_path_factory.mktemp("lab-scratch"))
    (own_rig.parent / "logs-before.json").write_text(json.dumps(log_digests(own_rig)))
    started["own_first"] = (start_build(other, own_rig), other)
    done = {name: finish_build(process, output) for name, (process, output) in started.items()}
    timings["lab path: fes init to a built book"] = f"{time.perf_counter() - begun:.0f} s"
    for name, folder in (("unchanged", None), ("own", own_rig), ("back", None)):
        done[name] = build(site, folder)
    for name, result in done.items():
        assert result.status == 0, f"{name}:\n{result.log[-6000:]}"
        timings[f"book build: {name}"] = (f"{result.seconds:.0f} s, "
                                          f"{len(result.executed)} notebooks executed")
    return done


def log_digests(folder: Path) -> dict[str, str]:
    """Every file of a data folder by its SHA-256 (to show that no log was edited)."""
    import hashlib

    return {path.relative_to(folder).as_posix(): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(folder.rglob("*")) if path.is_file()}


def test_the_reference_build_executes_every_notebook_and_writes_its_ledger(builds):
    reference = builds["reference"]
    # On a fresh cache every notebook executes; on a warm one (a second run of the suite) none
    # needs to, and the pages come from the executed-notebook cache.
    assert set(reference.executed) in (set(book_notebooks()), set())
    assert reference.ledger["reference"] is True
    assert reference.ledger["fingerprint"] == data.reference_fingerprint()
    counts = reference.ledger["counts"]
    assert counts["n/a"] == 0 and counts["pending"] == 0
    assert sum(counts.values()) == len(claims.CLAIMS)


def test_no_page_shows_a_traceback_or_a_failed_check(builds):
    for name, result in builds.items():
        for page, text in result.pages.items():
            assert "Traceback (most recent call last)" not in text, (name, page)
            assert "fes-check-failure" not in text, (name, page)
        assert "fes: a check failed" not in result.log, name


def test_every_page_names_its_data_folder_and_fingerprint(builds):
    reference, own = builds["reference"], builds["own"]
    short = data.reference_fingerprint()[:12]
    for name, page in reference.pages.items():
        assert re.search(f"fingerprint <code[^>]*>{short}</code>", page), name
        assert "the thesis reference data" in page and "with fes" in page, name
    own_short = own.ledger["fingerprint"][:12]
    for name, page in own.pages.items():
        assert re.search(r"data folder <code[^>]*>my-rig</code>", page), name
        assert re.search(f"<code[^>]*>{own_short}</code>", page), name
        assert "measured, not the thesis reference" in page, name


DESIGN_PAGES = ("ch04_design", "ch04_robustness", "ch04_explore", "ch05_simulation",
                "ch05_experiments", "ch06_conclusions", "appB_own_rig")
"""The pages that show the design, and open with what it can and cannot meet."""


def test_pages_that_show_the_design_say_what_it_meets_and_whose_choices_it_uses(builds):
    for name in DESIGN_PAGES:
        reference = builds["reference"].pages[name]
        assert "The performance weights are met" in reference, name
        assert "thesis design choice" in reference, name
        own = builds["own"].pages[name]
        assert "The performance weights are met" in own, name
        assert "thesis's method on this rig's plant" in visible_text(own).replace("’", "'"), name
    assert "this rig's choice" not in builds["own"].pages["appB_own_rig"]
    for name in DESIGN_PAGES + ("ch03_model", "ch03_identification"):
        assert "Assumed, not measured" in builds["own"].pages[name], name
        assert "Assumed, not measured" not in builds["reference"].pages[name], name
    assert "position_acceleration_limit_m_per_s2" in builds["own"].pages["appB_own_rig"]
    assert "position_acceleration_limit_m_per_s2" in builds["own"].pages["ch04_design"]


THESIS_ONLY = ("about 8 Hz", "Both lie below the bound", "within 1 %", "0.1 deg off",
               "just below: the", "The data are synthetic", "logs read here are synthetic",
               "synthetic record", "at 1 kHz", "truth we planted", "the thesis's plant has",
               "virtual rig is cleaner", "the same ordering on its rig")
"""Text that is true only of the thesis's reference data (issue 13 found each on a lab's book)."""


def visible_text(page: str) -> str:
    """What a reader sees of a page: no scripts, styles or code cells' sources."""
    import html

    page = re.sub(r"<script.*?</script>|<style.*?</style>", "", page, flags=re.S)
    page = re.sub(r'<div class="cell_input.*?</div>\s*</div>', "", page, flags=re.S)
    return re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", " ", page)))


def test_a_labs_book_carries_no_text_true_only_of_the_thesis_reference(builds):
    for name, page in builds["own"].pages.items():
        if name == "appA_reconstruction":  # the thesis's reconstruction, on the thesis's data
            continue
        text = visible_text(page).replace("’", "'")
        for phrase in THESIS_ONLY:
            assert phrase not in text, (name, phrase)
    reference = " ".join(visible_text(page).replace("’", "'")
                         for page in builds["reference"].pages.values())
    assert "The data are synthetic" in reference and "truth we planted" in reference
    assert "measured logs of this folder" in visible_text(builds["own"].pages["ch05_experiments"])
    assert "measured logs of this folder" in visible_text(builds["own"].pages[
        "ch03_identification"])
    assert "designed for another plant" in builds["own"].pages["ch04_design"]


def test_a_rebuild_with_nothing_changed_executes_nothing(builds):
    unchanged = builds["unchanged"]
    assert unchanged.executed == []
    assert "Executing notebook" not in unchanged.log
    assert unchanged.ledger == builds["reference"].ledger


def test_new_inputs_execute_every_notebook(builds):
    # The own rig lives in a scratch folder of this test run: new inputs, so everything executes.
    assert set(builds["own_first"].executed) == set(book_notebooks())


def test_switching_the_data_folder_shows_the_new_rig_on_every_page(builds, own_rig):
    own = builds["own"]
    # Its notebooks executed in the other build just before, for exactly these inputs: this
    # build, in the reference's tree, reads them instead of executing them again.
    assert own.executed == []
    assert own.ledger["data"] == str(own_rig.resolve())
    assert own.ledger["reference"] is False
    experiment_claims = sum(claim.value.startswith("exp.") for claim in claims.CLAIMS)
    assert experiment_claims > 0  # the lab logged all five experiments: every claim is computed
    assert {claim["status"] for claim in own.ledger["claims"]} == {"n/a"}
    assert own.ledger["counts"]["n/a"] == len(claims.CLAIMS)
    # The ledger page itself shows the new rig, not the reference's statuses.
    assert "reproduced</td>" not in own.pages["ledger"]
    assert "differs</td>" not in own.pages["ledger"]


def test_switching_back_reuses_the_executed_notebooks(builds):
    back = builds["back"]
    assert back.executed == []
    assert back.ledger == builds["reference"].ledger
    assert "reproduced</td>" in back.pages["ledger"]


@pytest.fixture(scope="module")
def report(own_rig, builds) -> dict:
    return pipeline.report(data.load(own_rig))


def test_the_own_rigs_pages_show_its_own_numbers(builds, report):
    values = report["values"]
    assert builds["own"].ledger["inputs"] == builds["own_first"].ledger["inputs"]
    executed = executed_notebooks(builds["own"].ledger["inputs"])
    assert set(executed) == {Path(name).stem for name in book_notebooks()}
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
        assert executed[page]["count_na"] + executed[page]["count_no_data"] == total, page
        assert executed[page]["count_reproduced"] == 0 and executed[page]["count_differs"] == 0
    assert executed["appB_own_rig"]["folder_kind"] == "not the thesis reference"


def test_the_own_rig_is_identified_designed_and_simulated_for_itself(own_rig, builds, report):
    rig = data.load(own_rig)
    assert not rig.is_reference and not rig.synthetic
    assert rig.constants.spring_constant_N_per_m == pytest.approx(LAB_RIG["spring"] * 1e3)
    assert rig.constants.sample_rate_Hz == LAB_RIG["rate"] and len(rig.experiments) == 5
    own = report["values"]
    assert own["ident.process_gain_rad_per_A_s"] == pytest.approx(LAB_RIG["kp"], rel=0.01)
    assert own["ident.process_time_constant_s"] == pytest.approx(LAB_RIG["tp"], rel=0.01)
    # The thesis's method on its own plant, not the thesis's numbers (issue 23).
    assert report["design"]["gamma_rule_applied"] == "thesis_ratio"
    from fes import choices

    assert own["design.ours.gamma"] == pytest.approx(
        choices.thesis_choices().gamma.value / pipeline.thesis_optimal_gamma()
        * own["design.optimal.gamma"], rel=1e-9)
    assert own["design.feedforward_gain_used"] == pytest.approx(own["ff.ours.constant_gain"])
    reference = pipeline.compute_values(data.load())
    for key in ("model.natural_frequency_rad_s", "design.optimal.gamma",
                "design.ours.gain_margin_dB", "design.ours.bandwidth_Hz",
                "robust.ours.rs_margin_lower_pct", "robust.ours.rp_margin_pct",
                "sim.disturbance_5mm_max_deviation_N"):
        assert not math.isclose(own[key], reference[key], rel_tol=1e-3), key
    assert pipeline.plants(rig).ours.process_gain_rad_per_A_s == pytest.approx(
        own["ident.process_gain_rad_per_A_s"])
    assert own["design.ours.internally_stable"] == 1.0
    assert {record["status"] for record in report["claims"]} == {"n/a"}


def test_the_labs_exports_are_read_as_they_come_and_never_edited(own_rig, builds):
    before = json.loads((own_rig.parent / "logs-before.json").read_text())
    assert log_digests(own_rig) == before
    first = (own_rig / "messungen" / "rbs_lauf01.txt").read_text(encoding="utf-8")
    assert first.startswith("Messdaten-Export") and "\t" in first  # preamble and tabs, as logged
    status = subprocess.run([sys.executable, "-m", "fes", "check", "--data", str(own_rig)],
                            capture_output=True, text=True)
    assert status.returncode == 0 and status.stdout.rstrip().endswith("OK"), status.stderr
    assert status.stderr == ""
    for name in ("own", "own_first"):
        assert "Traceback" not in builds[name].log and "ERROR" not in builds[name].log, name


def test_the_labs_sentences_agree_with_its_numbers(own_rig, builds, report):
    rig = data.load(own_rig)
    values = report["values"]
    said = check_sentences(rig, values, pipeline.requirement_results(rig))
    pages = {name: visible_text(page).replace("’", "'") for name, page in
             builds["own"].pages.items()}
    # The sentences of issue 23, now chosen from this rig's numbers.
    assert said["resonance_band"] in pages["ch03_model"]
    assert "rig's 1500 Hz" in pages["ch04_design"] and "1000 Hz is high enough" in (
        pages["ch04_design"])
    assert "With the thesis's $P_1$" not in pages["ch04_design"]
    assert "this rig's identified" in pages["ch04_design"]
    assert "never measured" not in pages["ch04_robustness"]
    assert "was measured" in pages["ch04_robustness"]
    assert said["robust_performance"] in pages["ch04_robustness"]
    assert said["feedforward_5mm"] in pages["ch05_simulation"]
    assert "with room to spare. The whole" not in pages["ch05_simulation"]
    bandwidth_bound = rig.requirements.bandwidth.bound
    ratio = pipeline.simulations(rig).requirements.amplitude_ratio_at(bandwidth_bound)
    summary = prose.requirements_summary(pipeline.requirement_results(rig), ratio)
    assert summary.replace("’", "'") in pages["ch05_simulation"]
    assert "warning at the top" not in pages["ch05_experiments"]
    assert "logged (the bench)" in pages["ch05_experiments"]
    assert "happen to grow" not in pages["ch06_conclusions"]
    assert "(50 Hz)" in pages["ch03_identification"] and "thesis's truth" in (
        pages["ch03_identification"])
    # One Kp: both fits, each named, on the ledger page.
    assert said["identified_models"] in pages["ledger"]


def test_no_page_prints_an_object_repr_on_the_site_or_in_the_pdf(builds):
    """Where a table or a value belongs, no page shows an object's repr (``<pandas.io.formats.
    style.Styler at 0x...>``): not the site's pages of either rig, nor the form the PDF prints
    of any output of the executed notebooks (:func:`fes.pdf.printed_form`; a pandas ``Styler``
    has no printable form of its own, and the PDF prints the table of its HTML)."""
    import html

    from jupyter_cache import get_cache

    from fes import pdf

    for name in ("reference", "own"):
        for page, text in builds[name].pages.items():
            assert not pdf.OBJECT_REPR.search(html.unescape(text)), (name, page)
    stamp = builds["reference"].ledger["inputs"]
    store = get_cache(str(cache.cache_dir() / sphinxext.NOTEBOOKS_FOLDER / stamp[:20]))
    printed = 0
    for record in store.list_cache_records():
        notebook = store.get_cache_bundle(record.pk).nb
        for cell in notebook.cells:
            tags = cell.metadata.get("tags", [])
            if cell.cell_type != "code" or {"remove-cell", "remove-output"} & set(tags):
                continue
            for output in cell.get("outputs", []):
                forms = output.get("data", {"text/plain": output.get("text", "")})
                form = pdf.printed_form(forms)
                printed += form == "table"
                assert not (form == "text/plain" and pdf.OBJECT_REPR.search(forms["text/plain"])), \
                    (Path(record.uri).name, forms["text/plain"][:80])
    assert printed >= 4  # the Stylers of sections 3.3, 4.x and the ledger, among the tables
