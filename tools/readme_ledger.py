"""Put the ledger's headline counts from the last book build into README.md.

The ledger page writes ``_build/ledger.json`` (the data folder, its fingerprint, the counts and
every claim) each time it runs. This script renders the counts into the block of README.md
between ``<!-- ledger:start -->`` and ``<!-- ledger:end -->``::

    python tools/readme_ledger.py           # rewrite the block from _build/ledger.json
    python tools/readme_ledger.py --check   # exit 1 if README.md does not match the build

CI runs ``--check`` after building the book, so the README never shows counts the build did not
produce. Only a build on the thesis reference data may be written into the README.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
LEDGER_JSON = ROOT / "_build" / "ledger.json"
BLOCK = re.compile(r"(<!-- ledger:start -->\n)(.*?)(<!-- ledger:end -->)", re.S)


def render(document: dict) -> str:
    """The README block for a ledger document."""
    sys.path.insert(0, str(ROOT))
    from fes.claims import BASES, basis_counts, basis_headline, thesis_text

    differing = [claim for claim in document["claims"] if claim["status"] == "differs"
                 and not claim.get("counted_in")]
    table = basis_counts(document["claims"])
    lines = [f"**{basis_headline(document['claims'])}** (from the last build of the book on the "
             f"thesis reference data, `{document['fingerprint'][:12]}`). Only an *independent* "
             "claim, computed from our data and methods without the thesis's number, counts as "
             "reproduced; the others agree by calibration, by construction, or as a requirement "
             "met, and those read off the virtual rig's logs (the synthetic bench) cannot "
             "reproduce a bench result. Claims that the position part's motion sets rest on our "
             "position controller (the thesis's is not given) and are counted apart; a result "
             "the thesis states twice is counted once. The ledger page gives the rule that sets "
             "each basis.", "",
             "| basis | claims | agree | consistent | differ |", "|---|---|---|---|---|"]
    for basis in BASES:
        row = table[basis]
        lines.append(f"| {basis} | {sum(row.values())} | {row['reproduced']} | "
                     f"{row['consistent']} | {row['differs']} |")
    lines.append("")
    if differing:
        lines.append("The claims that differ (the ledger and chapter 6 give the reason for each):")
        lines.append("")
        for claim in differing:
            thesis = thesis_text(claim["relation"], f"{claim['thesis']:g}", claim["unit"])
            ours = thesis_text("=", claim["ours_text"], claim["unit"])
            lines.append(f"- `{claim['id']}` ({claim['where']}): thesis {thesis}, ours {ours}")
    return "\n".join(lines) + "\n"


OURS = re.compile(r"ours (-?\d[\d.]*(?:e[-+]?\d+)?)")
"""Our values in the block, which print with the digits their numerics hold (fes.pins)."""


def same_block(readme: str, wanted: str) -> bool:
    """Whether the README's block says what the build says: the same text, and each of our values
    within one unit of its last printed digit. A value printed with the digits it holds can still
    sit at a rounding boundary, where another processor's last bits flip its last digit.

    >>> same_block("ours 955 %", "ours 954 %"), same_block("ours 955 %", "ours 957 %")
    (True, False)
    >>> same_block("2 claims; ours 0.998", "3 claims; ours 0.998")
    False
    """
    from decimal import Decimal

    if OURS.sub("ours #", readme) != OURS.sub("ours #", wanted):
        return False
    for printed, computed in zip(OURS.findall(readme), OURS.findall(wanted)):
        unit = 10.0 ** Decimal(printed).as_tuple().exponent
        if abs(float(printed) - float(computed)) > unit * (1 + 1e-9):
            return False
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare instead of writing")
    arguments = parser.parse_args(argv)
    if not LEDGER_JSON.exists():
        print(f"readme ledger: {LEDGER_JSON} is missing; build the book first", file=sys.stderr)
        return 2
    document = json.loads(LEDGER_JSON.read_text(encoding="utf-8"))
    if not document["reference"]:
        print("readme ledger: the last build used a data folder other than the thesis "
              "reference; rebuild on data/ first", file=sys.stderr)
        return 2
    text = README.read_text(encoding="utf-8")
    match = BLOCK.search(text)
    if match is None:
        print("readme ledger: README.md has no ledger block", file=sys.stderr)
        return 2
    wanted = render(document)
    if arguments.check:
        if not same_block(match.group(2), wanted):
            print("readme ledger: README.md does not match the build; run "
                  "python tools/readme_ledger.py", file=sys.stderr)
            return 1
        print(f"readme ledger: README.md matches the build ({document['headline']})")
        return 0
    README.write_text(text[:match.start(2)] + wanted + text[match.end(2):], encoding="utf-8")
    print(f"readme ledger: wrote {document['headline']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
