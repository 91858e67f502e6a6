"""The airplane's linear modes at a trimmed JSBSim state, from JSBSim's own FGLinearization.

    plant.reset(InitialState(...))             # trims
    plant.fdm["fwjsb/ap/enabled"] = 0          # open loop: the XML's inner loops must not run
    for m in linear_modes(plant.fdm): print(m.name, m.frequency_rad_s, m.damping)

How it works: `jsbsim.FGLinearization(fdm)` finite-differences the FDM about its current state and gives
A (13 x 13 for a propeller airplane) over the states Vt, Alpha, Theta, Q, Rpm0, Beta, Phi, P, Psi, R,
Latitude, Longitude, Alt (units ft/s, rad, rad/s, rev/min, ft). Each eigenvector is scaled state by state to a
comparable, dimensionless size (below), and the mode is named by its largest scaled component:

    complex pair, largest q or alpha            -> "short period"
    complex pair, largest V, h or theta         -> "phugoid"
    complex pair, largest r, beta, p or phi     -> "dutch roll"
    real, largest p, |lambda| >= 1 rad/s        -> "roll subsidence"
    real, largest phi, psi or r, |lambda| < 1   -> "spiral"
    real, largest rpm                           -> "rotor"
    anything else                               -> "other"

Scales: V by the trim airspeed; angles (rad) and rates (rad/s) as they are; altitude and the north/east
position (latitude and longitude turned into metres) by V^2/g, the height a speed change of V trades for in a
phugoid (so that dh/(V^2/g) ~ dV/V); rpm by its trim value.

Choice: the pure integrators of position and heading (real |lambda| < 0.02 rad/s with >= 90 % of the scaled
eigenvector on x, y, psi, h) carry no dynamics and are dropped; `include_integrators=True` reports them as
"other". Each complex pair appears once (the member with Im > 0).

JSBSim pitfalls (jsbsim 1.3.x), which `linear_modes` handles or leaves to the caller:
- FGLinearization does not trim: it linearises about whatever state the FDM is in. Trim first.
- It moves every perturbed state through the FDM's *initial conditions* and re-initialises the FDM
  (FGFDMExec::Initialize + engine InitRunning + GetSteadyState) for each of its ~200 evaluations. On return
  the IC holds the current state (ic/alpha-rad etc. overwritten) and the FDM is re-initialised there.
- It leaves the FDM's dt at 0 (nested Suspend/ResumeIntegration): the simulation is frozen afterwards.
  `linear_modes` restores dt; code calling FGLinearization directly must call fdm.set_dt(dt) again.
- Flight-control systems in the XML run during every evaluation: a closed inner loop (fwjsb/ap/enabled = 1)
  is folded into A (its proportional paths only), which is neither the airframe nor the closed loop.
- The Rpm0 state is not really perturbed (the engine steady-state search in each re-initialisation
  overwrites it), so A's Rpm0 column is ~0 and its diagonal is finite-difference noise: the "rotor" mode's
  eigenvalue (~ +0.004 1/s for uav3kg) is not the propeller's spin-up pole and its `stable` means nothing.
  Since the column is ~0 it does not affect the other modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import jsbsim
import numpy as np

FT_TO_M = 0.3048
G0 = 9.80665
EARTH_RADIUS_M = 6_371_000.0  # only to turn latitude/longitude perturbations into metres for the scaling

# JSBSim's state name -> (short name, factor to SI)
_SHORT = {
    "Vt": ("V", FT_TO_M), "Alpha": ("alpha", 1.0), "Theta": ("theta", 1.0), "Q": ("q", 1.0),
    "Beta": ("beta", 1.0), "Phi": ("phi", 1.0), "P": ("p", 1.0), "Psi": ("psi", 1.0), "R": ("r", 1.0),
    "Latitude": ("x", EARTH_RADIUS_M), "Longitude": ("y", EARTH_RADIUS_M), "Alt": ("h", FT_TO_M),
    "Rpm0": ("rpm", 1.0), "Rpm1": ("rpm1", 1.0), "Rpm2": ("rpm2", 1.0), "Rpm3": ("rpm3", 1.0),
}
_POSITION_HEADING = {"x", "y", "psi", "h"}
_POSITION = {"x", "y"}  # integrals of the motion: used to spot integrators, never to name a mode
_SHORT_PERIOD = ("q", "alpha")
_PHUGOID = ("V", "h", "theta")
_LONGITUDINAL = ("V", "alpha", "theta", "q", "h")
_LATERAL = ("beta", "phi", "p", "psi", "r")
_INTEGRATOR_LAMBDA = 2e-3  # rad/s; uav3kg's spiral is ~0.009 at 20 m/s, JSBSim's integrators are ~1e-4
_DOMINANT_SHARE = 0.3  # states within this fraction of the largest scaled component are listed as dominant
MODE_ORDER = ("short period", "phugoid", "dutch roll", "roll subsidence", "spiral", "rotor", "other")


@dataclass(frozen=True)
class Mode:
    name: str  # one of MODE_ORDER
    dominant_states: tuple[str, ...]  # short names, largest scaled eigenvector component first
    eigenvalue: complex  # rad/s (the Im > 0 member of a complex pair)
    frequency_rad_s: float  # |lambda| for oscillatory modes, NaN for real ones
    damping: float  # -Re/|lambda| for oscillatory modes, NaN for real ones
    time_constant_s: float  # -1/Re (for oscillatory modes: of the envelope); negative means unstable
    doubling_time_s: float  # ln 2 / Re when Re > 0, else NaN
    stable: bool  # Re < 0


@dataclass(frozen=True)
class Linearisation:
    """JSBSim's linear model, as it gave it (JSBSim units)."""

    a: np.ndarray
    b: np.ndarray
    x_names: tuple[str, ...]
    x_units: tuple[str, ...]
    u_names: tuple[str, ...]
    x0: np.ndarray
    u0: np.ndarray


def linearise(fdm) -> Linearisation:
    """Run FGLinearization about the FDM's current (trimmed) state; restore the dt it zeroes."""
    dt = fdm.get_delta_t()
    try:
        lin = jsbsim.FGLinearization(fdm)
    finally:
        fdm.set_dt(dt)
    return Linearisation(np.array(lin.system_matrix, dtype=float), np.array(lin.input_matrix, dtype=float),
                         tuple(lin.x_names), tuple(lin.x_units), tuple(lin.u_names),
                         np.array(lin.x0, dtype=float), np.array(lin.u0, dtype=float))


def _short_names(x_names) -> list[str]:
    return [_SHORT.get(n, (n.lower(), 1.0))[0] for n in x_names]


def _state_scales(lin: Linearisation) -> np.ndarray:
    """Per state: (JSBSim unit -> SI factor) / typical SI size. A scaled component is v_i * scale_i."""
    names = _short_names(lin.x_names)
    v0 = float(lin.x0[lin.x_names.index("Vt")]) * FT_TO_M if "Vt" in lin.x_names else 15.0
    v0 = max(v0, 1.0)
    length = v0 * v0 / G0
    scales = np.ones(len(names))
    for i, (jsb, short) in enumerate(zip(lin.x_names, names, strict=True)):
        to_si = _SHORT.get(jsb, (short, 1.0))[1]
        if short == "V":
            typical = v0
        elif short in ("x", "y", "h"):
            typical = length
        elif short.startswith("rpm"):
            typical = max(abs(float(lin.x0[i])), 1.0)
        else:
            typical = 1.0  # rad, rad/s
        scales[i] = to_si / typical
    return scales


def _group(weights: dict[str, float], states) -> float:
    return sum(weights.get(n, 0.0) for n in states)


def _classify(lam: complex, weights: dict[str, float]) -> str | None:
    """weights: scaled |eigenvector| per state, largest 1, over all states (x and y included)."""
    total = sum(w * w for w in weights.values())
    on_pos = sum(weights.get(n, 0.0) ** 2 for n in _POSITION_HEADING)
    if abs(lam) < _INTEGRATOR_LAMBDA and on_pos >= 0.9 ** 2 * total:
        return None  # a pure integrator of position/heading (or the altitude-density drift)
    motion = {n: w for n, w in weights.items() if n not in _POSITION}
    top = max(motion, key=motion.get)
    if lam.imag > 0.0:
        lon, lat = _group(motion, _LONGITUDINAL), _group(motion, _LATERAL)
        if lat > lon:
            return "dutch roll" if top in _LATERAL else "other"
        # q is ~ |lambda| theta in any longitudinal mode: decide on the groups, not on the top state alone
        return "short period" if _group(motion, _SHORT_PERIOD) > _group(motion, _PHUGOID) else "phugoid"
    if top.startswith("rpm"):
        return "rotor"
    if top == "p" and abs(lam) >= 1.0:
        return "roll subsidence"
    if top in ("phi", "psi", "r") and abs(lam) < 1.0:
        return "spiral"
    return "other"


def _resolve_longitudinal(modes: list[Mode]) -> list[Mode]:
    """Two pairs both named short period (or both phugoid): the faster is the short period."""
    lon = sorted((m for m in modes if m.name in ("short period", "phugoid")), key=lambda m: -abs(m.eigenvalue))
    if len(lon) == 2 and lon[0].name == lon[1].name:
        fixed = {id(lon[0]): "short period", id(lon[1]): "phugoid"}
        modes = [replace(m, name=fixed.get(id(m), m.name)) for m in modes]
    return modes


def modes_from_linearisation(lin: Linearisation, include_integrators: bool = False) -> list[Mode]:
    eigvals, eigvecs = np.linalg.eig(lin.a)
    names = _short_names(lin.x_names)
    scales = _state_scales(lin)
    modes: list[Mode] = []
    for k, lam in enumerate(eigvals):
        lam = complex(lam)
        if lam.imag < 0.0:
            continue  # its conjugate carries the pair
        if abs(lam.imag) <= 1e-9 * max(abs(lam), 1e-12):
            lam = complex(lam.real, 0.0)
        mag = np.abs(eigvecs[:, k]) * scales
        peak = float(mag.max()) or 1.0
        weights = {n: float(m / peak) for n, m in zip(names, mag, strict=True)}
        name = _classify(lam, weights)
        skip = set() if name is None else _POSITION  # an integrator is named by the positions it integrates
        if name is None:
            if not include_integrators:
                continue
            name = "other"
        motion = sorted(((n, w) for n, w in weights.items() if n not in skip), key=lambda kv: -kv[1])
        peak_motion = motion[0][1] or 1.0
        dominant = tuple(n for n, w in motion if w >= _DOMINANT_SHARE * peak_motion)
        re = lam.real
        oscillatory = lam.imag > 0.0
        modes.append(Mode(
            name=name,
            dominant_states=dominant,
            eigenvalue=lam,
            frequency_rad_s=abs(lam) if oscillatory else math.nan,
            damping=-re / abs(lam) if oscillatory else math.nan,
            time_constant_s=-1.0 / re if re != 0.0 else math.inf,
            doubling_time_s=math.log(2.0) / re if re > 0.0 else math.nan,
            stable=re < 0.0,
        ))
    modes = _resolve_longitudinal(modes)
    modes.sort(key=lambda m: (MODE_ORDER.index(m.name), -abs(m.eigenvalue)))
    return modes


def linear_modes(fdm, include_integrators: bool = False) -> list[Mode]:
    """The linear modes of the FDM about its current state, which should be a trim with every closed loop
    of the aircraft's own systems switched off. The FDM is re-initialised at that state (see the module's
    notes); its dt is kept."""
    return modes_from_linearisation(linearise(fdm), include_integrators)

