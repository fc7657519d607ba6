"""The README's ledger block is what the current code computes on the reference data."""

import importlib.util
import sys
from pathlib import Path

from fes import data, pipeline

ROOT = Path(__file__).resolve().parent.parent


def test_readme_ledger_block_is_current():
    spec = importlib.util.spec_from_file_location("readme_ledger",
                                                  ROOT / "tools" / "readme_ledger.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["readme_ledger"] = module
    spec.loader.exec_module(module)
    rig = data.load()
    ledger = pipeline.ledger(rig)
    document = {"fingerprint": rig.fingerprint, "counts": ledger.counts(),
                "claims": ledger.records(), "reference": rig.is_reference}
    block = module.BLOCK.search((ROOT / "README.md").read_text(encoding="utf-8"))
    assert block is not None, "README.md has no ledger block"
    assert module.same_block(block.group(2), module.render(document)), (
        "README.md's ledger block is stale: build the book and run python tools/readme_ledger.py")
