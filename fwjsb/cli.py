"""The `fwjsb` command: run, check, validate, list, view, report.

Exit codes: 0 ok, 1 bounds missed (check), 2 bad input, 3 flight fault, 130/143 interrupted by
SIGINT/SIGTERM (what was flown is still written). Bad input is one line naming the file and the key.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path

from fwjsb.errors import InputError

EXIT_OK, EXIT_MISSED, EXIT_INPUT, EXIT_FAULT = 0, 1, 2, 3
EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}


class _Stop:
    """Set by SIGINT/SIGTERM; the flight loop polls it and ends cleanly."""

    signum: int | None = None

    def __call__(self) -> bool:
        return self.signum is not None

    def install(self) -> None:
        def handler(signum, _frame):
            self.signum = signum

        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)


def _progress(label: str):
    if not sys.stderr.isatty():
        return None

    def show(fraction: float) -> None:
        n = int(30 * fraction)
        sys.stderr.write(f"\r{label} [{'#' * n}{'.' * (30 - n)}] {100 * fraction:3.0f}%")
        sys.stderr.flush()

    return show


def _fmt(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else f"{value:.4g}"
    return str(value)


SUMMARY = ("cross_track_rms_m", "cross_track_max_m", "along_track_rms_m", "airspeed_rms_mps", "settling_time_s",
           "bank_saturation_fraction", "altitude_change_m", "sim_time_s", "wall_time_s")


def _print_summary(flight, out: Path | None) -> None:
    m = flight.metrics
    sc = flight.scenario
    status = flight.status
    if flight.fault:
        status = f"fault {flight.fault.name} at {flight.fault.t_s:.2f} s: {flight.fault.detail}"
    print(f"{sc.name} ({sc.plant}, {sc.controller.mode} mode): {status}")
    note = " (the flight ended before then: no tracking metrics)" if m["sim_time_s"] <= m["after_s"] else ""
    print(f"  metrics after {m['after_s']:g} s{note}: " + ", ".join(f"{k} {_fmt(m.get(k))}" for k in SUMMARY))
    if out is not None:
        print(f"  wrote {out}")


def _fly(sc, stop: _Stop):
    from fwjsb.sim import run

    show = _progress(sc.name) if sc.duration_s * sc.rate_hz > 50_000 else None
    flight = run(sc, on_progress=show, should_stop=stop)
    if show:
        sys.stderr.write("\r" + " " * 60 + "\r")
    return flight


def cmd_run(args) -> int:
    from fwjsb.output import default_run_dir, finish_run, refuse_existing, start_run
    from fwjsb.scenario import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]  # all validated before any flies
    outs: list[Path] = []
    for sc in scenarios:
        if args.out is None:
            outs.append(default_run_dir(Path("runs"), sc.name, set(outs)))
        elif len(scenarios) == 1:
            outs.append(Path(args.out))
        else:
            outs.append(Path(args.out) / sc.name)
    if len(set(outs)) < len(outs):
        raise InputError("--out", "two scenarios with the same name would write the same directory")
    for out in outs:  # before anything flies
        refuse_existing(out)
    stop = _Stop()
    stop.install()
    code = EXIT_OK
    for sc, out in zip(scenarios, outs, strict=True):
        tmp = start_run(out, sc)
        flight = _fly(sc, stop)
        finish_run(flight, tmp, out, rrd=not args.no_rrd)
        _print_summary(flight, out)
        if flight.status == "interrupted":
            return EXIT_SIGNAL.get(stop.signum, 130)
        if flight.fault:
            code = EXIT_FAULT
        if not args.no_rrd and (args.spawn or args.serve_web):
            _open_viewer(out / "flight.rrd", web=args.serve_web)
    return code


def cmd_check(args) -> int:
    from fwjsb.metrics import check_expectations
    from fwjsb.scenario import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]
    stop = _Stop()
    stop.install()
    missed = 0
    print(f"{'scenario':32} {'metric':28} {'bound':>12} {'value':>12}  result")
    for sc in scenarios:
        flight = _fly(sc, stop)
        if flight.status == "interrupted":
            return EXIT_SIGNAL.get(stop.signum, 130)
        for metric, bound, value, passed in check_expectations(flight.metrics, flight.metrics["fault"], sc.expect):
            missed += not passed
            print(f"{sc.name:32} {metric:28} {bound:>12} {_fmt(value):>12}  {'pass' if passed else 'MISS'}")
    print(f"{missed} bound(s) missed" if missed else "all bounds met")
    return EXIT_MISSED if missed else EXIT_OK


def cmd_validate(args) -> int:
    from fwjsb.scenario import load_scenario

    bad = 0
    for p in args.scenarios:
        try:
            sc = load_scenario(p, args.set)
            print(f"ok: {p} ({sc.name}, {sc.plant}, {sc.duration_s:g} s at {sc.rate_hz:g} Hz)")
        except InputError as e:
            print(f"fwjsb: {e}", file=sys.stderr)
            bad += 1
    return EXIT_INPUT if bad else EXIT_OK


def cmd_list(args) -> int:
    from fwjsb.resources import aircraft_names, scenario_files
    from fwjsb.scenario import load_scenario

    print("scenarios:")
    for p in scenario_files():
        sc = load_scenario(p)
        first_line = sc.description.splitlines()[0] if sc.description else ""
        print(f"  {p.name:34} {sc.plant:7} {sc.controller.mode:9} {first_line}")
    print("aircraft:")
    for name in aircraft_names():
        print(f"  {name}")
    return EXIT_OK


def _rrd_of(target: Path) -> Path:
    if not target.exists():
        raise InputError(str(target), "no such file or directory")
    rrd = target / "flight.rrd" if target.is_dir() else target
    if not rrd.is_file():
        raise InputError(str(target), "no flight.rrd there (was the run made with --no-rrd?)")
    return rrd


def _open_viewer(rrd: Path, web: bool = False, bind: str = "127.0.0.1") -> None:
    import subprocess

    if web or not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        print(f"no display: serving the web viewer for {rrd} on {bind} (Ctrl-C to stop)")
        subprocess.run([sys.executable, "-m", "rerun", "--serve-web", "--bind", bind, str(rrd)], check=False)
    else:
        subprocess.Popen([sys.executable, "-m", "rerun", str(rrd)])


def cmd_view(args) -> int:
    _open_viewer(_rrd_of(Path(args.target)), web=args.serve_web, bind=args.bind)
    return EXIT_OK


def cmd_report(args) -> int:
    from fwjsb.report import write_report

    for f in write_report(Path(args.run), Path(args.compare) if args.compare else None,
                          Path(args.out) if args.out else None):
        print(f"wrote {f}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="fwjsb", description="Fly the Flores et al. full controller on the paper's "
                                "point-mass model or a JSBSim 6-DOF airplane, from YAML scenarios.")
    sub = p.add_subparsers(dest="command", required=True)

    def scenario_args(sp):
        sp.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="scenario YAML file(s)")
        sp.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key, e.g. --set path.radius_m=40 (value parsed as YAML)")

    r = sub.add_parser("run", help="fly scenarios and write their flights", description="Fly each scenario; "
                       "write DIR/flight.rrd, timeseries.parquet, metrics.json and the resolved scenario.yaml.")
    scenario_args(r)
    r.add_argument("--out", metavar="DIR", help="output directory (default runs/<name>-<timestamp>/; with "
                   "several scenarios, DIR/<name>/); never overwritten")
    viewer = r.add_mutually_exclusive_group()
    viewer.add_argument("--spawn", action="store_true", help="open the Rerun viewer afterwards")
    viewer.add_argument("--serve-web", action="store_true", help="serve the web viewer on 127.0.0.1 afterwards")
    viewer.add_argument("--no-rrd", action="store_true", help="do not write flight.rrd")
    r.set_defaults(func=cmd_run)

    c = sub.add_parser("check", help="fly scenarios and compare with their expect blocks (exit 1 on a miss)")
    scenario_args(c)
    c.set_defaults(func=cmd_check)

    v = sub.add_parser("validate", help="check scenario files without flying them")
    scenario_args(v)
    v.set_defaults(func=cmd_validate)

    ls = sub.add_parser("list", help="list the shipped scenarios and aircraft")
    ls.set_defaults(func=cmd_list)

    vw = sub.add_parser("view", help="open a flight in the Rerun viewer (web viewer when there is no display)")
    vw.add_argument("target", metavar="DIR|FILE", help="a run directory or a .rrd file")
    vw.add_argument("--serve-web", action="store_true", help="serve the web viewer even with a display")
    vw.add_argument("--bind", default="127.0.0.1", help="address for the web viewer (default 127.0.0.1)")
    vw.set_defaults(func=cmd_view)

    rp = sub.add_parser("report", help="PNG figures of the paper's plots for a flight")
    rp.add_argument("run", metavar="DIR", help="a run directory")
    rp.add_argument("--compare", metavar="DIR", help="a second run to overlay (e.g. reduced vs JSBSim)")
    rp.add_argument("--out", metavar="DIR", help="where to write the PNGs (default: DIR/report/)")
    rp.set_defaults(func=cmd_report)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        print(f"fwjsb: {e}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
