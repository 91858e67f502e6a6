"""`fwjsb check`: fly scenarios and judge them against their expect blocks and baselines (exit 1 on a miss)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from fwjsb.cli import progress
from fwjsb.cli.common import fly_and_keep, fmt, live_target, run_dirs, warn_about
from fwjsb.cli.stop import EXIT_INPUT, EXIT_MISSED, EXIT_OK, STOP, check_stop
from fwjsb.core.errors import InputError


def _check_one(sc, out: Path | None, rrd: bool, live=None) -> tuple[dict, str, str | None, bool]:
    """Fly one scenario of `check` (in this process or a worker): (metrics, status, run dir, a Rerun writer stuck).
    live: LiveRuns (a worker streams its flights itself)."""
    flight, out = fly_and_keep(sc, out, rrd, live)
    return flight.metrics, flight.status, (os.fsdecode(out) if out is not None else None), STOP.abandon


def _check_one_quietly(sc, out: Path | None, rrd: bool, live=None):
    """_check_one in a worker process: no bar of its own (two processes' bars would share one line)."""
    with progress.silenced():
        return _check_one(sc, out, rrd, live)


def _fly_in_order(scenarios, outs, rrd: bool, jobs: int, live=None):
    """Yield each scenario's _check_one result in the given order; with jobs > 1 flights run in worker processes,
    still reported in order. On SIGINT/SIGTERM (the parent's flag) the workers are stopped and the flights not yet
    finished are not reported: the caller reports what finished."""
    if jobs <= 1:
        for sc, out in zip(scenarios, outs, strict=True):
            yield _check_one(sc, out, rrd, live)
            if STOP():
                return
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures import TimeoutError as FutureTimeout

    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = [pool.submit(_check_one_quietly, sc, out, rrd, live) for sc, out in zip(scenarios, outs, strict=True)]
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
    from fwjsb.evaluation import regression
    from fwjsb.scenario.loader import load_scenario

    scenarios = [load_scenario(p, args.set) for p in args.scenarios]
    check_stop()
    outs = run_dirs(scenarios, args.out) if args.out is not None else [None] * len(scenarios)
    names = [sc.name for sc in scenarios]
    if (args.baseline or args.save_baseline) and len(set(names)) < len(names):
        raise InputError("--baseline", "two scenarios have the same name (their baselines would be one file)")
    baseline_dir = regression.check_baseline_dir(args.baseline, must_exist=True) if args.baseline else None
    save_dir = regression.check_baseline_dir(args.save_baseline, must_exist=False) if args.save_baseline else None
    baselines = {sc.name: regression.load_baseline(baseline_dir, sc.name) for sc in scenarios} if baseline_dir else {}
    regression.check_report_paths({"--junit": args.junit, "--json": args.json}, args.scenarios,
                                  [args.baseline, args.save_baseline])
    if save_dir is not None:
        regression.check_baseline_targets(save_dir, scenarios, args.scenarios, [o for o in outs if o is not None])
        regression.check_baseline_writable(save_dir)  # last: it makes the folder
    if args.jobs is not None and not 1 <= args.jobs <= 256:
        raise InputError("--jobs", f"must be within 1-256, got {args.jobs}")
    jobs = args.jobs or min(len(scenarios), os.cpu_count() or 1)
    target, viewer = live_target(args)
    try:
        return _check(args, scenarios, outs, jobs, baselines, baseline_dir, save_dir, target)
    finally:
        if viewer is not None:
            viewer.serve_until_stopped()


def _check(args, scenarios, outs, jobs, baselines, baseline_dir, save_dir, target) -> int:
    from fwjsb.evaluation import regression

    live = None
    if target is not None:
        from fwjsb.outputs.viewer.live import LiveRuns

        live = LiveRuns(target)
    verdicts = []
    infeasible = known_misses = 0
    print(f"{'scenario':32} {'metric':28} {'bound':>12} {'value':>12}  result")
    turns = [warn_about(sc).turn for sc in scenarios]
    with progress.Progress() as bars:  # one bar for the command (each flight's own too, when flown here)
        overall = bars.add(f"check ({jobs} job{'s' if jobs > 1 else ''})", len(scenarios), "scenarios")
        results = _fly_in_order(scenarios, outs, not args.no_rrd, jobs, live)
        # strict=False: the flights stop early on a signal, and what finished is reported
        for k, (sc, path, turn, (metrics, status, out, abandon)) in enumerate(zip(
                scenarios, args.scenarios, turns, results, strict=False)):
            overall.update(k + 1)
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
                print(f"{sc.name:32} {metric:28} {bound:>12} {fmt(value):>12}  {'pass' if passed else 'MISS'}")
            if verdict.note:
                print(f"{sc.name:32} ({verdict.note})")
            if baseline_dir and baseline is None:
                print(f"{sc.name:32} (no baseline in {baseline_dir}: drift not checked)")
            for d in verdict.drift:
                if d.worse or d.better:
                    word = "WORSE" if d.worse else "better"
                    print(f"{sc.name:32} {'drift ' + d.metric:28} {fmt(d.baseline):>12} {fmt(d.value):>12}  {word} "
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
