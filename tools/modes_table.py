"""Regenerate docs/aircraft.md's table of the airplane's linear modes over its envelope.

    python -m tools.modes_table            # print it
    python -m tools.modes_table --write    # and write it into docs/aircraft.md
"""

import sys
from pathlib import Path

from fwjsb.outputs.aircraft_report import envelope_table
from fwjsb.outputs.markdown import replace_block

DOC = Path(__file__).resolve().parents[1] / "docs" / "aircraft.md"


def main() -> None:
    body = envelope_table()
    print(body)
    if "--write" in sys.argv:
        replace_block(DOC, "modes", body)


if __name__ == "__main__":
    main()
