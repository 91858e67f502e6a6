"""The `fwjsb` command: run, check, compare, validate, list, view, report, aircraft, schema.

Exit codes: 0 ok, 1 bounds missed (check), 2 bad input, 3 flight fault, 130/143 interrupted by
SIGINT/SIGTERM (what was flown is still written). Bad input is one line naming the file and the key.
"""

from __future__ import annotations

if __name__ == "__main__":  # `python -m fwjsb.cli`: signals are caught from here on, as the console script does
    from fwjsb.entry import main as _entry_main

import argparse  # noqa: E402 - after the early signal handlers
import math
import os  # noqa: E402
import signal  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

from fwjsb.errors import InputError  # noqa: E402

EXIT_OK, EXIT_MISSED, EXIT_INPUT, EXIT_FAULT = 0, 1, 2, 3
EXIT_SIGNAL = {signal.SIGINT: 130, signal.SIGTERM: 143}


class _Stop:
    """Set by SIGINT/SIGTERM from the first line of main() on: the flight loop polls it and ends cleanly, and
    every command checks it between stages (loading, flying, writing), so an interruption at any point ends
    with 130/143 and keeps what was flown."""

    signum: int | None = None
    abandon: bool = False  # a Rerun writer thread is stuck: exit with os._exit, not through atexit

    def __call__(self) -> bool:
        return self.signum is not None

    def install(self) -> None:
        """Called first in main(); a signal caught earlier (fwjsb/entry.py) is already in signum."""

        def handler(signum, _frame):
            # Only a flag, also for a second Ctrl-C: what was flown is written first (every write is bounded).
            self.signum = self.signum or signum

        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)

    @property
    def exit_code(self) -> int:
        return EXIT_SIGNAL.get(self.signum, 130)


STOP = _Stop()


class Interrupted(Exception):
    """Raised between stages once a signal has arrived."""


def _check_stop() -> None:
    if STOP():
        raise Interrupted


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
    elif flight.status == "path_complete":
        status = f"path complete at {m['path_complete_t_s']:.2f} s (its end reached)"
    print(f"{sc.name} ({sc.plant}, {sc.controller.label}): {status}")
    note = " (the flight ended before then: no tracking metrics)" if m["sim_time_s"] <= m["after_s"] else ""
    print(f"  metrics after {m['after_s']:g} s{note}: " + ", ".join(f"{k} {_fmt(m.get(k))}" for k in SUMMARY))
    if out is not None:
        print(f"  wrote {out}")


def _fly(sc):
    from fwjsb.sim import run

    show = _progress(sc.name) if sc.guidance_steps > 2_000 else None
    flight = run(sc, on_progress=show, should_stop=STOP)
    if show:
        sys.stderr.write("\r" + " " * 60 + "\r")
    return flight


def _run_dirs(scenarios, out_arg) -> list[Path]:
    """Where each flight goes, all checked before anything flies."""
    from fwjsb.output import default_run_dir, normalise_out, refuse_existing

    outs: list[Path] = []
    for sc in scenarios:
        if out_arg is None:
            outs.append(default_run_dir(Path("runs"), sc.name, set(outs)))
        elif len(scenarios) == 1:
            outs.append(normalise_out(out_arg))
        else:
            outs.append(normalise_out(out_arg) / sc.name)
    if len(set(outs)) < len(outs):
        raise InputError("--out", "two scenarios with the same name would write the same directory")
    for out in outs:
        refuse_existing(out)
    return outs


def _fly_and_keep(sc, out: Path | None, rrd: bool):
    """Fly one scenario; with `out`, claim DIR.incomplete first and write the flight there whatever happens."""
    from fwjsb.output import finish_run, start_run

    tmp = start_run(out, sc) if out is not None else None
    flight = _fly(sc)
    if tmp is not None:
        try:
            out = finish_run(flight, tmp, out, rrd=rrd)
        finally:
            rerun_sink = sys.modules.get("fwjsb.rerun_sink")  # imported only if an .rrd was written (0.4 s of rerun)
            if rerun_sink is not None and rerun_sink.abandoned_streams:  # a stuck writer would hang the exit
                _print_summary(flight, None)
                STOP.abandon = True
    return flight, out


def cmd_run(args) -> int:
    from fwjsb.scenario import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]  # all validated before any flies
    _check_stop()
    outs = _run_dirs(scenarios, args.out)
    code = EXIT_OK
    for sc, out in zip(scenarios, outs, strict=True):
        _warn_about(sc)
        flight, out = _fly_and_keep(sc, out, rrd=not args.no_rrd)
        _print_summary(flight, out)
        if flight.status == "interrupted" or STOP():
            return STOP.exit_code
        if flight.fault:
            code = EXIT_FAULT
        if not args.no_rrd and (args.spawn or args.serve_web):
            viewer = _open_viewer(out / "flight.rrd", web=args.serve_web)
            code = code or viewer
    return code


def _warn_about(sc, where: str = ""):
    """Print the warnings that do not stop a flight (valid, but maybe not what was meant); return them
    (feasibility.Warnings)."""
    from fwjsb.airframe import load_airframe
    from fwjsb.feasibility import warnings
    from fwjsb.sim import design_airspeed_mps

    found = warnings(sc, design_airspeed_mps(sc, load_airframe(sc.aircraft)))
    for line in found.lines():
        print(f"fwjsb: warning: {where or sc.name}: {line}", file=sys.stderr)
    return found


def _check_one(sc, out: Path | None, rrd: bool) -> tuple[dict, str, str | None, bool]:
    """Fly one scenario of `check` (in this process or a worker): (metrics, status, run dir, a Rerun writer stuck)."""
    flight, out = _fly_and_keep(sc, out, rrd)
    return flight.metrics, flight.status, (os.fsdecode(out) if out is not None else None), STOP.abandon


def _fly_in_order(scenarios, outs, rrd: bool, jobs: int):
    """Yield each scenario's _check_one result in the given order; with jobs > 1 flights run in worker processes,
    still reported in order. On SIGINT/SIGTERM (the parent's flag) the workers are stopped and the flights not yet
    finished are not reported: the caller reports what finished."""
    if jobs <= 1:
        for sc, out in zip(scenarios, outs, strict=True):
            yield _check_one(sc, out, rrd)
            if STOP():
                return
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures import TimeoutError as FutureTimeout

    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = [pool.submit(_check_one, sc, out, rrd) for sc, out in zip(scenarios, outs, strict=True)]
        for future in futures:
            while True:
                if STOP():
                    return
                try:
                    result = future.result(timeout=0.2)  # polled: a signal to this process alone still stops it
                    break
                except FutureTimeout:
                    continue
            yield result
    finally:
        if STOP():  # a signal to the parent only (kill, a CI timeout): the workers must stop too
            for proc in list(getattr(pool, "_processes", {}).values()):
                proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)


def cmd_check(args) -> int:
    from fwjsb import regression
    from fwjsb.scenario import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]
    _check_stop()
    outs = _run_dirs(scenarios, args.out) if args.out is not None else [None] * len(scenarios)
    names = [sc.name for sc in scenarios]
    if (args.baseline or args.save_baseline) and len(set(names)) < len(names):
        raise InputError("--baseline", "two scenarios have the same name (their baselines would be one file)")
    baseline_dir = regression.check_baseline_dir(args.baseline, must_exist=True) if args.baseline else None
    save_dir = regression.check_baseline_dir(args.save_baseline, must_exist=False) if args.save_baseline else None
    baselines = {sc.name: regression.load_baseline(baseline_dir, sc.name) for sc in scenarios} if baseline_dir else {}
    regression.check_report_paths({"--junit": args.junit, "--json": args.json}, args.scenarios,
                                  [args.baseline, args.save_baseline])
    if save_dir is not None:
        regression.check_baseline_writable(save_dir)
    if args.jobs is not None and not 1 <= args.jobs <= 256:
        raise InputError("--jobs", f"must be within 1-256, got {args.jobs}")
    jobs = args.jobs or min(len(scenarios), os.cpu_count() or 1)
    verdicts = []
    infeasible = known_misses = 0
    print(f"{'scenario':32} {'metric':28} {'bound':>12} {'value':>12}  result")
    turns = [_warn_about(sc).turn for sc in scenarios]
    # strict=False: the flights stop early on a signal, and what finished is reported
    for sc, path, turn, (metrics, status, out, abandon) in zip(
            scenarios, args.scenarios, turns, _fly_in_order(scenarios, outs, not args.no_rrd, jobs), strict=False):
        STOP.abandon = STOP.abandon or abandon
        if status == "interrupted":
            break
        if turn:
            infeasible += 1
            print(f"{sc.name:32} INFEASIBLE: {turn}")
        baseline = baselines.get(sc.name)
        verdict = regression.evaluate(sc, metrics, os.fsdecode(path), baseline if baseline_dir else None, out)
        verdicts.append(verdict)
        for metric, bound, value, passed in verdict.bounds:
            print(f"{sc.name:32} {metric:28} {bound:>12} {_fmt(value):>12}  {'pass' if passed else 'MISS'}")
        if baseline_dir and baseline is None:
            print(f"{sc.name:32} (no baseline in {baseline_dir}: drift not checked)")
        for d in verdict.drift:
            if d.worse or d.better:
                word = "WORSE" if d.worse else "better"
                print(f"{sc.name:32} {'drift ' + d.metric:28} {_fmt(d.baseline):>12} {_fmt(d.value):>12}  {word} "
                      f"(baseline -> now, allowed {d.allowed})")
        if not sc.expect.has_bounds:
            print(f"{sc.name:32} (no bounds: checked only that the flight ends without a fault)")
        if sc.expect.known_miss and not verdict.bounds_passed:
            known_misses += 1
            print(f"{sc.name:32} known miss (expect.known_miss): {sc.expect.known_miss}")
        elif sc.expect.known_miss:
            print(f"{sc.name:32} meets its bounds although marked known_miss: remove the mark?")
        if out is not None:
            print(f"{sc.name:32} wrote {out}")
        if save_dir is not None:
            print(f"{sc.name:32} baseline saved: {regression.save_baseline(save_dir, sc, metrics)}")
    failed_write = None
    for option, path, text in (("--junit", args.junit, regression.junit_xml), ("--json", args.json,
                                                                               regression.json_report)):
        if path:
            try:  # every report that can be written is, whatever happened to the other
                regression.write_report(path, text(verdicts), option)
            except InputError as e:
                failed_write = failed_write or e
                print(f"fwjsb: {e}", file=sys.stderr)
    if STOP():
        print(f"fwjsb: interrupted after {len(verdicts)} of {len(scenarios)} scenario(s) (reported above)",
              file=sys.stderr)
        return STOP.exit_code
    missed = sum(not ok for v, sc in zip(verdicts, scenarios, strict=False) if not sc.expect.known_miss
                 for *_, ok in v.bounds)
    worse = sum(d.worse for v in verdicts for d in v.drift)
    better = sum(d.better for v in verdicts for d in v.drift)
    summary = f"{missed} bound(s) missed" if missed else "all bounds met"
    if known_misses:
        summary += f" ({known_misses} scenario(s) miss theirs as expect.known_miss says)"
    if baseline_dir:
        summary += f"; against the baseline: {worse} metric(s) worse, {better} better"
    if infeasible:
        summary += f"; {infeasible} scenario(s) ask for a turn tighter than the airplane can hold (INFEASIBLE above)"
    print(summary)
    if failed_write is not None:
        return EXIT_INPUT
    return EXIT_MISSED if missed or worse else EXIT_OK


def cmd_compare(args) -> int:
    from fwjsb import compare
    from fwjsb.output import OutputError, claim_run_dir, default_run_dir, move_into_place, normalise_out

    laws = compare.parse_laws(args.laws)
    plan = compare.plan_flights(args.scenarios, laws, args.set)  # every flight validated before DIR is claimed
    out = normalise_out(args.out) if args.out is not None else default_run_dir(Path("runs"), "compare")
    tmp = claim_run_dir(out)  # DIR.incomplete first: a run killed mid-way leaves it, plainly marked
    flights = compare.fly_all(args.scenarios, laws, args.set, fly=_fly, should_stop=STOP, plan=plan)
    interrupted = STOP() or any(f.status == "interrupted" for _, _, f in flights)
    print(compare.markdown(compare.table(flights)))
    try:
        compare.write(tmp, flights, rrd=not args.no_rrd)
    except OSError as e:
        rerun_sink = sys.modules.get("fwjsb.rerun_sink")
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


def cmd_sweep(args) -> int:
    from fwjsb import sweep, sweep_report
    from fwjsb.output import default_run_dir, normalise_out

    plan = sweep.plan_from_args(args.scenario, args.vary, args.laws, args.runs, args.seed, args.set)
    keep = tuple(k.strip() for k in args.keep.split(",") if k.strip()) if args.keep else ()
    bad = [k for k in keep if k not in sweep.KEEP_CHOICES]
    if bad:
        raise InputError("--keep", f"{bad[0]!r:.20} is not one of {', '.join(sweep.KEEP_CHOICES)}")
    cores = os.cpu_count() or 1
    if args.workers is not None and not 1 <= args.workers <= 8 * cores:
        raise InputError("--workers", f"must be within 1-{8 * cores} (8 per core here), got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise InputError("--workers", "give --workers (a local cluster) or --scheduler (an existing one), not both")
    if args.scheduler:
        sweep.check_scheduler_address(args.scheduler)
    out = normalise_out(args.out) if args.out else default_run_dir(Path("runs"), "sweep")
    if out.exists() and not args.resume:
        raise InputError("--out", f"{out} exists; fwjsb never overwrites a sweep (--resume completes it)")
    if args.resume and not (out / "sweep.yaml").is_file():
        raise InputError("--resume", f"{out} holds no sweep to resume (no sweep.yaml)")
    specs = sweep.flights(plan)  # every flight validated before the cluster starts
    if args.resume:
        sweep.check_resume(plan, out)
    if keep and (out / "flights").exists() and not (out / "flights").is_dir():
        raise InputError("--keep", f"{out / 'flights'} exists and is not a directory")
    client = sweep.start_client(args.workers, args.scheduler, len(specs), should_stop=STOP)  # before DIR is made
    print(f"sweep: {plan.size} flights ({', '.join(plan.laws)}) into {out}", file=sys.stderr)
    progress = sweep.progress_printer() if sys.stderr.isatty() else None
    try:
        df = sweep.run_sweep(plan, out, keep=keep, resume=args.resume, should_stop=STOP, progress=progress,
                             client=client, specs=specs)
    finally:
        sweep.close_client(client)
    text = sweep_report.summary(df, plan)
    (out / "summary.md").write_text(text)
    figures = sweep_report.figures(df, plan, out)
    print(text)
    print(f"wrote {out / 'sweep.parquet'}, summary.md and {len(figures)} figure(s)")
    lost = int(df["lost"].sum()) if "lost" in df else 0
    if STOP() or len(df) < plan.size or lost or df.attrs.get("scheduler_lost"):
        why = "the scheduler was lost; " if df.attrs.get("scheduler_lost") else ""
        print(f"fwjsb: {why}{len(df) - lost} of {plan.size} flights done, {lost} lost; `--resume` completes it",
              file=sys.stderr)
        return STOP.exit_code if STOP() else EXIT_FAULT
    return EXIT_OK


def cmd_validate(args) -> int:
    from fwjsb.scenario import load_scenario

    bad = 0
    for p in args.scenarios:
        try:
            sc = load_scenario(p, args.set)
            print(f"ok: {p} ({sc.name}, {sc.plant}, {sc.duration_s:g} s at {sc.rate_hz:g} Hz)")
            _warn_about(sc, str(p))
        except InputError as e:
            print(f"fwjsb: {e}", file=sys.stderr)
            bad += 1
    return EXIT_INPUT if bad else EXIT_OK


def cmd_list(args) -> int:
    from fwjsb.resources import aircraft_names, scenario_files
    from fwjsb.scenario import load_scenario

    rows = []
    for p in scenario_files():
        sc = load_scenario(p)
        rows.append((p.name, sc.plant, sc.controller.label, sc.description.splitlines()[0] if sc.description else ""))
    print("scenarios:")
    header = ("file", "plant", "law", "description")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(3)]
    for row in [header, *rows]:
        print("  " + "  ".join(f"{cell:{w}}" for cell, w in zip(row[:3], widths, strict=True)) + "  " + row[3])
    print("aircraft:")
    for name in aircraft_names():
        print(f"  {name}")
    return EXIT_OK


def cmd_aircraft(args) -> int:
    from fwjsb.aircraft_report import condition, text
    from fwjsb.resources import aircraft_names

    if args.name not in aircraft_names():
        raise InputError("aircraft", f"unknown aircraft {args.name!r:.40} (shipped: {', '.join(aircraft_names())})")
    if not 5.0 <= args.airspeed <= 40.0:
        raise InputError("--airspeed", f"must be within 5-40 m/s, got {args.airspeed:g}")
    if not -20.0 <= args.gamma <= 20.0:
        raise InputError("--gamma", f"must be within +-20 deg, got {args.gamma:g}")
    from fwjsb.errors import TrimError

    try:
        print(text(condition(args.name, args.variant, args.airspeed, args.gamma), args.name, args.variant))
    except TrimError as e:
        raise InputError("--airspeed/--gamma", e.what) from None
    return EXIT_OK


def cmd_schema(args) -> int:
    import json

    from fwjsb.scenario import json_schema

    print(json.dumps(json_schema(), indent=2, sort_keys=True))
    return EXIT_OK


def _rrd_of(target: Path) -> Path:
    if not target.exists():
        raise InputError(os.fsdecode(target), "no such file or directory")
    rrd = target / "flight.rrd" if target.is_dir() else target
    if not rrd.is_file():
        raise InputError(os.fsdecode(target), "no flight.rrd there (was the run made with --no-rrd?)")
    with open(rrd, "rb") as f:
        if f.read(4) != b"RRF2":
            raise InputError(os.fsdecode(rrd), "not a Rerun recording (.rrd)")
    return rrd


LOOPBACK = ("127.0.0.1", "localhost", "::1")


def _open_viewer(rrd: Path, web: bool = False, bind: str = "127.0.0.1", port: int | None = None) -> int:
    """Start Rerun's viewer on `rrd`. The file is passed as an absolute path, so no file name can be read as
    a viewer option. Returns 0, or EXIT_INPUT when the viewer could not start (port in use, bad address)."""
    import subprocess
    import tempfile
    import time

    target = os.path.abspath(rrd)
    if web or not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        command = [sys.executable, "-m", "rerun", "--serve-web", "--bind", bind]
        if port is not None:
            command += ["--web-viewer-port", str(port)]
        print(f"no display: serving the web viewer for {target} on {bind} (Ctrl-C to stop)")
        # the viewer's log goes to a file, not a pipe: a pipe nobody reads fills up and blocks the viewer
        with tempfile.TemporaryFile("w+", errors="backslashreplace") as log:
            code = _wait_forwarding_signals(subprocess.Popen([*command, target], stderr=log,
                                                             start_new_session=True))
            if code != 0 and not STOP():
                print(f"fwjsb: the Rerun web viewer exited with code {code}: {_last_line(log)}", file=sys.stderr)
                return EXIT_INPUT
        return EXIT_OK
    viewer = subprocess.Popen([sys.executable, "-m", "rerun", target])
    time.sleep(1.0)
    if viewer.poll() not in (None, 0):
        print(f"fwjsb: the Rerun viewer failed to start (exit code {viewer.returncode})", file=sys.stderr)
        return EXIT_INPUT
    return EXIT_OK


def _wait_forwarding_signals(viewer) -> int:
    """Wait for the viewer; on SIGINT/SIGTERM (our flag) stop it too, and give its exit code."""
    import subprocess

    while True:
        try:
            code = viewer.wait(timeout=0.2)
            break
        except subprocess.TimeoutExpired:
            if STOP():  # `python -m rerun` runs the viewer binary as its child: stop the whole process group
                _signal_group(viewer, signal.SIGTERM)
                try:
                    code = viewer.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    _signal_group(viewer, signal.SIGKILL)
                    code = viewer.wait()
                break
    return code


def _last_line(log) -> str:
    log.seek(0)
    lines = [ln.strip() for ln in log.read().splitlines() if ln.strip()]
    return lines[-1][:200] if lines else "no message"


def _signal_group(proc, signum) -> None:
    try:
        os.killpg(proc.pid, signum)
    except (ProcessLookupError, PermissionError):
        pass


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r}") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"must be within 1-65535, got {port}")
    return port


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line (exit 2), like every other bad input."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"fwjsb: {self.prog.removeprefix('fwjsb').strip() or 'usage'}: {message} "
                  f"(fwjsb {self.prog.removeprefix('fwjsb').strip()} --help)\n".replace("  ", " "))


def cmd_view(args) -> int:
    if args.bind not in LOOPBACK and not args.allow_remote:
        raise InputError("--bind", f"{args.bind} would serve the flight beyond this machine; add --allow-remote "
                         "if that is what you want")
    return _open_viewer(_rrd_of(Path(args.target)), web=args.serve_web, bind=args.bind, port=args.port)


def cmd_report(args) -> int:
    from fwjsb.report import write_report

    if args.out is not None and not args.out.strip():
        raise InputError("--out", "is empty")
    for f in write_report(Path(args.run), Path(args.compare) if args.compare else None,
                          Path(args.out) if args.out else None):
        print(f"wrote {f}")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="fwjsb", description="Fly the Flores et al. full controller on the paper's "
                                "point-mass model or a JSBSim 6-DOF airplane, from YAML scenarios.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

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
    c.set_defaults(func=cmd_check)

    cp = sub.add_parser("compare", help="fly several laws on the same scenarios and tabulate them",
                        description="Fly every law on every scenario (same airframe, wind, turbulence seed, start); "
                        "write DIR/comparison.parquet, comparison.md, overlay PNGs and one Rerun recording.")
    scenario_args(cp)
    cp.add_argument("--laws", default="flores,l1_tecs,npfg_tecs", help="comma-separated laws (default "
                    "flores,l1_tecs,npfg_tecs; docs/laws.md)")
    cp.add_argument("--out", metavar="DIR", help="output directory (default runs/compare-<timestamp>/); never "
                    "overwritten")
    cp.add_argument("--no-rrd", action="store_true", help="do not write comparison.rrd")
    cp.set_defaults(func=cmd_compare)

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
    sw.set_defaults(func=cmd_sweep)

    v = sub.add_parser("validate", help="check scenario files without flying them")
    scenario_args(v)
    v.set_defaults(func=cmd_validate)

    ls = sub.add_parser("list", help="list the shipped scenarios and aircraft")
    ls.set_defaults(func=cmd_list)

    vw = sub.add_parser("view", help="open a flight in the Rerun viewer (web viewer when there is no display)")
    vw.add_argument("target", metavar="DIR|FILE", help="a run directory or a .rrd file")
    vw.add_argument("--serve-web", action="store_true", help="serve the web viewer even with a display")
    vw.add_argument("--bind", default="127.0.0.1", help="address for the web viewer (default 127.0.0.1)")
    vw.add_argument("--allow-remote", action="store_true", help="allow --bind beyond loopback (the flight is "
                    "then visible to the network)")
    vw.add_argument("--port", type=_port, help="web viewer port (default: Rerun's)")
    vw.set_defaults(func=cmd_view)

    rp = sub.add_parser("report", help="PNG figures of the paper's plots for a flight")
    rp.add_argument("run", metavar="DIR", help="a run directory")
    rp.add_argument("--compare", metavar="DIR", help="a second run to overlay (e.g. reduced vs JSBSim)")
    rp.add_argument("--out", metavar="DIR", help="where to write the PNGs (default: DIR/report/)")
    rp.set_defaults(func=cmd_report)

    ac = sub.add_parser("aircraft", help="an airplane's trim and linear modes (JSBSim's linearisation)")
    ac.add_argument("name", help="a shipped aircraft (fwjsb list)")
    ac.add_argument("--airspeed", type=float, default=13.0, help="trim airspeed, m/s (default 13)")
    ac.add_argument("--gamma", type=float, default=0.0, help="trim flight-path angle, deg (default 0)")
    ac.add_argument("--variant", choices=["realistic", "paper_inertia"], default="realistic",
                    help="inertias: the build-up (default) or the paper's I_y")
    ac.set_defaults(func=cmd_aircraft)

    sch = sub.add_parser("schema", help="print the JSON Schema of scenario files (for editors)")
    sch.set_defaults(func=cmd_schema)
    return p


def main(argv: list[str] | None = None) -> int:
    STOP.install()  # first: a signal at any later point ends with 130/143, not a traceback
    for stream in (sys.stdout, sys.stderr):  # file names that are not UTF-8 print escaped, never raise
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    try:
        args = build_parser().parse_args(argv)
        _check_stop()
        code = args.func(args)
        sys.stdout.flush()  # a full or closed stdout fails here, inside the handlers below
        _check_stop()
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


if __name__ == "__main__":
    sys.exit(_entry_main())  # fwjsb.entry hands a signal caught during the imports to fwjsb.cli.main
