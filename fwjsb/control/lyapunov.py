"""The Lyapunov function of the paper's proof (eq. sum_v1, V1s, sum_v2, V2s).

V(E) = 1/2 v~^2 + 1/2 gamma~^2 + theta~' P theta~ + 1/2 e_s^2 + 1/2 e_d^2 + 1/2 (psi~ - delta(e_d))^2,
with P = P' > 0 solving P A~ + A~' P = -Q, A~ = [[0, 1], [-k_theta1, -k_theta2]] (eq. vtheta).
The terms mix units (m/s, rad, m) exactly as the paper does.
"""

from __future__ import annotations

import numpy as np


def pitch_lyapunov_matrix(k_theta1: float, k_theta2: float, q: np.ndarray | None = None) -> np.ndarray:
    """P solving P A + A' P = -Q for A = [[0, 1], [-k1, -k2]] (Q = I by default)."""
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
