"""`fwjsb tune`: search one law's gains over a training set, judge them on a held-out set (docs/tuning.md)."""

from __future__ import annotations

import sys
from pathlib import Path

from fwjsb.cli.common import check_cluster_args
from fwjsb.cli.progress import Progress
from fwjsb.cli.stop import EXIT_FAULT, EXIT_OK, STOP
from fwjsb.core.errors import InputError


def cmd_tune(args) -> int:
    from fwjsb.outputs.rundir import default_run_dir, normalise_out
    from fwjsb.studies import sweep_cluster, tune

    spec, folder = tune.load_tune_file(args.tune_file)
    out = normalise_out(args.out) if args.out else default_run_dir(Path("runs"), f"tune-{spec.law}")
    if out.exists() and not out.is_dir():
        raise InputError("--out", f"{out} is not a directory")
    if out.exists() and not args.resume and not (out / "study.log").exists() and any(out.iterdir()):
        raise InputError("--out", f"{out} exists and holds something else than a study")
    check_cluster_args(args)
    tune.check_out(out, args.resume)
    sweep_cluster.quiet_dask_logs()
    print(f"tune: {spec.law}, {len(tune.space(spec))} gains, {spec.budget_flights} flights "
          f"({len(spec.train)} training, {len(spec.held_out)} held-out cases) into {out}", file=sys.stderr)
    with Progress() as bars:
        task = bars.add(f"tune {spec.law}", spec.budget_flights, "flights")
        summary = tune.tune(spec, folder, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                            should_stop=STOP, progress=lambda done, total: task.update(done))
    print(tune.summary_markdown(summary))
    if STOP() or summary.get("interrupted"):
        print(f"fwjsb: interrupted: the study is in {out / 'study.log'}; --resume continues it", file=sys.stderr)
        return STOP.exit_code
    if summary.get("no_cost"):
        print(f"fwjsb: {summary['no_cost']}; no tuned.yaml (each flight's fault: {out / 'history.parquet'})",
              file=sys.stderr)
        return EXIT_FAULT
    if summary.get("best") is None:
        print(f"wrote {out}: no trial completed, so no tuned.yaml")
        return EXIT_OK
    print(f"wrote {out} (tuned.yaml: name it in a scenario as controller.gains_from)")
    return EXIT_OK
