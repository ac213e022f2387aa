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


from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from ...errors import ContactRangeError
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
                    tol: float = 1e-11, max_iter: int = 60) -> tuple[NDArray, NDArray]:
        """Nodal pressure [Pa] and head-centre vector e [m] carrying the load vector [N]."""
        f = float(np.linalg.norm(load))
        if f <= 0.0:
            return np.zeros(mesh.size), np.zeros(3) if guess is None else guess
        thick = self.thickness - depth
        if np.any(thick <= 0.0):
            raise ContactRangeError(f"wear depth {float(depth.max()):.4g} m has reached the cup thickness "
                                    f"{self.thickness:g} m: the cup is worn through")
        pole = mesh.frame[:, 2]
        angle = float(np.arccos(np.clip(load @ pole / f, -1.0, 1.0)))
        if angle >= mesh.coverage:
            raise ContactRangeError(f"load {f:g} N points {np.degrees(angle):.1f} deg from the cup pole, beyond the "
                                    f"rim ({np.degrees(mesh.coverage):.1f} deg): no contact on the cup can carry it "
                                    "(the head would leave the cup)")
        k_a = self.modulus * mesh.area / thick
        normal = mesh.normal
        e = guess.copy() if guess is not None else self._axisymmetric.eccentricity(f) * (load / f)
        for _ in range(max_iter):
            delta = normal @ e - self.clearance - depth
            active = delta > 0.0
            if not active.any():  # not yet touching: move the head towards the load
                e = e + 0.5 * self.clearance * (load / f)
                continue
            w = k_a[active]
            na = normal[active]
            force = (w * delta[active]) @ na
            r = force - load
            if np.linalg.norm(r) <= tol * f:
                break
            jac = (na * w[:, None]).T @ na
            try:
                step = np.linalg.solve(jac, r)
            except np.linalg.LinAlgError:   # one or two nodes in contact (a coarse mesh): least-squares step
                step = np.linalg.lstsq(jac, r, rcond=None)[0]
            e = e - step
        else:
            raise ContactRangeError(f"worn elastic foundation: no equilibrium for load {f:g} N after {max_iter} "
                                    "iterations")
        delta = normal @ e - self.clearance - depth
        p = np.where(delta > 0.0, self.modulus * delta / thick, 0.0)
        return p, e

    def validity(self) -> str:
        return "thin conforming layers; wear depth below the cup thickness"
