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

from fwjsb.errors import InputError  # noqa: E402

FIGURES = {
    "airspeed": [("airspeed_mps", "v", 1.0), ("airspeed_ref_mps", "v_d", 1.0)],
    "thrust": [("thrust_cmd_n", "T command", 1.0), ("thrust_n", "T measured", 1.0)],
    "angles": [("alpha_rad", "alpha", 180 / math.pi), ("gamma_rad", "gamma", 180 / math.pi),
               ("theta_rad", "theta", 180 / math.pi)],
    "tau": [("tau_cmd_n_m", "tau", 1.0)],
    "omega": [("omega_cmd_rad_s", "omega", 1.0)],
    "errors": [("e_s_m", "e_s", 1.0), ("e_d_m", "e_d", 1.0)],
    "bank": [("phi_rad", "phi", 180 / math.pi), ("phi_cmd_rad", "phi command", 180 / math.pi)],
}
UNITS = {"airspeed": "m/s", "thrust": "N", "angles": "deg", "tau": "N m", "omega": "rad/s", "errors": "m",
         "bank": "deg"}


def _load(run: Path) -> tuple[pd.DataFrame, str]:
    f = run / "timeseries.parquet"
    if not f.is_file():
        raise InputError(str(run), "no timeseries.parquet there (not a run directory?)")
    name = run.name
    scenario = run / "scenario.yaml"
    if scenario.is_file():
        import yaml

        name = (yaml.safe_load(scenario.read_text()) or {}).get("plant", name) + ": " + name
    return pd.read_parquet(f), name


def write_report(run: Path, compare: Path | None = None, out: Path | None = None) -> list[Path]:
    flights = [_load(run)] + ([_load(compare)] if compare else [])
    out = out or run / "report"
    out.mkdir(parents=True, exist_ok=True)
    written = []
    styles = ["-", "--"]
    for fig_name, series in FIGURES.items():
        fig, ax = plt.subplots(figsize=(7, 3.2))
        for (df, label), style in zip(flights, styles, strict=False):
            for col, name, scale in series:
                if col in df and df[col].notna().any():
                    ax.plot(df["t_s"], df[col] * scale, style, label=f"{name} ({label})" if compare else name)
        ax.set_xlabel("t (s)")
        ax.set_ylabel(UNITS[fig_name])
        ax.set_title(fig_name)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = out / f"{fig_name}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    fig, ax = plt.subplots(figsize=(5, 5))
    for (df, label), style in zip(flights, styles, strict=False):
        ax.plot(df["y_m"], df["x_m"], style, label=f"flown ({label})")
    _draw_desired(ax, run)
    ax.set_xlabel("y east (m)")
    ax.set_ylabel("x north (m)")
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "path.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)
    return written


def _draw_desired(ax, run: Path) -> None:
    scenario = run / "scenario.yaml"
    if not scenario.is_file():
        return
    from fwjsb.scenario import load_scenario

    pts = load_scenario(scenario).path.build().sample(800)
    ax.plot(pts[:, 1], pts[:, 0], "g-", lw=1, alpha=0.7, label="desired")
