"""`fwjsb sweep`: many flights over varied keys on Dask."""

from __future__ import annotations

import sys
from pathlib import Path

from fwjsb.cli.common import check_cluster_args
from fwjsb.cli.progress import Progress
from fwjsb.cli.stop import EXIT_FAULT, EXIT_OK, STOP
from fwjsb.core.errors import InputError


def flights_progress(bars: Progress):
    """The sweep's progress(done, total, failed, elapsed) as one task of `bars`: a bar on a terminal, a line every
    few seconds elsewhere, with the flights that faulted."""
    task = []

    def show(done: int, total: int, failed: int, elapsed: float) -> None:
        if not task:
            task.append(bars.add("sweep", total, "flights"))
        task[0].update(done, note=f"{failed:,} with a fault")

    return show


def cmd_sweep(args) -> int:
    from fwjsb.outputs.rundir import default_run_dir, normalise_out
    from fwjsb.studies import sweep, sweep_cluster, sweep_plan

    plan = sweep_plan.plan_from_args(args.scenario, args.vary, args.laws, args.runs, args.seed, args.set)
    keep = tuple(k.strip() for k in args.keep.split(",") if k.strip()) if args.keep else ()
    bad = [k for k in keep if k not in sweep_plan.KEEP_CHOICES]
    if bad:
        raise InputError("--keep", f"{bad[0]!r:.20} is not one of {', '.join(sweep_plan.KEEP_CHOICES)}")
    check_cluster_args(args)
    if args.scheduler:
        sweep_cluster.check_scheduler_address(args.scheduler)
    out = normalise_out(args.out) if args.out else default_run_dir(Path("runs"), "sweep")
    if out.exists() and not args.resume:
        raise InputError("--out", f"{out} exists; fwjsb never overwrites a sweep (--resume completes it)")
    if args.resume and not (out / "sweep.yaml").is_file():
        raise InputError("--resume", f"{out} holds no sweep to resume (no sweep.yaml)")
    specs = sweep.flights(plan)
    if len(specs) > 10_000:
        print(f"sweep: checking {len(specs):,} flights before any flies", file=sys.stderr)
    if not specs.validate(should_stop=STOP):  # every flight valid before the cluster starts
        return _interrupted_before_flying()
    if args.resume:
        sweep.check_resume(plan, out)
    if keep and (out / "flights").exists() and not (out / "flights").is_dir():
        raise InputError("--keep", f"{out / 'flights'} exists and is not a directory")
    sweep_cluster.quiet_dask_logs()
    from fwjsb.cli.common import live_target

    target, viewer = live_target(args)
    try:
        return _sweep(args, plan, specs, keep, out, target)
    finally:
        if viewer is not None:
            viewer.serve_until_stopped()


def _sweep(args, plan, specs, keep, out, target) -> int:
    from fwjsb.studies import sweep, sweep_cluster, sweep_report

    live = None
    if target is not None:
        from fwjsb.outputs.viewer.live import LiveSweep

        live = LiveSweep(target, f"**sweep** of {args.scenario} ({plan.size:,} flights: {', '.join(plan.laws)})")
    # before DIR is made
    client = sweep_cluster.start_client(args.workers, args.scheduler, len(specs), should_stop=STOP)
    try:
        if STOP():
            return _interrupted_before_flying()
        print(f"sweep: {plan.size:,} flights ({', '.join(plan.laws)}) into {out}", file=sys.stderr)
        with Progress() as bars:
            df = sweep.run_sweep(plan, out, keep=keep, resume=args.resume, should_stop=STOP,
                                 progress=flights_progress(bars), client=client, specs=specs,
                                 columns=sweep_report.columns_needed(plan),
                                 notice=lambda text: print(f"fwjsb: {text}", file=sys.stderr), live=live)
    finally:
        sweep_cluster.close_client(client)
        if live is not None:
            live.close()
    if not len(df):
        print(f"fwjsb: no flight finished; {out} holds the plan (sweep.yaml): the same command with --resume flies it",
              file=sys.stderr)
        return STOP.exit_code if STOP() else EXIT_FAULT
    text = sweep_report.summary(df, plan)
    (out / "summary.md").write_text(text)
    figures = sweep_report.figures(df, plan, out)
    print(text)
    from fwjsb.outputs.viewer.files import write_sweep_rrd

    try:  # fwjsb view DIR opens it
        write_sweep_rrd(out / "sweep.rrd", df, f"**sweep** of {args.scenario} ({len(df):,} flights: "
                        f"{', '.join(plan.laws)})")
        rrd = ", sweep.rrd"
    except OSError as e:
        print(f"fwjsb: sweep.rrd not written ({e.strerror or e}); the rows are in sweep.parquet", file=sys.stderr)
        rrd = ""
    print(f"wrote {out / 'sweep.parquet'}, summary.md{rrd} and {len(figures)} figure(s)")
    lost = int(df["lost"].sum()) if "lost" in df else 0
    if len(df) < plan.size or lost or df.attrs.get("scheduler_lost"):
        why = "the scheduler was lost; " if df.attrs.get("scheduler_lost") else "interrupted; " if STOP() else ""
        print(f"fwjsb: {why}{len(df) - lost:,} of {plan.size:,} flights done, {lost:,} lost; `--resume` completes it",
              file=sys.stderr)
        return STOP.exit_code if STOP() else EXIT_FAULT
    if STOP():
        print("fwjsb: interrupted after every flight had finished (the sweep is complete)", file=sys.stderr)
        return STOP.exit_code
    broken = df[df["fault"] == "internal_error"]
    if len(broken):  # not a flight's result but a failure of fwjsb or the law's code: the sweep did not do its job
        first = str(broken["missed"].iloc[0]) if "missed" in broken and broken["missed"].iloc[0] else ""
        print(f"fwjsb: {len(broken):,} of {len(df):,} flights ended in internal_error (the law's or fwjsb's code "
              f"failed, not the flight){': first: ' + first if first else ''}", file=sys.stderr)
        return EXIT_FAULT
    return EXIT_OK


def _interrupted_before_flying() -> int:
    print("fwjsb: interrupted before any flight flew; nothing written", file=sys.stderr)
    return STOP.exit_code
