"""`fwjsb aircraft`: an airplane's trim and linear modes at a flight condition."""

from __future__ import annotations

from fwjsb.cli.stop import EXIT_OK
from fwjsb.core.errors import InputError


def cmd_aircraft(args) -> int:
    from fwjsb.core.resources import aircraft_names
    from fwjsb.outputs.aircraft_report import condition, text

    if args.name not in aircraft_names():
        raise InputError("aircraft", f"unknown aircraft {args.name!r:.40} (shipped: {', '.join(aircraft_names())})")
    if not 5.0 <= args.airspeed <= 40.0:
        raise InputError("--airspeed", f"must be within 5-40 m/s, got {args.airspeed:g}")
    if not -20.0 <= args.gamma <= 20.0:
        raise InputError("--gamma", f"must be within +-20 deg, got {args.gamma:g}")
    from fwjsb.core.errors import TrimError

    try:
        print(text(condition(args.name, args.variant, args.airspeed, args.gamma), args.name, args.variant))
    except TrimError as e:
        raise InputError("--airspeed/--gamma", e.what) from None
    return EXIT_OK
