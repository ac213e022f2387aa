"""Elastic foundation on the mesh with the worn surface: the contact for long-term wear (docs/model.md, section 6).

The cup is the constrained-column layer of `elastic_foundation` (modulus K, rigid back, rigid
head), but solved node by node on the cup mesh, with each node's wear (and creep) depth h_i added
to its gap and taken off its column thickness. The head centre sits at the vector e (not assumed
to lie on the load line), and the column at node i (outward unit radius n_i) is compressed by

    delta_i = e . n_i - cl - h_i,        p_i = K max(delta_i, 0) / (t_c - h_i).

e follows from full 3D equilibrium, sum_i p_i A_i n_i = L, by semi-smooth Newton iterations
(Jacobian sum over nodes in contact of K A_i n_i n_i^T / (t_c - h_i)), warm-started from the
previous step's e. Worn, the surface conforms: the pressure spreads and the peak falls.

Neglected: the layer's lateral coupling (as in every elastic-foundation model), the head's
elasticity, friction, large deformation, and the change of the sliding geometry with wear. Where
the contact reaches the rim, equilibrium is kept on the cup's nodes alone, so the load the rim
takes shows as pressure on the outermost band of nodes; `rim_load` reports that band's share.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from ...errors import ContactRangeError
from ..limits import FIELD_SOLVE_ITERATIONS
from .base import ContactModel, Patch, constrained_modulus
from .elastic_foundation import ElasticFoundation
from .registry import register_contact_model


@register_contact_model
class WornElasticFoundation(ContactModel):
    name = "worn_elastic_foundation"
    references: tuple[str, ...] = ("bartel1985",)  # the elastic foundation, here on the worn surface
    description = "elastic foundation solved on the mesh with the wear depth in the gap, full 3D equilibrium"
    field: ClassVar[bool] = True  # a nodal pressure field, not a function of the angle to the load

    def __init__(self, params, models=None) -> None:
        super().__init__(params, models)
        self.modulus = constrained_modulus(params.cup_youngs_modulus, params.cup_poisson_ratio)
        self.clearance = params.radial_clearance
        self.thickness = params.cup_thickness
        self._axisymmetric = ElasticFoundation(params, models)

    def patch(self, load: float) -> Patch:
        """The unworn, axisymmetric patch (for initial guesses and probes)."""
        return self._axisymmetric.patch(load)

    def pressure(self, cos_psi, patch):
        return self._axisymmetric.pressure(cos_psi, patch)

    def solve_field(self, load: NDArray, mesh, depth: NDArray, guess: NDArray | None = None,
                    tol: float = 1e-11, max_iter: int = FIELD_SOLVE_ITERATIONS) -> tuple[NDArray, NDArray]:
        """Nodal pressure [Pa] and head-centre vector e [m] carrying the load vector [N]. Every sum
        runs node by node in index order and the 3 x 3 step is solved by solve3: the native
        runtime (fmu_src/native/contact.c) does the same, to the last bit."""
        f = math.sqrt(float(load[0]) ** 2 + float(load[1]) ** 2 + float(load[2]) ** 2)
        if f <= 0.0:
            return np.zeros(mesh.size), np.zeros(3) if guess is None else guess
        thick = self.thickness - depth
        if np.any(thick <= 0.0):
            raise ContactRangeError(f"wear depth {float(depth.max()):.4g} m has reached the cup thickness "
                                    f"{self.thickness:g} m: the cup is worn through")
        pole = mesh.frame[:, 2]
        cosang = (float(load[0]) * pole[0] + float(load[1]) * pole[1] + float(load[2]) * pole[2]) / f
        angle = math.acos(max(-1.0, min(1.0, cosang)))
        if angle >= mesh.coverage:
            raise ContactRangeError(f"load {f:g} N points {math.degrees(angle):.1f} deg from the cup pole, beyond the "
                                    f"rim ({math.degrees(mesh.coverage):.1f} deg): no contact on the cup can carry it "
                                    "(the head would leave the cup)")
        k_a = self.modulus * mesh.area / thick
        normal = mesh.normal
        e = guess.copy() if guess is not None else self._axisymmetric.eccentricity(f) * (load / f)
        for _ in range(max_iter):
            delta = _cosines(normal, e) - self.clearance - depth
            active = delta > 0.0
            if not active.any():  # not yet touching: move the head towards the load
                e = e + 0.5 * self.clearance * (load / f)
                continue
            w = k_a[active]
            na = normal[active]
            wd = w * delta[active]
            r = [_ordered_sum(wd * na[:, k]) - float(load[k]) for k in range(3)]
            if math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) <= tol * f:
                break
            jac = [_ordered_sum((na[:, k] * w) * na[:, j]) for k in range(3) for j in range(3)]
            step = solve3(jac, r)
            if step is None:   # one or two nodes in contact (a coarse mesh): the least-squares step
                step = lstsq3(jac, r)
            e = np.array([e[0] - step[0], e[1] - step[1], e[2] - step[2]])
        else:
            raise ContactRangeError(f"worn elastic foundation: no equilibrium for load {f:g} N after {max_iter} "
                                    "iterations")
        delta = _cosines(normal, e) - self.clearance - depth
        p = np.where(delta > 0.0, self.modulus * delta / thick, 0.0)
        return p, e

    def validity(self) -> str:
        return "thin conforming layers; wear depth below the cup thickness"


def _cosines(normal: NDArray, e) -> NDArray:
    return normal[:, 0] * float(e[0]) + normal[:, 1] * float(e[1]) + normal[:, 2] * float(e[2])


def _ordered_sum(x: NDArray) -> float:
    """The sum in index order (numpy.cumsum adds one by one; numpy.sum and BLAS pair or fuse)."""
    return float(np.cumsum(x)[-1]) if x.size else 0.0


def solve3(a: list[float], b: list[float]) -> list[float] | None:
    """x with A x = b for a row-major 3 x 3 A, Gaussian elimination with partial pivoting (as
    LAPACK's gesv); None if a pivot is exactly 0. fmu_src/native/contact.c's solve3 is the same."""
    m = list(a)
    r = list(b)
    for k in range(3):
        piv = k
        for i in range(k + 1, 3):
            if abs(m[i * 3 + k]) > abs(m[piv * 3 + k]):
                piv = i
        if m[piv * 3 + k] == 0.0:
            return None
        if piv != k:
            for j in range(3):
                m[k * 3 + j], m[piv * 3 + j] = m[piv * 3 + j], m[k * 3 + j]
            r[k], r[piv] = r[piv], r[k]
        for i in range(k + 1, 3):
            f = m[i * 3 + k] / m[k * 3 + k]
            for j in range(k, 3):
                m[i * 3 + j] -= f * m[k * 3 + j]
            r[i] -= f * r[k]
    x = [0.0, 0.0, 0.0]
    for i in (2, 1, 0):
        s = r[i]
        for j in range(i + 1, 3):
            s -= m[i * 3 + j] * x[j]
        x[i] = s / m[i * 3 + i]
    return x


def lstsq3(a: list[float], b: list[float]) -> list[float]:
    """The minimum-norm least-squares solution of a symmetric, rank-deficient 3 x 3 system, by Jacobi
    rotations (eigenvalues below 3 eps of the largest dropped, as numpy.linalg.lstsq's rcond).
    fmu_src/native/contact.c's lstsq3 is the same."""
    m = list(a)
    v = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    for _ in range(50):
        if abs(m[1]) + abs(m[2]) + abs(m[5]) < 1e-300:
            break
        for p, q in ((0, 1), (0, 2), (1, 2)):
            apq = m[p * 3 + q]
            if apq == 0.0:
                continue
            th = (m[q * 3 + q] - m[p * 3 + p]) / (2 * apq)
            t = (1.0 if th >= 0 else -1.0) / (abs(th) + math.sqrt(th * th + 1))
            cs = 1 / math.sqrt(t * t + 1)
            sn = t * cs
            for k in range(3):
                mkp, mkq = m[k * 3 + p], m[k * 3 + q]
                m[k * 3 + p] = cs * mkp - sn * mkq
                m[k * 3 + q] = sn * mkp + cs * mkq
            for k in range(3):
                mpk, mqk = m[p * 3 + k], m[q * 3 + k]
                m[p * 3 + k] = cs * mpk - sn * mqk
                m[q * 3 + k] = sn * mpk + cs * mqk
            for k in range(3):
                vkp, vkq = v[k * 3 + p], v[k * 3 + q]
                v[k * 3 + p] = cs * vkp - sn * vkq
                v[k * 3 + q] = sn * vkp + cs * vkq
    lmax = max(abs(m[0]), abs(m[4]), abs(m[8]))
    cut = lmax * 3 * 2.220446049250313e-16
    x = [0.0, 0.0, 0.0]
    for j in range(3):
        lam = m[j * 3 + j]
        if abs(lam) <= cut:
            continue
        c = (v[0 * 3 + j] * b[0] + v[1 * 3 + j] * b[1] + v[2 * 3 + j] * b[2]) / lam
        for k in range(3):
            x[k] += c * v[k * 3 + j]
    return x
