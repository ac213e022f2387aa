"""Contact models (registered by name): 'fitted' (the paper's law from a calibration table),
'elastic_foundation' (constrained column) and 'hertz' (reference)."""
from .base import ContactModel, Patch, NO_CONTACT, equilibrium_exponent, power_law_pressure, constrained_modulus
from .registry import register_contact_model, contact_model_names, make_contact_model
from . import elastic_foundation, hertz, fitted, worn  # noqa: F401  (register the built-ins)
from .elastic_foundation import ElasticFoundation
from .hertz import Hertz
from .fitted import FittedTable
from .worn import WornElasticFoundation

__all__ = ["ContactModel", "Patch", "NO_CONTACT", "equilibrium_exponent", "power_law_pressure",
           "constrained_modulus", "register_contact_model", "contact_model_names", "make_contact_model",
           "ElasticFoundation", "Hertz", "FittedTable", "WornElasticFoundation"]
