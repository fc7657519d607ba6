"""tools/setup_cell.py: one source for the chapters' hosted setup cell, rewritten on a bump."""

from __future__ import annotations

import importlib.util
import json
import shutil
from pathlib import Path

from fes.book import hosted

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("setup_cell", ROOT / "tools" / "setup_cell.py")
setup_cell = importlib.util.module_from_spec(spec)
spec.loader.exec_module(setup_cell)


def test_the_checkouts_cells_are_the_one_source():
    assert setup_cell.notebooks(ROOT / "book"), "no setup cell found"
    assert setup_cell.differing(ROOT / "book", hosted.SETUP_CELL) == []
    assert setup_cell.main(["--check"]) == 0


def test_a_rewrite_changes_the_setup_cell_and_nothing_else(tmp_path):
    original = ROOT / "book" / "ch01_introduction.ipynb"
    copy = tmp_path / original.name
    shutil.copy(original, copy)
    # Written back unchanged, the file is the same bytes: the tool does not reformat notebooks.
    assert setup_cell.rewritten(original.read_text(encoding="utf-8"),
                                hosted.SETUP_CELL) == original.read_text(encoding="utf-8")
    bumped = hosted.SETUP_CELL.replace(hosted.RELEASE, "v9.9.9")
    assert setup_cell.main(["--check", "--book", str(tmp_path)]) == 0
    copy.write_text(setup_cell.rewritten(copy.read_text(encoding="utf-8"), bumped),
                    encoding="utf-8")
    assert setup_cell.main(["--check", "--book", str(tmp_path)]) == 1
    assert setup_cell.main(["--book", str(tmp_path)]) == 0
    assert copy.read_bytes() == original.read_bytes()
    cells = json.loads(copy.read_text(encoding="utf-8"))["cells"]
    assert "".join(next(c for c in cells if c["cell_type"] == "code")["source"]) == \
        hosted.SETUP_CELL
