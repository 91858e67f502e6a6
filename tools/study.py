"""What the README's sweep studies share (tools/robustness.py, tools/sensor_study.py): the table of a sweep's rows
per law and varied value, the sentence saying where each law stops meeting the bounds, and the figures kept."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd

from fwjsb.studies import sweep_report

PASS_RATE = 0.9  # a law "meets the bounds" at a value where at least this fraction of its flights does


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def table(df: pd.DataFrame, keys: list[str]) -> str:
    heads = " | ".join(f"`{k.split('.')[-1] if k != 'environment.wind_ned_mps.1' else 'wind (m/s)'}`" for k in keys)
    lines = [f"| law | {heads} | flights | cross-track RMS p50 / p95 (m) | max p50 / p95 (m) | met the bounds |",
             "|---|" + "---:|" * len(keys) + "---:|---|---|---:|"]
    for (law, *values), g in df.groupby(["law", *keys], sort=False):
        rms, mx = g["cross_track_rms_m"], g["cross_track_max_m"]
        lines.append(f"| {law} | " + " | ".join(_fmt(v) for v in values) + f" | {len(g)} | "
                     f"{_fmt(rms.median())} / {_fmt(rms.quantile(0.95))} | {_fmt(mx.median())} / "
                     f"{_fmt(mx.quantile(0.95))} | {g['passed'].mean():.0%} |")
    return "\n".join(lines)


def stops(df: pd.DataFrame, key: str, unit: str) -> str:
    """Per law, the first value of `key` at which fewer than PASS_RATE of its flights meet the bounds, and the
    bounds missed most, or that it meets them over the whole range."""
    parts = []
    for law, g in df.groupby("law", sort=False):
        rates = g.groupby(key)["passed"].mean()
        failing = [v for v, r in rates.items() if r < PASS_RATE]
        missed = g[~g["passed"]]["missed"].str.split(", ").explode().value_counts()
        why = f" (most missed: {', '.join(missed.index[:2])})" if len(missed) else ""
        parts.append(f"{law} meets them over the whole range" if not failing else
                     f"{law} stops at {failing[0]:g}{unit} ({rates[failing[0]]:.0%} of the seeds){why}")
    return "; ".join(parts)


def keep_figures(runs: list[tuple[str, pd.DataFrame, object]], tmp: Path, dest: Path | None, skip_key: str) -> None:
    """Draw each run's figures (sweep_report.figures) in tmp/<name>/ and, with dest, copy them there as
    <name>-<figure>.png, leaving out those against skip_key (the seeds: a figure against a seed says nothing)."""
    figures = [f for name, df, plan in runs for f in sweep_report.figures(df, plan, tmp / name)]
    if dest is not None:
        dest.mkdir(parents=True, exist_ok=True)
        for f in figures:
            if skip_key not in f.name:
                shutil.copy(f, dest / f"{f.parent.name}-{f.name}")
