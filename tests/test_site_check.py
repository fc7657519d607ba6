"""The browser check of the built site (tools/site_check.py) on hand-made pages.

These need Debian's chromium (``.ci/run`` installs it) and are skipped without it. The check
of the real site runs in CI after the book is built: ``python tools/site_check.py``.
"""

import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = shutil.which("chromium")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")


def load_site_check():
    spec = importlib.util.spec_from_file_location("site_check", ROOT / "tools" / "site_check.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["site_check"] = module  # dataclasses look their module up while defined
    spec.loader.exec_module(module)
    return module


PNG = (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x06\x00\x00"
       b"\x00\x1f\x15\xc4\x89\x00\x00\x00\rIDATx\x9cc\xf8\xcf\xc0\xf0\x1f\x00\x05\x00\x01\xff"
       b"\x89\x99=\x1d\x00\x00\x00\x00IEND\xaeB`\x82")
FILLER = "<p>" + "A paragraph of text. " * 20 + "</p>"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    (site / "book").mkdir()
    (site / "book" / "dot.png").write_bytes(PNG)
    pages = {
        "good.html": f'<main>{FILLER}<img src="dot.png"></main>',
        "broken_image.html": f'<main>{FILLER}<img src="missing.png"></main>',
        "untypeset.html": f'<main>{FILLER}<span class="math">\\(x^2\\)</span></main>',
        "traceback.html": (f'<main>{FILLER}<div class="cell_output"><pre>Traceback (most recent '
                           'call last):\n  ValueError: boom</pre></div></main>'),
        "external.html": f'<main>{FILLER}<img src="http://example.invalid/x.png"></main>',
        "banner.html": (f'<aside><span class="fes-inputs">Built from the data folder '
                        f'<code>data</code> (fingerprint <code>0123456789ab</code>)</span></aside>'
                        f'<main>{FILLER}</main>'),
    }
    for name, body in pages.items():
        (site / "book" / name).write_text(f"<html><head><title>{name}</title></head>"
                                          f"<body>{body}</body></html>")
    check = load_site_check()
    server, base = check.serve(site)
    browser = check.Chromium(CHROMIUM)
    try:
        found = {name: check.check_page(browser, base, f"book/{name}", settle_s=5.0)
                 for name in pages}
    finally:
        browser.close()
        server.shutdown()
    return found


def test_a_good_page_passes(results):
    assert results["good.html"].failures(None) == []
    assert results["good.html"].report["images"] == 1


@pytest.mark.parametrize("page, fault", [("broken_image.html", "images not loaded"),
                                         ("untypeset.html", "not typeset by MathJax"),
                                         ("traceback.html", "error or traceback"),
                                         ("external.html", "outside localhost")])
def test_each_fault_is_caught(results, page, fault):
    problems = results[page].failures(None)
    assert any(fault in problem for problem in problems), problems


def test_the_data_banner_is_required_when_the_build_names_a_fingerprint(results):
    assert results["banner.html"].failures(None, "0123456789abcdef") == []
    problems = results["good.html"].failures(None, "0123456789abcdef")
    assert any("no data banner" in problem for problem in problems), problems


def test_ledger_rows_are_counted(results):
    assert any("ledger table" in problem for problem in results["good.html"].failures(49))
