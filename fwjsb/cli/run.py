"""`fwjsb run`: fly scenarios and write their flights (run folders), optionally opening the viewer."""

from __future__ import annotations

from fwjsb.cli.common import fly_and_keep, live_target, print_summary, run_dirs, warn_about
from fwjsb.cli.stop import EXIT_FAULT, EXIT_OK, STOP, check_stop
from fwjsb.cli.view import open_viewer
from fwjsb.core.errors import InputError


def cmd_run(args) -> int:
    from fwjsb.scenario.loader import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]  # all validated before any flies
    check_stop()
    outs = run_dirs(scenarios, args.out)
    if (args.live or args.connect is not None) and (args.spawn or args.serve_web):
        raise InputError("--live" if args.live else "--connect", "streams to a viewer already: leave out "
                         f"{'--spawn' if args.spawn else '--serve-web'}")
    target, viewer = live_target(args)
    live = None
    if target is not None:
        from fwjsb.outputs.viewer.live import LiveRuns

        live = LiveRuns(target)
    code = EXIT_OK
    try:
        for sc, out in zip(scenarios, outs, strict=True):
            warn_about(sc)
            flight, out = fly_and_keep(sc, out, rrd=not args.no_rrd, live=live)
            print_summary(flight, out)
            if flight.status == "interrupted" or STOP():
                return STOP.exit_code
            if flight.fault:
                code = EXIT_FAULT
            if not args.no_rrd and (args.spawn or args.serve_web):
                code = code or open_viewer(out / "flight.rrd", web=args.serve_web, what="the flight")
    finally:
        if viewer is not None:
            viewer.serve_until_stopped()  # a web viewer keeps serving the flights until Ctrl-C
    return code
