"""Contact models: the pressure field of the head on the cup for a given load.

Every built-in model is axisymmetric about the load direction u = L/|L| (frictionless contact,
so the reaction passes through the head centre; docs/model.md, section 6): the pressure at a cup
point P depends only on the angle psi between u and the radius through P. A model returns a
`Patch` (p_max, psi_max, shape exponent c, head-centre eccentricity) for a load magnitude and
evaluates the pressure from cos(psi) on the mesh.

Equilibrium of the continuum profile p = p_max [1 - (sin psi / sin psi_max)^2]^c over a sphere
of radius r_c gives, exactly,

    |L| = pi r_c^2 p_max sin^2(psi_max) / (c + 1)                                   (1)

(substitute s = sin psi in the integral of p cos psi dA), so c follows from p_max and psi_max.

Rim: pressure is evaluated only on the cup's mesh. Where the patch reaches the rim, the rim rule of
hipwear.model.step.rim_rule applies: with rim_pressure = "rescale" (the default) the pressure on the
cup is scaled so that it carries the whole load along its direction; with "drop" the part beyond
the rim is lost and the resultant falls short. Either way the accumulator reports the load the cut
patch lacked (edge loading).
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from ...citations import reference


@dataclass(frozen=True)
class Patch:
    """Contact patch for one load magnitude.

    Attributes:
        load: load magnitude |L| [N].
        p_max: peak contact pressure [Pa].
        psi_max: contact semi-angle at the head centre [rad].
        exponent: shape exponent c of the fitted law [-].
        eccentricity: distance of the head centre from the cup centre along u [m].
        extrapolated: True where a tabulated model was used beyond its table.
    """

    load: float
    p_max: float
    psi_max: float
    exponent: float
    eccentricity: float
    extrapolated: bool = False

    @property
    def cos_psi_max(self) -> float:
        return math.cos(self.psi_max)


NO_CONTACT = Patch(0.0, 0.0, 0.0, 1.0, 0.0)


def equilibrium_exponent(load: float, p_max: float, psi_max: float, cup_radius: float) -> float:
    """The exponent c of the fitted law that satisfies equilibrium (1) exactly [-]."""
    return math.pi * cup_radius**2 * p_max * math.sin(psi_max) ** 2 / load - 1.0


def power_law_pressure(cos_psi: NDArray[np.float64], patch: Patch) -> NDArray[np.float64]:
    """p = p_max [1 - (sin psi / sin psi_max)^2]^c inside the patch, 0 outside [Pa]."""
    if patch.load <= 0.0:
        return np.zeros_like(cos_psi)
    s2max = math.sin(patch.psi_max) ** 2
    base = 1.0 - (1.0 - cos_psi * cos_psi) / s2max
    inside = (cos_psi > patch.cos_psi_max) & (base > 0.0)
    out = np.zeros_like(cos_psi)
    out[inside] = patch.p_max * base[inside] ** patch.exponent
    return out


class ContactModel(ABC):
    """A registered contact model. Subclasses set name, references (keys of hipwear.citations) and
    description."""

    name: ClassVar[str]
    references: tuple[str, ...]
    description: ClassVar[str]
    #: "power" (the fitted law's form) or "linear" (elastic foundation): lets the compiled kernel
    #: evaluate the pressure; None for models with other shapes (numpy path only).
    shape: ClassVar[str | None] = None
    #: True for a model whose pressure is a nodal field on the mesh (it sees the worn surface and
    #: implements `solve_field`); False for the axisymmetric models of `patch` and `pressure`.
    field: ClassVar[bool] = False

    def __init__(self, params, models=None) -> None:
        """params: hipwear.model.parameters.Parameters; models: the models/ folder to read data from
        (default: the package's, see hipwear.io.data)."""
        self.params = params
        self.models = models
        self.cup_radius = params.cup_radius

    @property
    def citation(self) -> str:
        """The model's full references, one line."""
        return "; ".join(reference(k).text for k in self.references)

    def solve_field(self, load: NDArray[np.float64], mesh, depth: NDArray[np.float64],
                    guess: NDArray[np.float64] | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A field model's nodal pressure [Pa] and head-centre vector [m] carrying the load vector [N]
        on the mesh with the wear depth `depth` [m] (only where `field` is True)."""
        raise NotImplementedError(f"contact model {self.name!r} is not a field model")

    @abstractmethod
    def patch(self, load: float) -> Patch:
        """Contact patch for a load magnitude |L| [N] >= 0."""

    def pressure(self, cos_psi: NDArray[np.float64], patch: Patch) -> NDArray[np.float64]:
        """Pressure [Pa] at points whose radius makes angle psi with the load direction."""
        return power_law_pressure(cos_psi, patch)

    def validity(self) -> str:
        """Where the model holds, in words."""
        return "all loads"


def constrained_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """Constrained (oedometric) modulus K = (1 - nu) E / ((1 + nu)(1 - 2 nu)) [Pa]."""
    nu = poisson_ratio
    return (1.0 - nu) * youngs_modulus / ((1.0 + nu) * (1.0 - 2.0 * nu))
