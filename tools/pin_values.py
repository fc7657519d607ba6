"""Pin our value of every claim on the thesis reference data: ``fes/pinned_values.json``.

``fes.claims.check`` compares each value with its pin (relative tolerance
``fes.claims.PIN_RELATIVE_TOLERANCE``), whatever the claim's status, so that a value that drifts
fails the notebooks' hidden cells and the tests instead of moving unseen. After a deliberate
change of a computation::

    python tools/pin_values.py            # recompute on data/ and rewrite the pins
    python tools/pin_values.py --check    # exit 1 if a pin is stale
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(ROOT))
    from fes import claims, data, pipeline

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    arguments = parser.parse_args(argv)
    rig = data.load(data.DEFAULT_DATA_DIR)
    ledger = pipeline.ledger(rig)
    values = {key: value for result in ledger.results
              for key, value in claims.pin_entries(result).items()}
    if arguments.check:
        pins = claims.pinned_values()
        stale = [key for key, value in values.items() if key not in pins or not math.isclose(
            value, pins[key], rel_tol=claims.PIN_RELATIVE_TOLERANCE,
            abs_tol=claims.PIN_ABSOLUTE_TOLERANCE)]
        stale += sorted(set(pins) - set(values))
        if stale:
            print("pin values: stale pins for " + ", ".join(stale), file=sys.stderr)
            return 1
        print(f"pin values: {len(values)} pins match")
        return 0
    document = {"note": "Our value of every claim on the thesis reference data (data/, "
                        f"fingerprint {rig.fingerprint[:12]}); fes.claims.check fails when one "
                        "drifts. Rewrite with python tools/pin_values.py after a deliberate "
                        "change.",
                "values": values}
    claims.PINNED_FILE.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    print(f"pin values: wrote {len(values)} pins to {claims.PINNED_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
