"""Right-preconditioned GMRES for a matrix that differs from a factored one by a few rows."""

import numpy as np
import scipy.linalg as sla

__all__ = ["gmres"]


def gmres(precondition, delta, b, rtol, charge):
    """Right-preconditioned GMRES (modified Gram–Schmidt, Givens rotations) for
    J x = b with J M⁻¹ v = v + delta(M⁻¹ v), from x₀ = M⁻¹ b, to ‖b − J x‖ ≤ rtol ‖b‖
    (M⁻¹ taken as exact). ``charge(j)`` is called before iteration j and returns False
    to stop; then None, as on a breakdown."""
    norm_b = np.linalg.norm(b)
    if norm_b == 0.0:
        return np.zeros_like(b)
    goal = rtol * norm_b
    x0 = precondition(b)
    r0 = -delta(x0)  # b − J x₀ = b − M x₀ − delta(x₀), M x₀ = b
    beta = np.linalg.norm(r0)
    if beta <= goal:
        return x0
    basis, preconditioned = [r0 / beta], []  # v_j and M⁻¹ v_j: x = x₀ + Σ y_j M⁻¹ v_j
    hess, rotations, g = [], [], [beta]
    while charge(len(preconditioned)):
        j = len(preconditioned)
        preconditioned.append(precondition(basis[j]))
        w = basis[j] + delta(preconditioned[j])
        column = np.zeros(j + 2)
        for i in range(j + 1):
            column[i] = basis[i] @ w
            w -= column[i] * basis[i]
        column[j + 1] = np.linalg.norm(w)
        basis.append(w / column[j + 1] if column[j + 1] > 0.0 else w)
        for i, (c, s) in enumerate(rotations):  # earlier rotations on the new column
            column[i], column[i + 1] = (
                c * column[i] + s * column[i + 1],
                c * column[i + 1] - s * column[i],
            )
        rho = np.hypot(column[j], column[j + 1])
        if rho == 0.0:
            return None
        c, s = column[j] / rho, column[j + 1] / rho
        rotations.append((c, s))
        column[j], column[j + 1] = rho, 0.0
        hess.append(column[: j + 1])
        g.append(-s * g[j])
        g[j] *= c
        if abs(g[j + 1]) <= 0.5 * goal:
            upper = np.zeros((j + 1, j + 1))
            for i, col in enumerate(hess):
                upper[: i + 1, i] = col
            y = sla.solve_triangular(upper, np.array(g[: j + 1]), check_finite=False)
            return x0 + y @ np.array(preconditioned)
    return None
