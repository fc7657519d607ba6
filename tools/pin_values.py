"""Pin our value of every claim on the thesis reference data: ``fes/pinned_values.json``.

``fes.claims.check`` compares each value with its pin, whatever the claim's status, within the
tolerance that the value's numerics justify (``fes.pins``: direct linear algebra 1e-9, the fitted
plant 3e-5, the mu solvers and the simulations 1e-4, relative), so that a value that drifts fails
the tests and the strict build instead of moving unseen, while another processor's last bits do
not. The file states, beside each value, its numerics and tolerance, and the reason for each
tolerance. After a deliberate change of a computation::

    python tools/pin_values.py            # recompute on data/ and rewrite the pins
    python tools/pin_values.py --check    # exit 1 if a pin is stale
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(ROOT))
    from fes import claims, data, pins, pipeline
    from fes.book import lessons
    from fes.book.pages import pinned as page_lessons

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    arguments = parser.parse_args(argv)
    rig = data.load(data.DEFAULT_DATA_DIR)
    ledger = pipeline.ledger(rig)
    values = {key: value for result in ledger.results
              for key, value in claims.pin_entries(result).items()}
    if arguments.check:
        pinned = pins.pinned_values()
        stale = [key for key, value in values.items()
                 if pins.drift_problem(key, value, pinned) is not None]
        stale += sorted(set(pinned) - set(values))
        lesson_values = page_lessons.lesson_values(rig)
        stale += [key for key, value in lesson_values.items()
                  if lessons.problem(key, value) is not None]
        if stale:
            print("pin values: stale pins for " + ", ".join(stale), file=sys.stderr)
            return 1
        print(f"pin values: {len(values)} pins match within their tolerances")
        return 0
    document = {
        "note": "Our value of every claim on the thesis reference data (data/, fingerprint "
                f"{rig.fingerprint[:12]}), with how it is computed and the tolerance that "
                "follows (fes/ledger/pins.py); fes.claims.check fails when one leaves it. Rewrite with "
                "python tools/pin_values.py after a deliberate change.",
        "numerics": pins.numerics_document(),
        "values": {key: {"value": value, "numerics": pins.numerics_of(key).name,
                         "relative_tolerance": pins.numerics_of(key).relative}
                   for key, value in values.items()},
    }
    pins.PINNED_FILE.write_text(json.dumps(document, indent=1) + "\n", encoding="utf-8")
    print(f"pin values: wrote {len(values)} pins to {pins.PINNED_FILE}")
    lesson_values = page_lessons.lesson_values(rig)
    lessons.LESSON_FILE.write_text(
        json.dumps(lessons.document(lesson_values, rig.fingerprint), indent=1) + "\n",
        encoding="utf-8")
    print(f"pin values: wrote {len(lesson_values)} lesson values to {lessons.LESSON_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
