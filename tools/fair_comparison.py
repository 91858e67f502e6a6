"""The fair fight (issue 26): every law tuned by one procedure, then judged on flights none of them was tuned on.

    python tools/fair_comparison.py [--readme] [--out DIR] [--seeds K] [--budget N] [--report-only]

1. Each law is tuned with `fwjsb tune` on tune/<law>.yaml: the same training set (four flights: a calm circle, a
   turbulent windy one, a line joined from 30 m off, a sensed circle), the same budget in flights, the same cost.
2. Each law then flies the held-out set (a figure-eight, a waypoint mission, a 6 m/s wind circle, another turbulence
   seed, a sensed circle on another preset) over K seeds (environment.seed: the turbulence and the sensor noise)
   with three sets of gains: published (the paper's Sec. IV gains in practical mode; the autopilots' parameter
   defaults), hand-tuned (fwjsb's defaults: the practical mode, the retuned autopilots) and tuned (step 1).
3. Per law and gains: the median cost over the held-out flights with a bootstrap 95 % interval (2,000 resamples of
   the flights), and the training cost before and after tuning, so that overfitting shows.
With --readme the README's fair-comparison block and its verdict are rewritten from these numbers; --report-only
rewrites them from DIR's flights without flying again.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fwjsb.control.modes import PAPER_GAINS  # noqa: E402
from fwjsb.studies import tune  # noqa: E402

LAWS = ("flores", "l1_tecs", "npfg_tecs")
RESAMPLES = 2000
PAPER_GAINS_BLOCK = {"k_v": PAPER_GAINS.k_v, "k_gamma": PAPER_GAINS.k_gamma, "k_s": PAPER_GAINS.k_s,
                     "k_omega": PAPER_GAINS.k_omega, "psi_a_deg": math.degrees(PAPER_GAINS.psi_a),
                     "k_delta_per_m": PAPER_GAINS.k_delta}


def gain_sets(law: str, spec, tuned: dict) -> dict[str, tuple[dict, dict]]:
    """(controller keys, gains) of each set of gains."""
    if law == "flores":
        return {"published": ({"mode": "practical"}, PAPER_GAINS_BLOCK), "hand-tuned": ({"mode": "practical"}, {}),
                "tuned": (spec.controller, tuned)}
    return {"published": ({"tuning": "published"}, {}), "hand-tuned": ({"tuning": "retuned"}, {}),
            "tuned": (spec.controller, tuned)}


def bootstrap_median(values: np.ndarray, rng: np.random.Generator) -> tuple[float, float, float]:
    """(median, 2.5 %, 97.5 %) of the median over RESAMPLES resamples of the values."""
    if not len(values):
        return math.nan, math.nan, math.nan
    draws = rng.choice(values, size=(RESAMPLES, len(values)), replace=True)
    medians = np.median(draws, axis=1)
    return float(np.median(values)), float(np.quantile(medians, 0.025)), float(np.quantile(medians, 0.975))


def main() -> None:
    from fwjsb.studies.sweep_cluster import close_client, quiet_dask_logs, start_client

    args = sys.argv[1:]
    out = Path(args[args.index("--out") + 1]) if "--out" in args else ROOT / "runs" / "fair"
    seeds = int(args[args.index("--seeds") + 1]) if "--seeds" in args else 5
    budget = int(args[args.index("--budget") + 1]) if "--budget" in args else None
    if "--report-only" in args:
        flights, summaries = _saved(out)
        _write(flights, summaries, seeds, args)
        return
    quiet_dask_logs()
    client = start_client(None, None, 64)
    rows, summaries = [], {}
    try:
        for law in LAWS:
            spec, folder = tune.load_tune_file(ROOT / "tune" / f"{law}.yaml")
            if budget is not None:
                spec = spec.model_copy(update={"budget_flights": budget})
            study_dir = out / f"tune-{law}"
            summary = tune.tune(spec, folder, study_dir, client=client, resume=(study_dir / "study.log").exists())
            summaries[law] = summary
            print(f"{law}: tuned in {summary['flights']} flights, best training cost {summary['best_cost']:.4g}")
            futures = []
            for which, (controller, gains) in gain_sets(law, spec, summary["best"]).items():
                for k, case in enumerate(spec.held_out):
                    for seed in range(seeds):
                        seeded = case.model_copy(update={"set": [*case.set, f"environment.seed={100 + seed}"]})
                        sc = tune.case_scenario(seeded, folder, law, controller, gains, f"held_out.{k}")
                        futures.append(((law, which, sc.name, seed), client.submit(tune.fly_for_cost, sc,
                                                                                    pure=False)))
            for (law_, which, name, seed), f in futures:
                m = f.result()
                rows.append({"law": law_, "gains": which, "scenario": name, "seed": seed,
                             "cost": tune.flight_cost(m, spec.cost), "cross_track_rms_m": m.get("cross_track_rms_m"),
                             "fault": m.get("fault") or "none"})
    finally:
        close_client(client)
    flights = pd.DataFrame(rows)
    out.mkdir(parents=True, exist_ok=True)
    flights.to_parquet(out / "held_out_flights.parquet", index=False)
    _write(flights, summaries, seeds, args)


def _saved(out: Path) -> tuple[pd.DataFrame, dict]:
    """What a run of this tool left in `out`: the held-out flights and each study's judged flights and budget."""
    from fwjsb.core import yamlio

    summaries = {}
    for law in LAWS:
        folder = out / f"tune-{law}"
        spec = yamlio.parse_document((folder / "tune.yaml").read_bytes()).data
        summaries[law] = {"judged": pd.read_parquet(folder / "held_out.parquet"),
                          "budget_flights": spec["budget_flights"]}
    return pd.read_parquet(out / "held_out_flights.parquet"), summaries


def _write(flights: pd.DataFrame, summaries: dict, seeds: int, args: list[str]) -> None:
    text, verdict = report(flights, summaries, seeds)
    print(text)
    print(verdict)
    if "--readme" in args:
        from fwjsb.outputs.markdown import replace_block

        replace_block(ROOT / "README.md", "fair-comparison", text)
        replace_block(ROOT / "README.md", "fair-verdict", verdict)


def report(flights: pd.DataFrame, summaries: dict, seeds: int) -> tuple[str, str]:
    rng = np.random.default_rng(0)
    n_cases = flights["scenario"].nunique()
    budget = next(iter(summaries.values()))["budget_flights"]
    lines = [f"Each law tuned on the same 4 training flights with {budget} flights of budget (TPE, median pruning); "
             f"held-out: {n_cases} flights x {seeds} seeds; cost = cross-track RMS (m) + 10 x bank and throttle "
             "saturation fractions, a fault 100. Median [bootstrap 95 %].", "",
             "| law | training: hand-tuned -> tuned | held-out: published | hand-tuned | tuned "
             "| faults (pub/hand/tuned) |",
             "|---|---|---|---|---|---|"]
    best = {}
    for law, summary in summaries.items():
        judged = summary["judged"]
        train = judged[judged["set"] == "train"].groupby("gains")["cost"].mean()
        cells, faults = [], []
        for which in ("published", "hand-tuned", "tuned"):
            sel = flights[(flights["law"] == law) & (flights["gains"] == which)]
            med, lo, hi = bootstrap_median(sel["cost"].to_numpy(dtype=float), rng)
            cells.append(f"{med:.3g} [{lo:.3g}, {hi:.3g}]")
            faults.append(str(int((sel["fault"] != "none").sum())))
            if which == "tuned":
                best[law] = (med, lo, hi)
        lines.append(f"| {law} | {train.get('default', math.nan):.3g} -> {train.get('tuned', math.nan):.3g} | "
                     f"{' | '.join(cells)} | {'/'.join(faults)} |")
    order = sorted(best, key=lambda law: best[law][0])
    first, second = order[0], order[1]
    separable = best[first][2] < best[second][1]
    carried = []
    for law, summary in summaries.items():  # how much of the training gain the held-out flights keep
        judged = summary["judged"]
        train = judged[judged["set"] == "train"].groupby("gains")["cost"].mean()
        held = {w: float(np.median(flights[(flights["law"] == law) & (flights["gains"] == w)]["cost"]))
                for w in ("hand-tuned", "tuned")}
        carried.append(f"{law} {100 * (1 - train['tuned'] / train['default']):.0f} % on the training flights, "
                       f"{100 * (1 - held['tuned'] / held['hand-tuned']):.0f} % on the held-out ones")
    lines += ["", "Tuning cut the cost of " + "; ".join(carried) + " (hand-tuned -> tuned, training means and "
              "held-out medians)."]
    verdict = (f"With every law tuned by the same procedure and judged on flights none was tuned on, {first} ranks "
               f"first (median cost {best[first][0]:.3g}), then {', '.join(order[1:])}"
               + (f"; its interval lies below {second}'s, so the lead is more than the seeds' and cases' spread."
                  if separable else f"; its interval overlaps {second}'s [{best[second][1]:.3g}, "
                  f"{best[second][2]:.3g}], so the two are not separable on this held-out set."))
    return "\n".join(lines), verdict


if __name__ == "__main__":
    main()
