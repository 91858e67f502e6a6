"""`fwjsb run`: fly scenarios and write their flights (run folders), optionally opening the viewer."""

from __future__ import annotations

from fwjsb.cli.common import fly_and_keep, print_summary, run_dirs, warn_about
from fwjsb.cli.stop import EXIT_FAULT, EXIT_OK, STOP, check_stop
from fwjsb.cli.view import open_viewer


def cmd_run(args) -> int:
    from fwjsb.scenario.loader import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]  # all validated before any flies
    check_stop()
    outs = run_dirs(scenarios, args.out)
    code = EXIT_OK
    for sc, out in zip(scenarios, outs, strict=True):
        warn_about(sc)
        flight, out = fly_and_keep(sc, out, rrd=not args.no_rrd)
        print_summary(flight, out)
        if flight.status == "interrupted" or STOP():
            return STOP.exit_code
        if flight.fault:
            code = EXIT_FAULT
        if not args.no_rrd and (args.spawn or args.serve_web):
            viewer = open_viewer(out / "flight.rrd", web=args.serve_web, what="the flight")
            code = code or viewer
    return code
