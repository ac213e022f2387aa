"""Hertz contact of a sphere in a conforming spherical seat, for reference.

Effective radius R = r_h r_c / (r_c - r_h), effective modulus 1/E* = (1 - nu_c^2)/E_c +
(1 - nu_h^2)/E_h, contact radius a = (3 |L| R / (4 E*))^(1/3), peak pressure
p_0 = 3 |L| / (2 pi a^2), p = p_0 sqrt(1 - rho^2 / a^2) (K.L. Johnson, Contact Mechanics, CUP
1985, section 4.2). Mapped on the cup with rho = r_c sin psi, this is the fitted law with c = 1/2
and sin psi_max = a / r_c, and it satisfies equilibrium (1) of `contact.base` exactly.
Hertz assumes a << R and a << r_h: it is poor for conformal soft-on-hard hips (docs/model.md,
section 6). Loads for which a would exceed the cup radius raise ContactRangeError.
"""
from __future__ import annotations

import math

from ...errors import ContactRangeError
from .base import ContactModel, Patch, NO_CONTACT
from .registry import register_contact_model


@register_contact_model
class Hertz(ContactModel):
    name = "hertz"
    shape = "power"  # compiled pressure shape of hipwear.model.kernels
    references: tuple[str, ...] = ("johnson1985",)  # section 4.2
    description = "Hertz, conforming sphere in spherical seat (reference only)"

    def __init__(self, params, models=None) -> None:
        super().__init__(params, models)
        rh, rc = params.head_radius, params.cup_radius
        self.effective_radius = rh * rc / (rc - rh)
        self.effective_modulus = 1.0 / ((1 - params.cup_poisson_ratio**2) / params.cup_youngs_modulus
                                        + (1 - params.head_poisson_ratio**2) / params.head_youngs_modulus)
        # a = r_c at this load [N]
        self.load_limit = 4.0 * self.effective_modulus * self.cup_radius**3 / (3.0 * self.effective_radius)

    def patch(self, load: float) -> Patch:
        if load <= 0.0:
            return NO_CONTACT
        a = (3.0 * load * self.effective_radius / (4.0 * self.effective_modulus)) ** (1.0 / 3.0)
        if a >= self.cup_radius:
            raise ContactRangeError(
                f"load = {load:g} N is invalid for contact_model 'hertz': valid is (0, {self.load_limit:.4g}) N "
                f"for this implant (the Hertz contact radius {a:.4g} m would exceed the cup radius "
                f"{self.cup_radius:.4g} m)")
        p0 = 3.0 * load / (2.0 * math.pi * a * a)
        delta = a * a / self.effective_radius
        return Patch(load, p0, math.asin(a / self.cup_radius), 0.5, self.params.radial_clearance + delta)

    def validity(self) -> str:
        return f"contact radius much smaller than r_h; undefined above {self.load_limit:.4g} N for this implant"
