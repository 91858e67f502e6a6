"""The Lyapunov function of the paper's proof (eq. sum_v1, V1s, sum_v2, V2s).

V(E) = 1/2 v~^2 + 1/2 gamma~^2 + theta~' P theta~ + 1/2 e_s^2 + 1/2 e_d^2 + 1/2 (psi~ - delta(e_d))^2,
with P = P' > 0 solving P A~ + A~' P = -Q, A~ = [[0, 1], [-k_theta1, -k_theta2]] (eq. vtheta).
The terms mix units (m/s, rad, m) exactly as the paper does.

V is a diagnostic, not part of the law: every error it needs is recorded, so a flight computes it once
afterwards, column by column (`lyapunov_columns`), instead of in the loop. `lyapunov_terms` is the
one-sample reference the columns are tested against (same operations in the same order: equal bits).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

LYAPUNOV_COLUMNS = ("lyapunov_v", "lyapunov_speed", "lyapunov_gamma", "lyapunov_pitch", "lyapunov_along",
                    "lyapunov_cross", "lyapunov_heading")


def pitch_lyapunov_matrix(k_theta1: float, k_theta2: float, q: np.ndarray | None = None) -> np.ndarray:
    """P solving P A + A' P = -Q for A = [[0, 1], [-k1, -k2]] (Q = I by default)."""
    if q is None:
        return _unit_q_matrix(float(k_theta1), float(k_theta2)).copy()
    return _solve(k_theta1, k_theta2, q)


@lru_cache(maxsize=64)
def _unit_q_matrix(k_theta1: float, k_theta2: float) -> np.ndarray:
    """P for Q = I, once per gains (every flight of the paper's law builds one; a sweep flies the same gains)."""
    return _solve(k_theta1, k_theta2, None)


def _solve(k_theta1: float, k_theta2: float, q) -> np.ndarray:
    a = np.array([[0.0, 1.0], [-k_theta1, -k_theta2]])
    q = np.eye(2) if q is None else np.asarray(q, dtype=float)
    # vec(P A + A' P) = (A' kron I + I kron A') vec(P)
    m = np.kron(a.T, np.eye(2)) + np.kron(np.eye(2), a.T)
    p = np.linalg.solve(m, -q.reshape(-1)).reshape(2, 2)
    return 0.5 * (p + p.T)


def lyapunov_terms(v_err, gamma_err, theta1, theta2, e_s, e_d, psi_tilde, delta, p: tuple[float, float, float]):
    """The six terms of V, in the order (speed, flight-path, pitch, along, cross, heading).

    p = (P11, P12, P22) as floats (numpy element access would cost more than the rest of V).
    """
    p11, p12, p22 = p
    pitch = p11 * theta1 * theta1 + 2.0 * p12 * theta1 * theta2 + p22 * theta2 * theta2
    return (0.5 * v_err * v_err, 0.5 * gamma_err * gamma_err, pitch, 0.5 * e_s * e_s, 0.5 * e_d * e_d,
            0.5 * (psi_tilde - delta) ** 2)


def lyapunov_columns(frame, p: tuple[float, float, float]) -> dict[str, np.ndarray]:
    """V and its six terms for every recorded row (columns of recorder.COLUMNS)."""
    names = ("airspeed_mps", "airspeed_ref_mps", "gamma_rad", "gamma_ref_rad", "theta_rad", "theta_cmd_rad",
             "q_rad_s", "q_cmd_rad_s", "e_s_m", "e_d_m", "psi_tilde_rad", "delta_rad")
    col = dict(zip(names, _float_columns(frame, names), strict=True))
    terms = lyapunov_terms(col["airspeed_mps"] - col["airspeed_ref_mps"], col["gamma_rad"] - col["gamma_ref_rad"],
                           col["theta_rad"] - col["theta_cmd_rad"], col["q_rad_s"] - col["q_cmd_rad_s"],
                           col["e_s_m"], col["e_d_m"], col["psi_tilde_rad"], col["delta_rad"], p)
    total = terms[0] + terms[1] + terms[2] + terms[3] + terms[4] + terms[5]  # sum()'s order, left to right
    return dict(zip(LYAPUNOV_COLUMNS, (total, *terms), strict=True))


def _float_columns(frame, names) -> list[np.ndarray]:
    """The columns `names` of the frame as arrays. A flight's frame is one float block over its recording
    (flight/recorder.py): its values are then one view, and a column an index into it (~40 us for the twelve, where
    twelve frame[name] lookups cost ~150 us under pandas 3); any other frame is read column by column."""
    if frame.columns.is_unique and set(frame.dtypes) == {np.dtype(float)}:
        values = frame.to_numpy()
        where = {name: k for k, name in enumerate(frame.columns)}
        return [values[:, where[name]] for name in names]
    return [frame[name].to_numpy() for name in names]
