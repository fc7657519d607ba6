"""Running a chapter on a hosted kernel (Colab), where the companion is not installed.

Every chapter starts with a hidden cell that calls :func:`setup_if_hosted`. On a local install,
in the tests and in the book's build it finds ``fes`` importable and does nothing (this module is
part of ``fes``, so the cell imports it only after checking). On Colab, where ``fes`` is missing,
the cell itself clones the companion at :data:`RELEASE` from :data:`REPOSITORY` and installs it;
Binder needs nothing, since it builds its environment from the repository's ``requirements.txt``,
which installs the package.

:data:`RELEASE` is the tag of this version (``v`` + :data:`fes.__version__`); a test keeps the
chapters' setup cells, this module and the version in step.
"""

from __future__ import annotations

from fes import __version__

REPOSITORY = "https://github.com/fes-thesis-companion/fes-book"
"""The upstream repository; ``_config.yml``'s ``repository.url`` is the same."""
RELEASE = f"v{__version__}"
"""The tag the chapters' setup cells install on a hosted kernel."""

SETUP_CELL = f'''# On a hosted kernel (Colab) this installs the companion at the tag this page was built from;
# with the companion installed (a local install, Binder, the book's own build) it does nothing.
import importlib.util
import os
import subprocess
import sys

if importlib.util.find_spec("fes") is None and "google.colab" in sys.modules:
    FES_RELEASE, FES_REPOSITORY = "{RELEASE}", "{REPOSITORY}"
    subprocess.run(["git", "clone", "--quiet", "--depth", "1", "--branch", FES_RELEASE,
                    FES_REPOSITORY, "/content/fes-book"], check=True)
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "-e", "/content/fes-book"],
                   check=True)
    sys.path.insert(0, "/content/fes-book")
    os.chdir("/content/fes-book/book")
'''
"""The source of the hidden first code cell of every chapter (tagged ``remove-cell``)."""
