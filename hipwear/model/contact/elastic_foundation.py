"""Elastic-foundation (constrained-column) contact of a rigid head in a thin polyethylene layer
(docs/model.md, section 6).

The cup is a bed of independent columns of thickness t_c on a rigid back, each with the
constrained modulus K = (1 - nu) E / ((1 + nu)(1 - 2 nu)) (Bartel, Burstein, Toda & Edwards,
J Biomech Eng 107 (1985) 193-199; used for hip cups by Jin, Dowson & Fisher, Proc IMechE H 211
(1997), among others). The head (much stiffer, CoCr) is taken as rigid. With the head
centre displaced by the eccentricity e along the load direction u, the column at angle psi from u
is compressed by delta = e cos(psi) - cl (first order in e / r_h), so

    p(psi) = K (e cos psi - cl) / t_c   for cos psi > cl / e,  else 0,

i.e. p_max = K (e - cl) / t_c, cos psi_max = cl / e, and p = p_max (cos psi - cos psi_max) /
(1 - cos psi_max). Equilibrium over the sphere of radius r_c,

    |L| = 2 pi r_c^2 (K / t_c) [ e (1 - m^3) / 3 - cl (1 - m^2) / 2 ],   m = cl / e,

is a cubic in e, 2 e^3 - (3 cl + 6 G) e^2 + cl^3 = 0 with G = |L| t_c / (2 pi r_c^2 K), whose
root above cl + 2G is unique and lies below 1.5 cl + 3 G. It is solved for delta = e - cl (the
same cubic, shifted), since at small loads delta is a tiny difference of e and cl. Neglected: lateral coupling of the
columns, the head's elasticity, friction, and the second-order term of the compression.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ...errors import ContactRangeError
from .base import ContactModel, Patch, NO_CONTACT, constrained_modulus, equilibrium_exponent
from .registry import register_contact_model


@register_contact_model
class ElasticFoundation(ContactModel):
    name = "elastic_foundation"
    shape = "linear"  # compiled pressure shape of hipwear.model.kernels
    references: tuple[str, ...] = ("bartel1985",)
    description = "constrained-column elastic foundation, rigid head, linearised compression"

    def __init__(self, params, models=None) -> None:
        super().__init__(params, models)
        self.modulus = constrained_modulus(params.cup_youngs_modulus, params.cup_poisson_ratio)
        self.clearance = params.radial_clearance
        self.thickness = params.cup_thickness

    def compression(self, load: float) -> float:
        """delta = e - cl [m], the peak compression that carries `load` [N]: the root of
        2 d^3 + (3 cl - 6 G) d^2 - 12 G cl d - 6 G cl^2 = 0 (the equilibrium cubic in e, written for
        d = e - cl so that small loads lose nothing to the difference e - cl), which lies in
        [2 G, 3 G + 2 cl] (the cubic is negative at 2 G and 27 G^2 + 54 G cl + 28 cl^2 > 0 times cl at
        3 G + 2 cl, for every load); found to 4 eps relative. A compression that reaches the cup's
        thickness is outside the thin-layer model: ContactRangeError names the load and the modulus."""
        cl = self.clearance
        g = load * self.thickness / (2.0 * math.pi * self.cup_radius**2 * self.modulus)

        def f(d: float) -> float:
            return 2.0 * d**3 + (3.0 * cl - 6.0 * g) * d**2 - 12.0 * g * cl * d - 6.0 * g * cl**2

        lo, hi = 2.0 * g, 3.0 * g + 2.0 * cl
        if f(lo) >= 0.0:  # rounding puts the root at the bracket's end
            d = lo
        else:
            from scipy.optimize import brentq
            d = brentq(f, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=400)
        if d >= self.thickness:
            raise ContactRangeError(
                f"load = {load:g} N compresses the cup by {d:.4g} m, more than its thickness {self.thickness:g} m: "
                f"outside the elastic-foundation model (cup_youngs_modulus = {self.params.cup_youngs_modulus:g} Pa is "
                "too soft for this load)")
        return d

    def eccentricity(self, load: float) -> float:
        """Head-centre eccentricity e = cl + delta [m] that carries `load` [N]."""
        return self.clearance + self.compression(load)

    def patch(self, load: float) -> Patch:
        if load <= 0.0:
            return NO_CONTACT
        d = self.compression(load)
        e = self.clearance + d
        p_max = self.modulus * d / self.thickness
        psi_max = 2.0 * math.asin(math.sqrt(d / (2.0 * e)))   # cos psi_max = cl / e, without 1 - cl/e
        c = equilibrium_exponent(load, p_max, psi_max, self.cup_radius)
        return Patch(load, p_max, psi_max, c, e)

    def pressure(self, cos_psi: NDArray[np.float64], patch: Patch) -> NDArray[np.float64]:
        if patch.load <= 0.0:
            return np.zeros_like(cos_psi)
        cm = patch.cos_psi_max
        return np.where(cos_psi > cm, patch.p_max * (cos_psi - cm) / (1.0 - cm), 0.0)

    def validity(self) -> str:
        return "thin, conforming layers (contact width comparable to or larger than t_c); rigid head"
