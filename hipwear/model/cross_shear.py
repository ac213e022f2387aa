"""Cross-shear (CS) by the closed form of the principal molecular orientation.

With a fixed orthonormal tangent basis at a cup point P and the sliding velocity v = (v1, v2)
in it, accumulate over a cycle the symmetric tensor

    M = integral w v v^T / |v| dt        (w = 1 for CS_s, p for CS_f, f p for CS_r).

For an orientation mu (unit vector at angle alpha), the work along it is W_par = mu^T M mu and
across it W_perp = trace(M) - W_par. The principal molecular orientation minimises W_perp, so it
is the eigenvector of M's largest eigenvalue, and

    CS = lambda_min / (lambda_min + lambda_max) = lambda_min / trace(M)   in [0, 1/2]

(docs/model.md, section 9). M streams: it is summed step by step, three numbers per node.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def principal_values(m11: NDArray, m12: NDArray, m22: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Eigenvalues (lambda_min, lambda_max) and the PMO angle [rad] of 2x2 symmetric tensors."""
    half_tr = 0.5 * (m11 + m22)
    rad = np.hypot(0.5 * (m11 - m22), m12)
    angle = 0.5 * np.arctan2(2.0 * m12, m11 - m22)
    return half_tr - rad, half_tr + rad, angle


#: CS below this is rounding: lambda_min of a tensor of one sliding direction (a node touched at one
#: step, or sliding one way) is 0 up to a few ulp of trace(M), with a sign and size that depend on
#: the order of the sums. It is set to 0 exactly, so that ln(CS) never takes the log of noise and
#: every implementation (numpy, numba, the FMU's native runtime) gives the same CS there.
ROUNDING_FLOOR = 64 * float(np.finfo(float).eps)


def cross_shear(m11: NDArray, m12: NDArray, m22: NDArray) -> NDArray[np.float64]:
    """CS = lambda_min / trace(M) per node; 0 where M vanishes (no sliding) or where CS is below
    ROUNDING_FLOOR (one sliding direction)."""
    lmin, lmax, _ = principal_values(m11, m12, m22)
    tr = lmin + lmax
    out = np.zeros_like(tr)
    ok = tr > 0.0
    out[ok] = np.clip(lmin[ok] / tr[ok], 0.0, 0.5)
    out[out < ROUNDING_FLOOR] = 0.0
    return out


def cross_shear_bruteforce(v: NDArray[np.float64], weight_dt: NDArray[np.float64]) -> tuple[float, float]:
    """The paper's way, for checking: minimise W_perp(alpha) numerically for one point.

    Args:
        v: (n, 2) sliding velocity in the tangent basis [m/s] at n instants.
        weight_dt: (n,) w * dt at those instants.
    Returns:
        (CS, PMO angle in [0, pi) [rad]).
    """
    speed = np.hypot(v[:, 0], v[:, 1])
    ok = speed > 0
    v, speed, wdt = v[ok], speed[ok], weight_dt[ok]
    total = float(np.sum(wdt * speed))
    if total <= 0:
        return 0.0, 0.0

    def w_perp(alpha: float) -> float:
        cross = v[:, 0] * np.sin(alpha) - v[:, 1] * np.cos(alpha)
        return float(np.sum(wdt * cross * cross / speed))

    grid = np.linspace(0.0, np.pi, 181)
    k = int(np.argmin([w_perp(a) for a in grid]))
    step = grid[1] - grid[0]  # W_perp is pi-periodic: bracket across 0 and pi too
    from scipy.optimize import minimize_scalar
    res = minimize_scalar(w_perp, bounds=(grid[k] - step, grid[k] + step), method="bounded",
                          options={"xatol": 1e-12})
    return res.fun / total, float(res.x % np.pi)
