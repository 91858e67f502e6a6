"""A sweep's summary (summary.md) and figures: a metric against each varied key, and the failure envelope.

- summary: per law, the 5th, 50th and 95th percentiles of each headline metric, the pass rate against the
  scenario's expect block, and the faults by name.
- <metric>_vs_<key>.png (flights without a fault): the metric's median and 5-95 % band per law against each
  varied key (grid values as they are; a drawn key in quantile bins; a key with named levels, such as
  environment.turbulence, as bars per level).
- envelope_<key1>_<key2>.png: over the first two varied grid keys, the fraction of flights that met the expect block,
  per law (the failure envelope).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

HEADLINE = ("cross_track_rms_m", "cross_track_max_m", "airspeed_rms_mps", "altitude_rms_m",
            "bank_saturation_fraction", "energy_wh")
BINS = 8


def _q(x: pd.Series, q: float) -> float:
    x = x.dropna()
    return float(np.quantile(x, q)) if len(x) else math.nan


def _fmt(x: float) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.3g}"


def columns_needed(plan) -> list[str]:
    """The columns summary() and figures() read (a sweep of 10^6 flights need not load every metric)."""
    return ["law", "fault", "passed", "lost", "missed", *HEADLINE, *(a.key for a in plan.axes)]


def summary(df: pd.DataFrame, plan) -> str:
    lines = [f"# Sweep of {Path(plan.scenario_file).name}: {len(df)} of {plan.size} flights", "",
             "Varied: " + "; ".join(f"`{a.key}` = {a.describe()}" for a in plan.axes)
             + f". Runs per grid point: {plan.runs}; seed {plan.seed}.", ""]
    if not len(df) or "law" not in df:
        return "\n".join([*lines, "No flight finished."]) + "\n"
    lines += ["Percentiles are of the flights without a fault.", ""]
    lines += ["| law | flights | met expect | lost | " + " | ".join(f"{m} p5 / p50 / p95" for m in HEADLINE) + " |",
              "|---|---:|---:|---:|" + "---|" * len(HEADLINE)]
    for law, g in df.groupby("law", sort=False):
        flown = g[g["fault"] == "none"]  # percentiles of complete flights; faulted ones are counted below
        cells = [" / ".join(_fmt(_q(flown[m], q)) for q in (0.05, 0.5, 0.95)) if m in flown else "-"
                 for m in HEADLINE]
        lines.append(f"| {law} | {len(g)} | {g['passed'].mean():.0%} | {int(g['lost'].sum())} | "
                     + " | ".join(cells) + " |")
    faults = df[df["fault"] != "none"].groupby(["law", "fault"]).size()
    lines += ["", "Faults by name: " + (", ".join(f"{law} {name} {n}" for (law, name), n in faults.items())
                                        if len(faults) else "none") + "."]
    missed = df[~df["passed"] & (df["fault"] == "none")]["missed"].str.split(", ").explode().value_counts()
    if len(missed):
        lines.append("Bounds missed (flights without a fault): " + ", ".join(f"{k} {v}" for k, v in missed.items())
                     + ".")
    return "\n".join(lines) + "\n"


def _by_key(g: pd.DataFrame, axis):
    """The flights grouped by one varied key: by value for a grid key, in quantile bins for a drawn one."""
    x = pd.to_numeric(g[axis.key], errors="coerce")
    if axis.is_grid:
        groups = g.groupby(x)
    else:
        edges = np.unique(np.quantile(x.dropna(), np.linspace(0, 1, BINS + 1)))
        groups = g.groupby(pd.cut(x, edges, include_lowest=True), observed=True)
    return groups


def _save(fig, path: Path, tight: bool = True) -> Path:
    import matplotlib.pyplot as plt

    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def figures(df: pd.DataFrame, plan, folder: Path, metrics=("cross_track_rms_m", "cross_track_max_m")) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    if not len(df) or "law" not in df:
        return written
    envelope_df = df  # the envelope counts every flight (a fault is a failure); the metric figures, complete ones
    df = df[df["fault"] == "none"] if "fault" in df else df
    numeric = [a for a in plan.axes if a.key in df and pd.to_numeric(df[a.key], errors="coerce").notna().all()] \
        if len(df) else []
    metrics = [m for m in metrics if m in df and df[m].notna().any()]  # all lost, or all faulted early: no figure
    for metric in metrics:
        for axis in numeric:
            fig, ax = plt.subplots(figsize=(6, 3.6))
            for law, g in df.groupby("law", sort=False):
                rows = []
                for key, part in _by_key(g, axis):
                    xs = key.mid if hasattr(key, "mid") else key
                    rows.append((float(xs), _q(part[metric], 0.05), _q(part[metric], 0.5), _q(part[metric], 0.95)))
                if not rows:
                    continue
                xs, p5, p50, p95 = map(np.array, zip(*sorted(rows), strict=True))
                line, = ax.plot(xs, p50, "o-", ms=3, label=f"{law} (median)")
                ax.fill_between(xs, p5, p95, color=line.get_color(), alpha=0.2, label=f"{law} 5-95 %")
            ax.set_xlabel(axis.key)
            ax.set_ylabel(metric)
            ax.grid(True, alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7)
            written.append(_save(fig, folder / f"{metric}_vs_{axis.key}.png"))
    categorical = [a for a in plan.axes if a.key in df and a not in numeric] if len(df) else []
    for metric in metrics:  # a key with named levels (environment.turbulence): median and 5-95 % per level and law
        for axis in categorical:
            fig, ax = plt.subplots(figsize=(6, 3.6))
            levels = [str(v) for v in axis.values]
            laws = list(dict.fromkeys(df["law"]))
            width = 0.8 / max(1, len(laws))
            for j, law in enumerate(laws):
                g = df[df["law"] == law]
                p5, p50, p95 = ([_q(g[g[axis.key].astype(str) == lv][metric], q) for lv in levels]
                                for q in (0.05, 0.5, 0.95))
                xs = np.arange(len(levels)) + (j - (len(laws) - 1) / 2) * width
                ax.bar(xs, p50, width, label=f"{law} (median)",
                       yerr=[np.subtract(p50, p5), np.subtract(p95, p50)], capsize=3)
            ax.set_xticks(range(len(levels)), levels)
            ax.set_xlabel(axis.key)
            ax.set_ylabel(f"{metric} (bars: 5-95 %)")
            ax.grid(True, axis="y", alpha=0.3)
            ax.legend(fontsize=7)
            written.append(_save(fig, folder / f"{metric}_vs_{axis.key}.png"))
    grid_axes = [a for a in numeric if a.is_grid]
    if len(grid_axes) >= 2 and "passed" in envelope_df:
        kx, ky = grid_axes[0], grid_axes[1]
        laws = list(dict.fromkeys(envelope_df["law"]))
        fig, axes = plt.subplots(1, len(laws), figsize=(4.2 * len(laws), 3.6), squeeze=False)
        for ax, law in zip(axes[0], laws, strict=True):
            g = envelope_df[envelope_df["law"] == law]
            table = g.groupby([pd.to_numeric(g[ky.key]).round(6), pd.to_numeric(g[kx.key]).round(6)])["passed"].mean()
            grid = table.unstack()
            im = ax.imshow(grid.to_numpy(dtype=float), origin="lower", vmin=0, vmax=1, cmap="RdYlGn", aspect="auto",
                           extent=(-0.5, grid.shape[1] - 0.5, -0.5, grid.shape[0] - 0.5))
            ax.set_xticks(range(grid.shape[1]), [f"{v:.3g}" for v in grid.columns], fontsize=7)
            ax.set_yticks(range(grid.shape[0]), [f"{v:.3g}" for v in grid.index], fontsize=7)
            ax.set_xlabel(kx.key)
            ax.set_ylabel(ky.key)
            ax.set_title(f"{law}: fraction meeting expect", fontsize=9)
        fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8)
        written.append(_save(fig, folder / f"envelope_{kx.key}_{ky.key}.png", tight=False))
    return written
