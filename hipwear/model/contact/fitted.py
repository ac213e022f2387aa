"""The paper's fitted contact law, p(psi) = p_max [1 - (sin psi / sin psi_max)^2]^c, from a table.

Mattei, Di Puccio & Ciulli (2012) fitted this law to an axisymmetric FE model for loads 0 to
3000 N in 100 N steps (docs/model.md, section 6). A calibration table (`CalibrationTable`: rows of
load [N], p_max [Pa], psi_max [rad], c [-], and metadata naming the implant it was made for) is
data; hipwear.io.calibration_tables reads it from models/contact/*.csv. Between rows, p_max and
psi_max are interpolated as power laws of the load (linear in log-log, exact for the power-law
scaling of thin-layer and Hertz contact), and c is recomputed from equilibrium (1) of
`contact.base`, so the continuum resultant equals the load exactly at every load. Below the first
non-zero row the first two rows' power laws extend to zero load. Above the last row the last two
rows' power laws extrapolate: the Patch is marked `extrapolated`, and the accumulator warns (and
counts the time spent there).

The model 'fitted' asks the registry's calibration source (hipwear.io.calibration_tables) for the
table made for the implant of the parameters (head_radius, radial_clearance, cup_thickness, cup
and head elastic constants, matched to 1e-9 relative); a parameter set without one gets an error
naming the mismatch. A CSV path given as contact_model is read the same way and must match the
implant too.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ...citations import collect
from ...errors import CalibrationError, ParameterError
from .base import ContactModel, Patch, NO_CONTACT, equilibrium_exponent
from .registry import calibration_table, register_contact_model

#: Implant parameters a calibration is specific to.
IMPLANT_KEYS = ("head_radius", "radial_clearance", "cup_thickness", "cup_youngs_modulus",
                "cup_poisson_ratio", "head_youngs_modulus", "head_poisson_ratio")


@dataclass(frozen=True)
class CalibrationTable:
    """A calibration of the fitted law as data: per row the load [N], p_max [Pa], psi_max [rad] and,
    where tabulated, c [-]; the table's metadata (implant, method, references) and its origin (the
    file it came from, for messages)."""

    load: NDArray[np.float64]
    p_max: NDArray[np.float64]
    psi_max: NDArray[np.float64]
    c: NDArray[np.float64] | None = None
    meta: dict = field(default_factory=dict)
    references: tuple[str, ...] = ()
    origin: str = "calibration table"


def implant_mismatch(meta: dict[str, str], params) -> str | None:
    """None if the table's implant metadata matches `params`, else a description."""
    for key in IMPLANT_KEYS:
        if key not in meta:
            return f"the table does not state {key}"
        try:
            v = float(meta[key])
        except ValueError:
            return f"the table's {key} is not a number ({meta[key]!r})"
        p = getattr(params, key)
        if not math.isclose(v, p, rel_tol=1e-9, abs_tol=0.0):
            return f"it was made for {key} = {v:g}, the parameters have {p:g}"
    return None


def check_physical(origin: str, load, p_max, psi_max, cup_radius: float) -> None:
    """Refuse a calibration whose rows cannot be a contact: psi_max at most 90 deg, and the exponent c
    that equilibrium gives at least 0 (c < 0 is a pressure that grows without bound towards the
    patch's edge, as a cup far stiffer than the head makes: p_max and wear would be wrong by
    orders of magnitude)."""
    for f, p, s in zip(load, p_max, psi_max):
        if not (math.isfinite(p) and math.isfinite(s) and 0 < s <= math.pi / 2 + 1e-12):
            raise CalibrationError(f"{origin}: the row at load {f:g} N has psi_max = {s!r} rad: valid is (0, pi/2]")
        c = equilibrium_exponent(float(f), float(p), float(s), cup_radius)
        if c < 0.0:
            raise CalibrationError(f"{origin}: the row at load {f:g} N gives the shape exponent c = {c:.4g} < 0 "
                                   f"(p_max = {p:.4g} Pa, psi_max = {s:.4g} rad): no contact pressure has that "
                                   "shape; a cup this stiff is outside the fitted law's range")


@register_contact_model
class FittedTable(ContactModel):
    name = "fitted"
    shape = "power"  # compiled pressure shape of hipwear.model.kernels
    references: tuple[str, ...] = ("mattei2012",)  # the fitted law; the table adds its own
    description = "paper's fitted law p_max [1 - (sin psi / sin psi_max)^2]^c from a calibration table"

    def __init__(self, params, models=None, table=None) -> None:
        """table: a CalibrationTable, the path of a calibration CSV, or None (the one found for the
        implant); files are read by the registry's calibration source."""
        super().__init__(params, models)
        if isinstance(table, CalibrationTable):
            tab = table
        else:
            tab = calibration_table(params, models, None if table is None else str(table))
        self.path = tab.origin
        why = implant_mismatch(tab.meta, params)
        if why is not None:
            raise ParameterError("contact_model", tab.origin, f"a calibration for this implant ({why})")
        self.meta = tab.meta
        load, p_max, psi = (np.asarray(a, dtype=float) for a in (tab.load, tab.p_max, tab.psi_max))
        keep = load > 0.0
        if keep.sum() < 2 or np.any(np.diff(load) <= 0) or np.any(p_max[keep] <= 0) or np.any(psi[keep] <= 0):
            raise CalibrationError(f"{tab.origin}: needs >= 2 rows with load > 0, loads increasing, "
                                   "p_max and psi_max > 0")
        check_physical(tab.origin, load[keep], p_max[keep], psi[keep], params.cup_radius)
        self.table = tab
        self.load = load[keep]
        # math.log, element by element: the C library's logarithm, as the native runtime takes it
        self._ln_load = np.array([math.log(x) for x in self.load])
        self._ln_p = np.array([math.log(x) for x in p_max[keep]])
        self._ln_psi = np.array([math.log(x) for x in psi[keep]])
        self.c_table = np.asarray(tab.c, dtype=float)[keep] if tab.c is not None else None
        self.references = tuple(collect(FittedTable.references, tab.references))

    @property
    def load_range(self) -> tuple[float, float]:
        return 0.0, float(self.load[-1])

    def _loglog(self, x: float, ln_y: np.ndarray) -> float:
        lx = math.log(x)
        xs = self._ln_load
        if lx <= xs[0]:
            k = 0
        elif lx >= xs[-1]:
            k = len(xs) - 2
        else:
            k = int(np.searchsorted(xs, lx) - 1)
        slope = (ln_y[k + 1] - ln_y[k]) / (xs[k + 1] - xs[k])
        return math.exp(ln_y[k] + slope * (lx - xs[k]))

    def patch(self, load: float) -> Patch:
        if load <= 0.0:
            return NO_CONTACT
        p_max = self._loglog(load, self._ln_p)
        psi_max = min(self._loglog(load, self._ln_psi), math.pi / 2)
        c = equilibrium_exponent(load, p_max, psi_max, self.cup_radius)
        ecc = self.params.radial_clearance / max(math.cos(psi_max), 1e-12)
        return Patch(load, p_max, psi_max, c, ecc, extrapolated=load > self.load[-1] * (1 + 1e-12))

    def validity(self) -> str:
        return f"loads up to {self.load[-1]:g} N (the table); power-law extrapolation above, with a warning"
