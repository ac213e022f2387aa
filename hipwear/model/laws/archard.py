"""Archard-type laws, h_rate = k_f p |v| (docs/model.md, section 9)."""
from __future__ import annotations

import numpy as np

from .base import MM3_PER_N_M, MPA, WearLaw, register_law

register_law(WearLaw(
    name="archard_constant", builtin=True, kind="archard",
    expression="k_f = 1.066e-6 mm^3/(N m)", units="m^3/(N m)",
    references=("maxian1996",),
    note="Maxian et al. took it from Streicher's 1991 pin-on-disk data.",
    factor=lambda x: np.full_like(x.cross_shear, 1.066e-6 * MM3_PER_N_M),
))

register_law(WearLaw(
    name="archard_roughness", builtin=True, kind="archard",
    expression="k_f = 8.68e-6 R_a + 1.51e-6 mm^3/(N m), R_a in um", units="m^3/(N m)",
    references=("raimondi2001",),
    note="Raimondi et al. fitted it to Wang's 1998 hip-simulator data.",
    factor=lambda x: np.full_like(x.cross_shear, (8.68e-6 * x.head_roughness_ra * 1e6 + 1.51e-6) * MM3_PER_N_M),
))

register_law(WearLaw(
    name="archard_cross_shear", builtin=True, kind="archard",
    expression="k_f = 3.28e-7 ln(CS) + 1.62e-6 mm^3/(N m)", units="m^3/(N m)",
    references=("kang2008",),
    factor=lambda x: np.maximum(3.28e-7 * np.log(x.cross_shear) + 1.62e-6, 0.0) * MM3_PER_N_M,
    cross_shear_range=(0.0071, 0.5),
    note="Multidirectional pin-on-plate tests at 1 MPa. "
         "k_f(CS) < 0 for CS < exp(-1.62/0.328) = 0.0072; factors there are set to 0. "
         "The paper clamps CS to >= 0.06 (cross_shear_min).",
))

register_law(WearLaw(
    name="archard_cross_shear_pressure", builtin=True, kind="archard",
    expression="k_f = exp(-13.1 + 0.19 ln(CS) - 0.29 p), p in MPa, k_f in mm^3/(N m)", units="m^3/(N m)",
    references=("kang2009", "mattei2012"),
    note="The form of Table 1 of Mattei et al.; their Eq. 10 misprints it (docs/model.md, misprints).",
    factor=lambda x: np.exp(-13.1 + 0.19 * np.log(x.cross_shear) - 0.29 * x.pressure_mean / MPA) * MM3_PER_N_M,
))
