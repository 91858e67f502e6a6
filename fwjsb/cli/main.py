"""The `fwjsb` command: run, check, compare, sweep, tune, validate, list, view, report, aircraft, schema.

Exit codes: 0 ok, 1 bounds missed (check), 2 bad input, 3 flight fault, 130/143 interrupted by
SIGINT/SIGTERM (what was flown is still written). Bad input is one line naming the file and the key.
"""

from __future__ import annotations

import argparse
import os
import sys

from fwjsb.cli import aircraft, check, compare, listing, report, run, sweep, tune, validate, view
from fwjsb.cli.common import live_args
from fwjsb.cli.stop import EXIT_INPUT, EXIT_OK, STOP, Interrupted, check_stop
from fwjsb.core.errors import InputError


class Parser(argparse.ArgumentParser):
    """Usage errors as one line (exit 2), like every other bad input."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"fwjsb: {self.prog.removeprefix('fwjsb').strip() or 'usage'}: {message} "
                  f"(fwjsb {self.prog.removeprefix('fwjsb').strip()} --help)\n".replace("  ", " "))


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="fwjsb", description="Fly the Flores et al. full controller on the paper's "
                                "point-mass model or a JSBSim 6-DOF airplane, from YAML scenarios.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    def plugin_arg(sp):
        sp.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                        help="import MODULE first: it registers a law of yours (docs/api.md); repeatable")

    def scenario_args(sp):
        sp.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario YAML file(s)")
        sp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key, e.g. --set path.radius_m=40 (value parsed as YAML)")
        plugin_arg(sp)

    r = sub.add_parser("run", help="fly scenarios and write their flights", description="Fly each scenario; "
                       "write DIR/flight.rrd, timeseries.parquet, metrics.json and the resolved scenario.yaml.")
    scenario_args(r)
    r.add_argument("--out", metavar="DIR", help="output directory (default runs/<name>-<timestamp>/; with "
                   "several scenarios, DIR/<name>/); never overwritten")
    viewer = r.add_mutually_exclusive_group()
    viewer.add_argument("--spawn", action="store_true", help="open the Rerun viewer afterwards")
    viewer.add_argument("--serve-web", action="store_true", help="serve the web viewer on 127.0.0.1 afterwards")
    viewer.add_argument("--no-rrd", action="store_true", help="do not write flight.rrd")
    live_args(r)
    r.set_defaults(func=run.cmd_run)

    c = sub.add_parser("check", help="fly scenarios and compare with their expect blocks (exit 1 on a miss)")
    scenario_args(c)
    c.add_argument("--out", metavar="DIR", help="keep the flights: DIR (one scenario) or DIR/<name>/ (several)")
    c.add_argument("--no-rrd", action="store_true", help="with --out: do not write flight.rrd")
    c.add_argument("--junit", metavar="FILE", help="write a JUnit XML report (a testcase per scenario, per bound and "
                   "per drift row)")
    c.add_argument("--json", metavar="FILE", help="write the results as JSON")
    c.add_argument("--save-baseline", metavar="DIR", help="store every scenario's metrics in DIR/<name>.json")
    c.add_argument("--baseline", metavar="DIR", help="compare with a stored baseline: exit 1 where a metric got worse "
                   "than its tolerance (expect.drift; defaults: docs/testing.md)")
    c.add_argument("--jobs", type=int, metavar="N", help="flights at once (default: one per core, at most one per "
                   "scenario); the output keeps the scenarios' order")
    live_args(c)
    c.set_defaults(func=check.cmd_check)

    cp = sub.add_parser("compare", help="fly several laws on the same scenarios and tabulate them",
                        description="Fly every law on every scenario (same airframe, wind, turbulence seed, start); "
                        "write DIR/comparison.parquet, comparison.md, overlay PNGs and one Rerun recording.")
    scenario_args(cp)
    compare.add_arguments(cp)
    live_args(cp)
    cp.set_defaults(func=compare.cmd_compare)

    sw = sub.add_parser("sweep", help="many flights over varied keys, on Dask (a local cluster or a scheduler)",
                        description="Fly a scenario over grids and distributions of any keys (and several laws); "
                        "write DIR/sweep.parquet (one row per flight), summary.md and figures. SCENARIO may be a "
                        "sweep file (a YAML with scenario: and vary:).")
    sw.add_argument("scenario", metavar="SCENARIO", help="a scenario file, or a sweep file")
    sw.add_argument("--vary", action="append", default=[], metavar="KEY=SPEC", help="a list 0,2,4, a range "
                    "start:stop:count, or uniform(a,b) / normal(m,s); list elements by index: "
                    "environment.wind_ned_mps.1=0:8:5")
    sw.add_argument("--laws", help="comma-separated laws (default: the scenario's)")
    sw.add_argument("--runs", type=int, default=1, help="draws of the distributions per grid point (default 1)")
    sw.add_argument("--seed", type=int, default=0, help="the sweep's seed (default 0)")
    sw.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a fixed override")
    sw.add_argument("--workers", type=int, help="local Dask workers (default: one per core)")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    sw.add_argument("--out", metavar="DIR", help="output directory (default runs/sweep-<timestamp>/)")
    sw.add_argument("--resume", action="store_true", help="fly only what DIR/sweep.parquet is missing")
    sw.add_argument("--keep", metavar="rrd,parquet", help="keep each flight's run directory in DIR/flights/")
    live_args(sw, speed=False)
    plugin_arg(sw)
    sw.set_defaults(func=sweep.cmd_sweep)

    tu = sub.add_parser("tune", help="search a law's gains on a training set of flights (Optuna on Dask)",
                        description="Search the gains a law declares tunable to minimise a cost over the training "
                        "flights of a tune file; write DIR/tuned.yaml (a gains file: controller.gains_from), "
                        "history.parquet, held_out.parquet, summary.md and figures (docs/tuning.md).")
    tu.add_argument("tune_file", metavar="TUNE_FILE", help="a tune file (YAML: law, train, held_out, budget, cost)")
    tu.add_argument("--out", metavar="DIR", help="output directory (default runs/tune-<law>-<timestamp>/)")
    tu.add_argument("--resume", action="store_true", help="continue the study in DIR (its study.log)")
    tu.add_argument("--workers", type=int, help="local Dask workers (default: one per core)")
    tu.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    plugin_arg(tu)
    tu.set_defaults(func=tune.cmd_tune)

    v = sub.add_parser("validate", help="check scenario files without flying them")
    scenario_args(v)
    v.set_defaults(func=validate.cmd_validate)

    ls = sub.add_parser("list", help="list the shipped scenarios, aircraft and laws")
    plugin_arg(ls)
    ls.set_defaults(func=listing.cmd_list)

    vw = sub.add_parser("view", help="open a flight in the Rerun viewer (web viewer when there is no display)")
    vw.add_argument("target", metavar="DIR|FILE", help="a run directory or a .rrd file")
    vw.add_argument("--serve-web", action="store_true", help="serve the web viewer even with a display")
    vw.add_argument("--bind", default="127.0.0.1", help="address for the web viewer (default 127.0.0.1)")
    vw.add_argument("--allow-remote", action="store_true", help="allow --bind beyond loopback (the flight is "
                    "then visible to the network)")
    vw.add_argument("--port", type=view.port_number, help="web viewer port (default: Rerun's)")
    vw.set_defaults(func=view.cmd_view)

    rp = sub.add_parser("report", help="PNG figures of the paper's plots for a flight")
    rp.add_argument("run", metavar="DIR", help="a run directory")
    rp.add_argument("--compare", metavar="DIR", help="a second run to overlay (e.g. reduced vs JSBSim)")
    rp.add_argument("--out", metavar="DIR", help="where to write the PNGs (default: DIR/report/)")
    rp.set_defaults(func=report.cmd_report)

    ac = sub.add_parser("aircraft", help="an airplane's trim and linear modes (JSBSim's linearisation)")
    ac.add_argument("name", help="a shipped aircraft (fwjsb list)")
    ac.add_argument("--airspeed", type=float, default=13.0, help="trim airspeed, m/s (default 13)")
    ac.add_argument("--gamma", type=float, default=0.0, help="trim flight-path angle, deg (default 0)")
    ac.add_argument("--variant", choices=["realistic", "paper_inertia"], default="realistic",
                    help="inertias: the build-up (default) or the paper's I_y")
    ac.set_defaults(func=aircraft.cmd_aircraft)

    sch = sub.add_parser("schema", help="print the JSON Schema of scenario files (for editors)")
    sch.set_defaults(func=validate.cmd_schema)
    return p


def main(argv: list[str] | None = None) -> int:
    STOP.install()  # first: a signal at any later point ends with 130/143, not a traceback
    for stream in (sys.stdout, sys.stderr):  # file names that are not UTF-8 print escaped, never raise
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    try:
        args = build_parser().parse_args(argv)
        check_stop()
        if getattr(args, "plugin", None):
            from fwjsb.control import registry

            for name in args.plugin:
                registry.import_plugin(name)
        code = args.func(args)
        sys.stdout.flush()  # a full or closed stdout fails here, inside the handlers below
        check_stop()
    except InputError as e:
        print(f"fwjsb: {e}", file=sys.stderr)
        code = STOP.exit_code if STOP() else EXIT_INPUT
    except (Interrupted, KeyboardInterrupt):
        code = STOP.exit_code
    except BrokenPipeError:
        code = EXIT_OK
    except OSError as e:  # the environment, not the input: a full disk, an unreadable directory
        where = f"{os.fsdecode(e.filename)}: " if isinstance(e.filename, str | bytes) else "writing the output: "
        print(f"fwjsb: {where}{e.strerror or e}", file=sys.stderr)
        code = STOP.exit_code if STOP() else EXIT_INPUT
    except MemoryError:
        print("fwjsb: out of memory", file=sys.stderr)
        code = EXIT_INPUT
    if STOP.abandon:  # a Rerun writer is stuck (full disk): leave without waiting for it
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code
