"""Check the built site as a reader sees it, in headless Chromium.

Serves ``_build/html`` on localhost, opens every page of the book in Debian's ``chromium``
(driven over the DevTools protocol on a pipe, so nothing beyond the standard library is needed),
and checks on each page that

* every equation was typeset by MathJax, without a TeX error;
* every image loaded;
* no notebook output shows a traceback, an error or text written to stderr;
* the page asked for nothing outside localhost, so the site works offline (JavaScript
  exceptions are listed as notes: those seen come from the theme's scripts);

that the banner of ``fes.sphinxext`` names the data folder's fingerprint of the build
(``_build/ledger.json``); and on the ledger page that the table lists every claim of the
registry. Before the browser, without it (:func:`static_failures`): links, anchors, alt texts,
the launch and download buttons, that every executed-notebook download carries its outputs and
is one of the book's pages, and with ``--student`` that no page, download or source holds a
solution and every launch button opens the student branch. Screenshots of the
landing page and of one chapter are written under ``_build/screenshots/``. Usage::

    python tools/site_check.py [--html _build/html] [--chromium /usr/bin/chromium]

Exits 1 and lists every failure if any check fails.
"""

from __future__ import annotations

import argparse
import base64
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlparse

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--hide-scrollbars",
                  "--remote-debugging-pipe")
SCREENSHOTS = {"index": "book/index.html", "chapter": "book/ch04_design.html"}

PAGE_REPORT = r"""
(() => {
  const maths = Array.from(document.querySelectorAll('.math'));
  const untypeset = maths.filter(m => !m.querySelector('mjx-container')).length;
  const texErrors = document.querySelectorAll('mjx-merror').length;
  const images = Array.from(document.querySelectorAll('article img, main img'));
  const broken = images.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src);
  const outputs = Array.from(document.querySelectorAll('.cell_output, .output'));
  const tracebacks = outputs.filter(o => /Traceback \(most recent call last\)|Error:|Exception:/
                                         .test(o.innerText)).length;
  const stderr = document.querySelectorAll('.output.stderr, .stderr').length;
  const tables = Array.from(document.querySelectorAll('table'));
  const ledgerRows = Math.max(0, ...tables.map(t => t.querySelectorAll('tbody tr').length));
  return JSON.stringify({title: document.title, maths: maths.length, untypeset, texErrors,
                         images: images.length, broken, tracebacks, stderr, ledgerRows,
                         banner: (document.querySelector('.fes-inputs') || {innerText: ''})
                                   .innerText,
                         text: document.body.innerText.length});
})()
"""


class Chromium:
    """A headless Chromium driven over ``--remote-debugging-pipe`` (fd 3 in, fd 4 out)."""

    def __init__(self, executable: str):
        self._profile = tempfile.mkdtemp(prefix="fes-chromium-")
        to_browser_read, self._to_browser = os.pipe()
        self._from_browser, from_browser_write = os.pipe()

        def wire_pipes() -> None:
            # Chromium reads commands on fd 3 and writes replies on fd 4. Copy both ends out of
            # the way first, so that neither dup2 overwrites the other's source.
            read_end, write_end = os.dup(to_browser_read), os.dup(from_browser_write)
            os.dup2(read_end, 3)
            os.dup2(write_end, 4)

        self._process = subprocess.Popen(
            [executable, *CHROMIUM_FLAGS, f"--user-data-dir={self._profile}",
             "--window-size=1300,900", "about:blank"],
            pass_fds=(3, 4, to_browser_read, from_browser_write), stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL, preexec_fn=wire_pipes)
        os.close(to_browser_read)
        os.close(from_browser_write)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout_s: float = 60.0) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            reply = self._read()
            if reply.get("id") == self._next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)
        raise TimeoutError(method)

    def _read(self) -> dict:
        while b"\0" not in self._buffer:
            chunk = os.read(self._from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(raw)

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout_s=5)
        except Exception:  # noqa: BLE001 - the browser may already be gone
            pass
        self._process.wait(timeout=10)
        shutil.rmtree(self._profile, ignore_errors=True)


@dataclass
class PageResult:
    path: str
    report: dict
    external_requests: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)
    exceptions: list[str] = field(default_factory=list)

    def failures(self, claims_expected: int | None, fingerprint: str | None = None) -> list[str]:
        """What is wrong with the page; ``fingerprint``, if given, must be in its data banner."""
        r, problems = self.report, []
        if fingerprint is not None and fingerprint[:12] not in r.get("banner", ""):
            problems.append(f"no data banner naming the fingerprint {fingerprint[:12]}")
        if r["untypeset"]:
            problems.append(f"{r['untypeset']} of {r['maths']} equations not typeset by MathJax")
        if r["texErrors"]:
            problems.append(f"{r['texErrors']} TeX errors")
        if r["broken"]:
            problems.append(f"images not loaded: {r['broken']}")
        if r["tracebacks"]:
            problems.append(f"{r['tracebacks']} outputs show an error or traceback")
        if r["stderr"]:
            problems.append(f"{r['stderr']} outputs written to stderr")
        if self.external_requests:
            problems.append(f"requests outside localhost: {self.external_requests[:5]}")
        if self.failed_requests:
            problems.append(f"failed requests: {self.failed_requests[:5]}")
        if r["text"] < 200:
            problems.append("the page is (nearly) empty")
        if claims_expected is not None and r["ledgerRows"] < claims_expected:
            problems.append(f"ledger table has {r['ledgerRows']} rows, expected {claims_expected}")
        return problems


def serve(directory: Path) -> tuple[http.server.ThreadingHTTPServer, str]:
    handler = functools.partial(_QuietHandler, directory=str(directory))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server, f"http://127.0.0.1:{server.server_address[1]}"


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args) -> None:
        pass


def pages(html: Path) -> list[str]:
    """Every page of the book: the built notebooks and Markdown pages under ``book/``."""
    return sorted(str(p.relative_to(html)) for p in (html / "book").glob("*.html"))


def check_page(browser: Chromium, base: str, path: str, settle_s: float = 20.0,
               screenshot: Path | None = None) -> PageResult:
    target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.send("Target.attachToTarget",
                           {"targetId": target, "flatten": True})["sessionId"]
    for domain in ("Page", "Runtime", "Network"):
        browser.send(f"{domain}.enable", session=session)
    browser.send("Emulation.setDeviceMetricsOverride",
                 {"width": 1300, "height": 900, "deviceScaleFactor": 1, "mobile": False},
                 session=session)
    browser.events.clear()
    browser.send("Page.navigate", {"url": f"{base}/{path}"}, session=session)
    # Wait for the load event, then for MathJax to finish typesetting.
    deadline = time.monotonic() + settle_s
    wait_for_math = """(async () => {
        if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
            await MathJax.startup.promise; }
        return document.readyState; })()"""
    while time.monotonic() < deadline:
        state = browser.send("Runtime.evaluate", {"expression": wait_for_math,
                                                  "awaitPromise": True, "returnByValue": True},
                             session=session)["result"].get("value")
        if state == "complete":
            break
        time.sleep(0.2)
    time.sleep(0.5)
    report = json.loads(browser.send("Runtime.evaluate", {"expression": PAGE_REPORT,
                                                         "returnByValue": True},
                                     session=session)["result"]["value"])
    result = PageResult(path, report)
    host = urlparse(base).netloc
    requests = {}
    for event in browser.events:
        if event.get("sessionId") != session:
            continue
        method, params = event.get("method"), event.get("params", {})
        if method == "Network.requestWillBeSent":
            url = params["request"]["url"]
            requests[params["requestId"]] = url
            if urlparse(url).scheme in ("http", "https") and urlparse(url).netloc != host:
                result.external_requests.append(url)
        elif method == "Network.loadingFailed":
            result.failed_requests.append(requests.get(params["requestId"], "?"))
        elif (method == "Network.responseReceived" and params["response"]["status"] >= 400
              and not params["response"]["url"].endswith("/favicon.ico")):
            # (A browser asks for /favicon.ico by itself; the book does not link one.)
            result.failed_requests.append(f"{params['response']['status']} "
                                          f"{params['response']['url']}")
        elif method == "Runtime.exceptionThrown":
            details = params["exceptionDetails"]
            description = details.get("exception", {}).get("description", "")
            result.exceptions.append(f"{details.get('text', '?')} {description}".strip()[:300])
    if screenshot is not None:
        shot = browser.send("Page.captureScreenshot", {"format": "png"}, session=session)
        screenshot.write_bytes(base64.b64decode(shot["data"]))
    browser.send("Target.closeTarget", {"targetId": target})
    return result


HREF = re.compile(r'(?:href|src)="([^"]+)"')
IDS = re.compile(r'\bid="([^"]+)"')
IMAGE = re.compile(r"<img\b[^>]*>")
ALT = re.compile(r'\balt="([^"]*)"')
CHAPTER = re.compile(r"book/(?:ch\d+|app[A-Z])_[^/]*\.html$")


STUDENT_BRANCH = os.environ.get("FES_STUDENT_BRANCH", "").strip() or "student"
"""The branch the student edition's buttons must open (``fes.sphinxext.student_branch``)."""
SOLUTION_MARK = re.compile(r"\{solution(?:-start|-end)?\}")
LAUNCH_BRANCH = {
    "the Colab button": re.compile(r"colab\.research\.google\.com/github/[^/\"]+/[^/\"]+/blob/"
                                   r"([^/\"]+)/"),
    "the Binder button": re.compile(r"/v2/gh/[^/\"]+/[^/\"]+/([^/?\"]+)"),
    "the source button": re.compile(r"github\.com/[^/\"]+/[^/\"]+/(?:blob|edit|tree)/([^/\"]+)/"),
    "the JupyterHub button": re.compile(r"git-pull\?[^\"]*?branch=([^&\"]+)"),
}
"""Where each launch or source button's URL names the branch it opens."""


def notebook_failures(html: Path, texts: dict[Path, str], student: bool,
                      student_branch: str = STUDENT_BRANCH) -> list[str]:
    """What the notebooks a reader can download or launch must hold:

    * every notebook of ``downloads/`` is one of the book's pages (no stray notebook from the
      tree, such as Jupyter Book's templates in a virtual environment);
    * the executed notebook of a page carries its outputs: at least one, and no fewer code cells
      with outputs than the page shows;
    * in the student edition, no downloadable notebook or source (``downloads/``,
      ``_sources/``) holds a solution, and every launch and source button opens
      ``student_branch``, never the full sources.
    """
    problems = []
    downloads = html / "downloads"
    for path in sorted(downloads.glob("*.ipynb")):
        page = html / "book" / f"{path.stem}.html"
        if not page.is_file():
            problems.append(f"downloads/{path.name} is not a notebook of the book (no page "
                            f"book/{page.name})")
            continue
        try:
            cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        except (OSError, ValueError, KeyError, TypeError):
            problems.append(f"downloads/{path.name} is not a notebook that can be read")
            continue
        code = [cell for cell in cells if cell.get("cell_type") == "code"]
        with_outputs = sum(1 for cell in code if cell.get("outputs"))
        shown = texts.get(page, "").count('class="cell_output')
        if code and (with_outputs == 0 or with_outputs < shown):
            problems.append(f"downloads/{path.name}: {with_outputs} of {len(code)} code cells "
                            f"carry outputs, its page shows {shown} (expected the executed "
                            "notebook, with its outputs)")
    if student:
        offered = sorted(downloads.glob("*.ipynb")) + sorted(
            p for p in (html / "_sources").rglob("*") if p.is_file())
        for path in offered:
            marks = len(SOLUTION_MARK.findall(path.read_text(encoding="utf-8", errors="replace")))
            if marks:
                problems.append(f"{path.relative_to(html)}: the student edition offers "
                                f"{marks} solution marks in it")
        for path, text in texts.items():
            for button, pattern in LAUNCH_BRANCH.items():
                for branch in sorted(set(pattern.findall(text))):
                    if branch != student_branch:
                        problems.append(f"{path.relative_to(html)}: {button} opens the branch "
                                        f"{branch}, not the student branch {student_branch}")
    return problems


def static_failures(html: Path, student: bool = False,
                    student_branch: str = STUDENT_BRANCH) -> list[str]:
    """What the HTML itself must hold, checked without a browser or the network:

    * every internal link and image source resolves to a file of the site, and every anchor
      ``#id`` of a link to exists in its target page;
    * every image of a page's content has a text alternative (not a file name);
    * every chapter page has its launch buttons (Colab, Binder), the theme's download of the
      source and the download of the executed notebook; the ledger page its CSV and JSON;
    * the student edition (``student``) has no solution in it, the full edition has them;
    * the downloads and launch buttons as :func:`notebook_failures` checks them.
    """
    problems = []
    texts = {path: path.read_text(encoding="utf-8") for path in html.rglob("*.html")}
    ids = {path: set(IDS.findall(text)) for path, text in texts.items()}
    solutions = 0
    for path, text in texts.items():
        where = path.relative_to(html)
        if where.parts[0] in ("_static", "_sphinx_design_static") or where.name == "genindex.html":
            continue
        for link in HREF.findall(text):
            if re.match(r"^(?:[a-z]+:|//|#$)", link) or link.startswith("javascript"):
                continue
            target_text, _, anchor = link.partition("#")
            target_text = target_text.split("?")[0]
            target = (path.parent / target_text).resolve() if target_text else path
            if target_text and not target.exists():
                problems.append(f"{where}: link to {link} does not resolve")
            elif anchor and target.suffix == ".html" and target in ids \
                    and anchor not in ids[target]:
                problems.append(f"{where}: anchor #{anchor} not found in {target.name}")
        if where.parts[0] == "book":
            article = text.split('<article', 1)[-1]
            for image in IMAGE.findall(article):
                alt = (ALT.findall(image) or [""])[0].strip()
                if not alt or alt.lower().endswith((".png", ".jpg", ".svg")):
                    problems.append(f"{where}: an image without alt text ({image[:80]})")
        solutions += text.count('class="solution') + text.count("Solution to")
        name = str(where)
        if CHAPTER.search(name) or name.endswith("ledger.html"):
            for needle, what in (("colab.research.google.com", "a Colab button"),
                                 ("mybinder.org", "a Binder button"),
                                 ("fes-download", "the executed notebook's download"),
                                 (".ipynb", "the notebook's download")):
                if needle not in text:
                    problems.append(f"{where}: no {what}")
        if name.endswith("ledger.html"):
            for needle in ("downloads/ledger.csv", "downloads/ledger.json"):
                if needle not in text:
                    problems.append(f"{where}: no link to {needle}")
    if student and solutions:
        problems.append(f"the student edition holds {solutions} solution marks")
    if not student and not solutions:
        problems.append("the full edition holds no solution at all")
    return problems + notebook_failures(html, texts, student, student_branch)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--html", type=Path, default=ROOT / "_build" / "html")
    parser.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    parser.add_argument("--student", action="store_true",
                        help="the student edition: check only that it holds no solution (pages, "
                             "downloads, sources, launch buttons; and the links, alt texts and "
                             "buttons), without the browser")
    parser.add_argument("--student-branch", default=STUDENT_BRANCH,
                        help="with --student: the branch every launch and source button must "
                             f"open (default $FES_STUDENT_BRANCH, else {STUDENT_BRANCH})")
    arguments = parser.parse_args(argv)
    static = static_failures(arguments.html, arguments.student, arguments.student_branch)
    for problem in static:
        print(f"FAIL {problem}")
    print(f"site check: {len(static)} problems in the HTML itself (links, anchors, alt texts, "
          "buttons, solutions, the downloads' outputs)")
    if arguments.student:
        return 1 if static else 0
    if not (arguments.html / "book" / "index.html").exists():
        print(f"site check: no built book under {arguments.html}; build it first", file=sys.stderr)
        return 2
    sys.path.insert(0, str(ROOT))
    from fes import claims

    screenshots = arguments.html.parent / "screenshots"
    screenshots.mkdir(exist_ok=True)
    ledger_json = arguments.html.parent / "ledger.json"
    fingerprint = (json.loads(ledger_json.read_text())["fingerprint"] if ledger_json.is_file()
                   else None)
    server, base = serve(arguments.html)
    browser = Chromium(arguments.chromium)
    failures = 0
    start = time.perf_counter()
    try:
        for path in pages(arguments.html):
            name = next((key for key, value in SCREENSHOTS.items() if value == path), None)
            result = check_page(browser, base, path,
                                screenshot=screenshots / f"{name}.png" if name else None)
            expected = len(claims.CLAIMS) if path.endswith("ledger.html") else None
            problems = result.failures(expected, fingerprint)
            r = result.report
            print(f"{'FAIL' if problems else 'ok  '} {path}: {r['maths']} equations, "
                  f"{r['images']} images" + (f", ledger rows {r['ledgerRows']}" if expected
                                            else ""))
            for problem in problems:
                print(f"       - {problem}")
            for exception in result.exceptions:
                # Reported, not failed: the ones seen come from the theme's own scripts
                # (sphinx-thebe declares its config twice; sphinx-book-theme's scroll observer
                # expects a secondary table of contents), not from this book's content.
                print(f"       note: JavaScript exception: {exception.splitlines()[0]}")
            failures += bool(problems)
    finally:
        browser.close()
        server.shutdown()
    print(f"site check: {len(pages(arguments.html)) - failures} of "
          f"{len(pages(arguments.html))} pages pass in {time.perf_counter() - start:.0f} s; "
          f"screenshots in {screenshots}")
    return 1 if failures or static else 0


if __name__ == "__main__":
    sys.exit(main())
