"""Creep penetration of the polyethylene cup, reported apart from wear (an option).

Form: Findley's power-law creep compliance, J(t) = (1 / E)(1 + a (t / t_ref)^n) (W.N. Findley,
J.S. Lai, K. Onaran, Creep and Relaxation of Nonlinear Viscoelastic Materials, North-Holland 1976),
applied to each column of the elastic-foundation layer under its cycle-mean pressure, with time
counted in loading cycles (t_ref = 1e6 cycles):

    h_creep(P, N) = (t_c - h_wear(P)) (p_mean(P) / E_cup) a (N / 1e6)^n.

The creep strain beyond the elastic one grows fast at first and then slowly (bedding-in), and it
is not cumulative with the pressure history: the latest cycle's p_mean is used.

Defaults a = 0.04, n = 0.1 are illustrative, not a fit to a particular UHMWPE: in the default ISO
case they make creep 2-10 % of the penetration after 1 Mc across the six laws, around the 5 % that
Mattei et al. 2012 quote for creep (docs/model.md, section 11). Fit a and n to creep data of your material
(e.g. compressive creep tests at hip pressures) before drawing conclusions from creep.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

REFERENCE_CYCLES = 1e6


def creep_depth(pressure_mean: NDArray, wear_depth: NDArray, cycles: float, params) -> NDArray[np.float64]:
    """Creep penetration per node [m] after `cycles` real loading cycles."""
    if cycles <= 0:
        return np.zeros_like(pressure_mean)
    strain = pressure_mean / params.cup_youngs_modulus * params.creep_coefficient * \
        (cycles / REFERENCE_CYCLES) ** params.creep_exponent
    return np.clip(params.cup_thickness - wear_depth, 0.0, None) * strain
