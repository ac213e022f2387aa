"""Wear laws, registered by name (docs/model.md, section 9).

The six built-ins, in the paper's order, are those registered with `builtin=True`: archard_constant,
archard_roughness, archard_cross_shear, archard_cross_shear_pressure, liu_cross_shear,
liu_cross_shear_pressure; every run and HipWear.fmu report them. A seventh,
archard_cross_shear_linear, is registered for study 6 only. `register_law(WearLaw(...))` adds one
(a function of CS and p_mean); a law added to hipwear itself with `builtin=True` reaches the FMU
outputs and the sweep columns with no other change."""
from .base import MM3_PER_N_M, MPA, LawInputs, WearLaw, get_law, law_names, register_law, unregister_law
from . import archard, liu  # noqa: F401  (register the built-ins)

#: the built-in laws, in registration order (the paper's)
BUILTIN_LAWS: tuple[str, ...] = tuple(n for n in law_names() if get_law(n).builtin)

__all__ = ["MM3_PER_N_M", "MPA", "LawInputs", "WearLaw", "get_law", "law_names", "register_law", "unregister_law",
           "BUILTIN_LAWS"]
