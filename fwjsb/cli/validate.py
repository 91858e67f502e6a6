"""`fwjsb validate` and `fwjsb schema`: scenario files checked without flying, and their JSON Schema."""

from __future__ import annotations

import sys

from fwjsb.cli.common import warn_about
from fwjsb.cli.stop import EXIT_INPUT, EXIT_OK
from fwjsb.core.errors import InputError


def cmd_validate(args) -> int:
    from fwjsb.scenario.loader import load_scenario

    bad = 0
    for p in args.scenarios:
        try:
            sc = load_scenario(p, args.set)
            print(f"ok: {p} ({sc.name}, {sc.plant}, {sc.duration_s:g} s at {sc.rate_hz:g} Hz)")
            warn_about(sc, str(p))
        except InputError as e:
            print(f"fwjsb: {e}", file=sys.stderr)
            bad += 1
    return EXIT_INPUT if bad else EXIT_OK


def cmd_schema(args) -> int:
    import json

    from fwjsb.scenario.schema import json_schema

    print(json.dumps(json_schema(), indent=2, sort_keys=True))
    return EXIT_OK
