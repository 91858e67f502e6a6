"""`fwjsb report`: PNG figures of the paper's plots for a flight, or two flights overlaid.

The paper's Sec. IV shows airspeed, thrust, alpha/gamma/theta, tau, omega and the x-y path against the
desired circle; we draw the same from a run directory's timeseries.parquet, plus bank and actuators.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from fwjsb.core.errors import InputError  # noqa: E402

FIGURES = {
    "airspeed": [("airspeed_mps", "v", 1.0), ("airspeed_ref_mps", "v_d", 1.0)],
    "thrust": [("thrust_cmd_n", "T command", 1.0), ("thrust_n", "T measured", 1.0)],
    "angles": [("alpha_rad", "alpha", 180 / math.pi), ("gamma_rad", "gamma", 180 / math.pi),
               ("theta_rad", "theta", 180 / math.pi)],
    "tau": [("tau_cmd_n_m", "tau", 1.0)],
    "omega": [("omega_cmd_rad_s", "omega", 1.0)],
    "cross_track": [("cross_track_m", "cross-track (to the path's closest point)", 1.0)],
    "errors": [("e_s_m", "e_s", 1.0), ("e_d_m", "e_d", 1.0)],  # the paper's law's, at its virtual particle
    "bank": [("phi_rad", "phi", 180 / math.pi), ("phi_cmd_rad", "phi command", 180 / math.pi)],
}
UNITS = {"airspeed": "m/s", "thrust": "N", "angles": "deg", "tau": "N m", "omega": "rad/s", "errors": "m",
         "cross_track": "m",
         "bank": "deg"}


REQUIRED = ("t_s", "x_m", "y_m")  # what every figure needs; the others are drawn where present


def _load(run: Path) -> tuple[pd.DataFrame, str, object]:
    """A run directory's time series, its label and its scenario (None without scenario.yaml); a damaged
    directory is one InputError line."""
    if not run.is_dir():
        raise InputError(str(run), "no such run directory" if not run.exists() else "not a run directory")
    f = run / "timeseries.parquet"
    if not f.is_file():
        raise InputError(str(run), "no timeseries.parquet there (not a run directory?)")
    try:
        df = pd.read_parquet(f)
    except Exception as e:  # noqa: BLE001 - pyarrow raises many kinds for a truncated or foreign file
        raise InputError(str(f), f"not a readable parquet file ({type(e).__name__})") from None
    missing = [c for c in REQUIRED if c not in df.columns]
    if missing:
        raise InputError(str(f), f"missing column(s) {', '.join(missing)}: not an fwjsb time series")
    if df.empty:
        raise InputError(str(f), "has no rows: nothing to draw")
    wanted = set(REQUIRED) | {col for series in FIGURES.values() for col, _, _ in series}
    for col in sorted(wanted & set(df.columns)):
        if not pd.api.types.is_numeric_dtype(df[col]):
            raise InputError(str(f), f"column {col} holds {df[col].dtype} values, not numbers")
    sc = _scenario(run)
    return df, (f"{sc.plant}: {run.name}" if sc is not None else run.name), sc


def _scenario(run: Path):
    """The run's scenario, or None if it has none; a damaged scenario.yaml is an InputError."""
    f = run / "scenario.yaml"
    if not f.exists():
        return None
    from fwjsb.scenario.loader import load_scenario

    return load_scenario(f)


def write_report(run: Path, compare: Path | None = None, out: Path | None = None) -> list[Path]:
    flights = [_load(run)] + ([_load(compare)] if compare else [])
    out = out or run / "report"
    if out.exists() and not out.is_dir():
        raise InputError("--out", f"{out} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise InputError("--out", f"cannot create {out}: {e.strerror or e}") from None
    written = []
    styles = ["-", "--"]
    for fig_name, series in FIGURES.items():
        fig, ax = plt.subplots(figsize=(7, 3.2))
        for (df, label, _), style in zip(flights, styles, strict=False):
            for col, name, scale in series:
                if col in df and df[col].notna().any():
                    ax.plot(df["t_s"], df[col] * scale, style, label=f"{name} ({label})" if compare else name)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(UNITS[fig_name])
        ax.set_title(fig_name)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:  # a flight without this quantity (all NaN) draws an empty panel
            ax.legend(fontsize=7)
        fig.tight_layout()
        path = out / f"{fig_name}.png"
        _save(fig, path)
        written.append(path)
    fig, ax = plt.subplots(figsize=(5, 5))
    for (df, label, _), style in zip(flights, styles, strict=False):
        ax.plot(df["y_m"], df["x_m"], style, label=f"flown ({label})")
    _draw_desired(ax, flights[0][2])
    ax.set_xlabel("y east (m)")
    ax.set_ylabel("x north (m)")
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "path.png"
    _save(fig, path)
    written.append(path)
    return written


def _save(fig, path: Path) -> None:
    try:
        fig.savefig(path, dpi=110)
    except OSError as e:
        raise InputError(str(path), f"cannot write: {e.strerror or e}") from None
    finally:
        plt.close(fig)


def _draw_desired(ax, sc) -> None:
    if sc is None:
        return
    pts = sc.path.build().sample(800)
    ax.plot(pts[:, 1], pts[:, 0], "g-", lw=1, alpha=0.7, label="desired")
