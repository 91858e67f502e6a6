"""What the commands share: flying a scenario with progress, its run folder, the summary and the warnings."""

from __future__ import annotations

import sys
from pathlib import Path

from fwjsb.cli.stop import STOP
from fwjsb.core.errors import InputError
from fwjsb.evaluation.regression import format_value as fmt

SUMMARY = ("cross_track_rms_m", "cross_track_max_m", "along_track_rms_m", "airspeed_rms_mps", "settling_time_s",
           "bank_saturation_fraction", "altitude_change_m", "sim_time_s", "wall_time_s")


def print_summary(flight, out: Path | None) -> None:
    m = flight.metrics
    sc = flight.scenario
    status = flight.status
    if flight.fault:
        status = f"fault {flight.fault.name} at {flight.fault.t_s:.2f} s: {flight.fault.detail}"
    elif flight.status == "path_complete":
        status = f"path complete at {m['path_complete_t_s']:.2f} s (its end reached)"
    from fwjsb.inner.attitude import is_autopilot

    attitude = sc.controller.attitude  # an autopilot's attitude controllers, when they fly it
    loops = f", {attitude} attitude controllers" if is_autopilot(attitude) else ""
    print(f"{sc.name} ({sc.plant}, {sc.controller.label}{loops}): {status}")
    note = " (the flight ended before then: no tracking metrics)" if m["sim_time_s"] <= m["after_s"] else ""
    print(f"  metrics after {m['after_s']:g} s{note}: " + ", ".join(f"{k} {fmt(m.get(k))}" for k in SUMMARY))
    if out is not None:
        print(f"  wrote {out}")


def fly(sc, label: str | None = None, live=None):
    """One flight with its progress (fwjsb/cli/progress.py): a bar on a terminal, a line every few seconds
    elsewhere; `label` names it (compare: scenario / law). live: where it streams to while it flies (LiveRuns,
    LiveComparison of fwjsb/outputs/viewer/live.py), or None."""
    from fwjsb.cli import progress
    from fwjsb.flight.loop import run

    on_step = live.flight(sc) if live is not None else None
    if progress.disabled():
        flight = run(sc, should_stop=STOP, on_step=on_step)
    else:
        with progress.joined() as p:
            task = p.add(label or sc.name, sc.duration_s, "s flown")
            flight = run(sc, on_progress=lambda fraction: task.update(fraction * sc.duration_s), should_stop=STOP,
                         on_step=on_step)
            task.finish(*_flown(flight))
    if on_step is not None:
        live.finished(flight, on_step)
    return flight


def _flown(flight) -> tuple[float, str]:
    """(seconds flown, how the flight ended) for its last progress line: a flight ends early at its path's end (a
    waypoint mission), on a fault or on Ctrl-C, and says so rather than the whole duration."""
    if flight.status == "completed":
        return flight.scenario.duration_s, ""
    how = {"path_complete": "path complete", "interrupted": "interrupted"}.get(flight.status)
    return flight.metrics["sim_time_s"], how or f"fault {flight.fault.name if flight.fault else flight.status}"


def speed_arg(text: str) -> float | None:
    """--speed: a multiple of real time (1, 10, 0.5), or max (as fast as it flies)."""
    import argparse

    if text.strip().lower() == "max":
        return None
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a speed: {text!r:.40} (1 = real time, 10, or max)") from None
    from fwjsb.outputs.viewer import SPEEDS  # the package alone: no Rerun import while parsing arguments

    if not SPEEDS[0] <= value <= SPEEDS[1]:
        raise argparse.ArgumentTypeError(f"must be within {SPEEDS[0]:g}-{SPEEDS[1]:g} x real time, or max; got {text}")
    return value


def check_cluster_args(args) -> None:
    """--workers (a local cluster, at most 8 per core) or --scheduler (an existing one): sweep's and tune's."""
    import os

    cores = os.cpu_count() or 1
    if args.workers is not None and not 1 <= args.workers <= 8 * cores:
        raise InputError("--workers", f"must be within 1-{8 * cores} (8 per core here), got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise InputError("--workers", "give --workers (a local cluster) or --scheduler (an existing one), not both")


def live_args(sp, speed: bool = True) -> None:
    live = sp.add_mutually_exclusive_group()
    live.add_argument("--live", action="store_true", help="stream to a viewer while flying: start one (the web "
                      "viewer when there is no display; its URL is printed)")
    live.add_argument("--connect", metavar="ADDRESS", help="stream to a running Rerun viewer while flying: PORT, "
                      "HOST:PORT or rerun+http://HOST:PORT/proxy (start one with `rerun`)")
    if speed:
        sp.add_argument("--speed", type=speed_arg, default=False, metavar="X", help="with --live/--connect: fly at X "
                        "times real time (default 1), or max (as fast as it goes)")


def live_target(args):
    """(LiveTarget, the viewer started or None) from --live/--connect/--speed; (None, None) when not streaming."""
    speed = getattr(args, "speed", False)  # False: not given
    if not args.live and args.connect is None:
        if speed is not False:
            raise InputError("--speed", "paces a streamed flight: give it with --live or --connect")
        return None, None
    speed = 1.0 if speed is False else speed
    from fwjsb.outputs.viewer.live import LiveTarget

    if args.connect is not None:
        return LiveTarget.parse(args.connect, speed), None
    from fwjsb.cli.view import LiveViewer

    viewer = LiveViewer()
    return LiveTarget.parse(viewer.address, speed, "--live"), viewer


def run_dirs(scenarios, out_arg) -> list[Path]:
    """Where each flight goes, all checked before anything flies."""
    from fwjsb.outputs.rundir import default_run_dir, normalise_out, refuse_existing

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


def fly_and_keep(sc, out: Path | None, rrd: bool, live=None):
    """Fly one scenario; with `out`, claim DIR.incomplete first and write the flight there whatever happens."""
    from fwjsb.outputs.rundir import finish_run, start_run

    tmp = start_run(out, sc) if out is not None else None
    flight = fly(sc, live=live)
    if tmp is not None:
        try:
            out = finish_run(flight, tmp, out, rrd=rrd)
        finally:
            rerun_sink = sys.modules.get("fwjsb.outputs.viewer.files")  # imported only if an .rrd was written
            if rerun_sink is not None and rerun_sink.abandoned_streams:  # a stuck writer would hang the exit
                print_summary(flight, None)
                STOP.abandon = True
    return flight, out


def warn_about(sc, where: str = ""):
    """Print the warnings that do not stop a flight (valid, but maybe not what was meant); return them
    (feasibility.Warnings)."""
    from fwjsb.airframe.model import load_airframe
    from fwjsb.control.references import design_airspeed_mps
    from fwjsb.scenario.feasibility import warnings

    found = warnings(sc, design_airspeed_mps(sc, load_airframe(sc.aircraft)))
    for line in found.lines():
        print(f"fwjsb: warning: {where or sc.name}: {line}", file=sys.stderr)
    return found
