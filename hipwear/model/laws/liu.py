"""Liu et al. 2011 laws, h_rate = k_c |v| while in contact (wear proportional to nominal contact
area times sliding distance; docs/model.md, section 9)."""
from __future__ import annotations

import numpy as np

from .base import LawInputs, WearLaw, register_law
from . import archard  # noqa: F401  (the pressure variant reuses Kang 2009)
from .base import get_law


def _liu_kc(x: LawInputs) -> np.ndarray:
    cs = x.cross_shear
    return np.where(cs <= 0.04, 32.0 * cs + 0.3, 1.9 * cs + 1.6) * 1e-9


register_law(WearLaw(
    name="liu_cross_shear", builtin=True, kind="liu",
    expression="k_c = (32 CS + 0.3)e-9 for CS <= 0.04; (1.9 CS + 1.6)e-9 for 0.04 < CS <= 0.5", units="1",
    references=("liu2011", "kang2008"),
    note="Liu et al. fitted k_c to Kang 2008's pin-on-plate data at 3.18 MPa.",
    factor=_liu_kc,
))


def _liu_kc_pressure(x: LawInputs) -> np.ndarray:
    return get_law("archard_cross_shear_pressure").factor(x) * x.pressure_mean


register_law(WearLaw(
    name="liu_cross_shear_pressure", builtin=True, kind="liu",
    expression="k_c = k_f(CS, p_mean) * p_mean with k_f of Kang 2009", units="1",
    references=("mattei2012", "kang2009"),
    note="Mattei et al. discuss k_c(CS, p) = k_f(CS, p) p; k_f is Kang 2009's.",
    factor=_liu_kc_pressure,
))


def _liu_as_archard(x: LawInputs) -> np.ndarray:
    return _liu_kc(x) / LIU_TEST_PRESSURE_PA


#: Nominal contact pressure of the pin-on-plate tests behind Liu's k_c(CS) [Pa] (Liu et al. 2011).
LIU_TEST_PRESSURE_PA = 3.18e6

register_law(WearLaw(
    name="archard_cross_shear_linear", kind="archard",
    expression="k_f = k_c(CS) / 3.18 MPa with Liu's piecewise-linear k_c(CS)", units="m^3/(N m)",
    references=("liu2011", "kang2008"),
    factor=_liu_as_archard,
    note="Liu's linear fit of Kang 2008's data in Archard form, for study 6 (two fits of the same data); "
         "not a built-in of the FMU",
))
