"""`python -m fwjsb.cli`: the same as the `fwjsb` console script (signals caught before the heavy imports)."""

import sys

from fwjsb.cli.entry import main

sys.exit(main())
