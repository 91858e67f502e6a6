"""`fwjsb compare`: several laws on the same scenarios, tabulated, with overlays and one recording."""

from __future__ import annotations

import sys
from pathlib import Path

from fwjsb.cli.common import fly, live_target
from fwjsb.cli.progress import Progress
from fwjsb.cli.stop import EXIT_FAULT, EXIT_OK, STOP

ATTITUDE_FAMILIES = ("fwjsb", "ardupilot", "px4")  # controller.attitude's values (fwjsb/control/law.py)


def add_arguments(cp) -> None:
    """compare's own options (the scenario, --set, --plugin and live-viewer ones are fwjsb.cli.main's)."""
    cp.add_argument("--laws", default="flores,l1_tecs,npfg_tecs", help="comma-separated laws (default "
                    "flores,l1_tecs,npfg_tecs; docs/laws.md)")
    cp.add_argument("--attitude", choices=ATTITUDE_FAMILIES, metavar="NAME",
                    help="the attitude controllers every law flies: fwjsb, ardupilot or px4 (the same as --set "
                    "controller.attitude=NAME, after the other --set; default: the file's)")
    cp.add_argument("--out", metavar="DIR", help="output directory (default runs/compare-<timestamp>/); never "
                    "overwritten")
    cp.add_argument("--no-rrd", action="store_true", help="do not write comparison.rrd")


def cmd_compare(args) -> int:
    from fwjsb.outputs.rundir import default_run_dir, normalise_out, refuse_existing
    from fwjsb.studies import compare

    if args.attitude is not None:  # one of the loops' keys: compare carries it to every law (LOOP_KEYS)
        args.set = [*args.set, f"controller.attitude={args.attitude}"]
    laws = compare.parse_laws(args.laws)
    plan = compare.plan_flights(args.scenarios, laws, args.set)  # every flight validated before DIR is claimed
    out = normalise_out(args.out) if args.out is not None else default_run_dir(Path("runs"), "compare")
    refuse_existing(out)  # before a viewer is started for nothing
    target, viewer = live_target(args)
    try:
        return _compare(args, laws, plan, out, target)
    finally:
        if viewer is not None:
            viewer.serve_until_stopped()


def _compare(args, laws, plan, out, target) -> int:
    from fwjsb.outputs.rundir import OutputError, claim_run_dir, move_into_place
    from fwjsb.studies import compare

    live = None
    if target is not None:
        from fwjsb.outputs.viewer.live import LiveComparison

        live = LiveComparison(target, laws)
    tmp = claim_run_dir(out)  # DIR.incomplete first: a run killed mid-way leaves it, plainly marked
    writer = compare.ComparisonWriter(tmp)  # each flight's series to disk as it lands: memory is one flight's
    with Progress() as bars:
        every = bars.add("compare", len(plan), "flights")
        flown = [0]

        def fly_one(sc):
            flight = fly(sc, label=f"{sc.name} / {sc.controller.law}", live=live)
            flown[0] += 1
            every.update(flown[0])
            return flight

        try:
            flights = compare.fly_all(args.scenarios, laws, args.set, fly=fly_one, should_stop=STOP, plan=plan,
                                      keep=writer.add)
        except OSError as e:
            raise OutputError(str(tmp), f"could not write a flight ({e.strerror or e})") from None
    if live is not None:
        live.close()
    interrupted = STOP() or any(f.status == "interrupted" for _, _, f in flights)
    print(compare.markdown(compare.table(flights)))
    try:
        writer.finish(rrd=not args.no_rrd)
    except OSError as e:
        rerun_sink = sys.modules.get("fwjsb.outputs.viewer.files")
        if rerun_sink is not None and rerun_sink.abandoned_streams:  # a stuck writer would hang the exit
            STOP.abandon = True
        raise OutputError(str(tmp), f"could not write the comparison ({e.strerror or e}); the flights' table is "
                          "printed above") from None
    if interrupted:
        print(f"fwjsb: interrupted: the {len(flights)} flight(s) flown are in {tmp}", file=sys.stderr)
        return STOP.exit_code
    out = move_into_place(tmp, out)
    print(f"wrote {out}")
    faulted = [f"{f.scenario.name}/{law}: {f.fault.name}" for _, law, f in flights if f.fault]
    if faulted:
        print(f"fwjsb: faults: {', '.join(faulted)}", file=sys.stderr)
    return EXIT_FAULT if faulted else EXIT_OK
