"""The per-step hot path: one fused pass over the cup nodes.

Two implementations give the same numbers (tested to 1e-12 relative): `numpy_rates` (plain,
vectorised numpy, always available) and `numba_integrate` (the same arithmetic in one compiled
loop, used when numba is installed; `backend="numpy"` in WearAccumulator forces the former).

Per node, with the step matrix Y of `kinematics.step_matrix`: cos psi, v1, v2 = basis @ Y; the
pressure p from the contact shape (0: power law p_max [1 - (1 - cos^2 psi)/sin^2 psi_max]^c,
1: linear p_max (cos psi - cos psi_max) / (1 - cos psi_max)); |v|; the weight w of M (0: 1 in
contact or always for the relative definition, 1: p, 2: f p); and the integrands
A' = p |v|, S' = [p > 0] |v|, P' = p, M' = w v v^T / |v|.
"""
from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray

SHAPE_POWER, SHAPE_LINEAR = 0, 1
WEIGHT_SIMPLIFIED, WEIGHT_PRESSURE, WEIGHT_FRICTION = 0, 1, 2


def step_columns(basis: NDArray, y: NDArray) -> NDArray:
    """(N, 3) [cos psi, v . t1, v . t2] = basis (N, 9) @ Y (9, 3), summed term by term in index order:
    the compiled kernels' order (numba here, the FMU's native runtime in C), so that every
    implementation rounds alike. A BLAS product may reorder or fuse the sums, and the cross-shear of
    a node that slid one way only is the rounding noise of its tensor M: ln(CS) would differ."""
    b = basis
    out = np.empty((b.shape[0], 3))
    out[:, 0] = b[:, 0] * y[0, 0] + b[:, 1] * y[1, 0] + b[:, 2] * y[2, 0]
    for j in (1, 2):
        col = b[:, 3] * y[3, j]
        for k in range(4, 9):
            col += b[:, k] * y[k, j]
        out[:, j] = col
    return out


def numpy_rates(cols: NDArray, pressure: NDArray, weighting: int, relative: bool,
                friction: float) -> tuple[NDArray, NDArray]:
    """Integrand rates (6, N) [A', S', P', M11', M12', M22'] and the contact mask, from
    cols = basis @ Y (N, 3) and the nodal pressure [Pa]."""
    v1 = cols[:, 1]
    v2 = cols[:, 2]
    p = pressure
    contact = p > 0.0
    speed = np.sqrt(v1 * v1 + v2 * v2)
    if weighting == WEIGHT_SIMPLIFIED:
        w = np.ones_like(p) if relative else contact.astype(float)
    elif weighting == WEIGHT_PRESSURE:
        w = p
    else:
        w = friction * p
    inv = np.divide(w, speed, out=np.zeros_like(speed), where=speed > 0.0)
    rates = np.empty((6, p.size))
    np.multiply(p, speed, out=rates[0])
    np.multiply(contact, speed, out=rates[1])
    rates[2] = p
    iv1 = inv * v1
    np.multiply(iv1, v1, out=rates[3])
    np.multiply(iv1, v2, out=rates[4])
    np.multiply(inv * v2, v2, out=rates[5])
    return rates, contact


def _numba_integrate_py(basis, y, shape, p_max, cos_max, s2max, exponent, loaded, weighting, relative, friction,
                        h, area, normal, integrals, touched, carried):
    """Add h * rates to integrals in place; return the contact area [m^2]; carried[:] = the
    resultant of the pressure [N]. Compiled by numba (same arithmetic as numpy_rates)."""
    n = basis.shape[0]
    total_area = 0.0
    cx = 0.0
    cy = 0.0
    cz = 0.0
    for i in range(n):
        c = basis[i, 0] * y[0, 0] + basis[i, 1] * y[1, 0] + basis[i, 2] * y[2, 0]
        inside = loaded and c > cos_max
        if not inside and not relative:
            continue
        v1 = basis[i, 3] * y[3, 1]
        v2 = basis[i, 3] * y[3, 2]
        for k in range(4, 9):   # the order of step_columns
            v1 += basis[i, k] * y[k, 1]
            v2 += basis[i, k] * y[k, 2]
        p = 0.0
        if inside:
            if shape == 0:
                base = 1.0 - (1.0 - c * c) / s2max
                if base > 0.0:
                    p = p_max * base ** exponent
            else:
                p = p_max * (c - cos_max) / (1.0 - cos_max)
        in_contact = p > 0.0
        speed = np.sqrt(v1 * v1 + v2 * v2)
        if weighting == 0:
            w = 1.0 if (relative or in_contact) else 0.0
        elif weighting == 1:
            w = p
        else:
            w = friction * p
        inv = w / speed if speed > 0.0 else 0.0
        integrals[0, i] += h * (p * speed)
        if in_contact:
            integrals[1, i] += h * speed
            touched[i] = True
            total_area += area[i]
            cx += p * area[i] * normal[i, 0]
            cy += p * area[i] * normal[i, 1]
            cz += p * area[i] * normal[i, 2]
        integrals[2, i] += h * p
        iv1 = inv * v1
        integrals[3, i] += h * (iv1 * v1)
        integrals[4, i] += h * (iv1 * v2)
        integrals[5, i] += h * (inv * v2 * v2)
    carried[0] = cx
    carried[1] = cy
    carried[2] = cz
    return total_area


@functools.cache
def load_numba_integrate():
    """The compiled kernel, or None without numba. numba compiles it once and caches the machine
    code on disk (numba's cache=True: __pycache__ beside this file, or numba's user-wide cache
    folder where that is not writable, or NUMBA_CACHE_DIR), so only a machine's first process
    pays the compilation (about 1.5 s)."""
    try:
        import numba
    except ImportError:
        return None
    return numba.njit(cache=True, nogil=True)(_numba_integrate_py)
