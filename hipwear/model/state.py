"""The accumulator's state as plain dataclasses (docs/model.md, section 9): what one step means
(StepPlan, StepRates), the running cycle (CycleIntegrals), what persists across cycles (RunState),
the last step's contact (StepState) and a completed cycle's maps (CycleResult); and `Setup`, what a
run fixes at its start. hipwear.model.step and hipwear.model.cycle are functions over these;
hipwear.model.accumulator.WearAccumulator calls them in order. The FMU's native runtime mirrors
them in fmu_src/native (hw_state.h)."""
from __future__ import annotations

import math

from dataclasses import dataclass, field
from dataclasses import fields as dc_fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import StateFormatError
from .contact import ContactModel, Patch
from .laws import WearLaw
from .mesh import CupMesh
from .parameters import Parameters


@dataclass(frozen=True)
class Setup:
    """What a run fixes at its start: the parameters, mesh, contact model and laws, the real cycles
    one simulated cycle stands for, the geometry law's index, the cup pole, the kernel's codes for the
    cross-shear weighting and the pressure shape, the compiled kernel (None: numpy), and the nodes
    of the outermost band (where a field model's rim load is read)."""

    params: Parameters
    mesh: CupMesh
    contact: ContactModel
    laws: tuple[WearLaw, ...]
    cycles_per_period: float
    geometry: int
    pole: NDArray[np.float64]
    weighting: int
    shape: int | None
    kernel: Any
    rim_band: NDArray[np.bool_]

    @property
    def field(self) -> bool:
        return self.contact.field

    @property
    def law_names(self) -> list[str]:
        return [law.name for law in self.laws]


@dataclass
class StepState:
    """Instantaneous contact quantities of the last step (SI)."""

    time: float = 0.0
    load: float = 0.0
    p_max: float = 0.0
    psi_max: float = 0.0
    contact_area: float = 0.0
    edge_loading: bool = False
    rim_load: float = 0.0
    contact_centre: NDArray[np.float64] = field(default_factory=lambda: np.full(3, np.nan))


@dataclass
class CycleResult:
    """Maps and traces of one completed cycle (per cycle, SI).

    Attributes:
        cross_shear: CS per node (NaN where the node never touched) [-].
        pressure_mean: cycle-mean contact pressure per node [Pa].
        sliding_distance: sliding distance in contact per node [m].
        pressure_velocity: integral p |v| dt per node [Pa m].
        touched: nodes that were in contact at some step.
        wear_depth: {law: wear depth per node for this one cycle [m]}.
        outside_validity_volume_fraction: {law: share of V from nodes outside the law's ranges}.
        trace_*: per input step of the cycle: time [s], load [N], p_max [Pa], psi_max [rad],
            contact area [m^2], edge flag, rim load [N], contact centre (n, 3) [m].
        edge_loading_fraction: fraction of the cycle's time with the patch at the rim [-].
        extrapolated_fraction: fraction of the cycle's time with a tabulated contact model
            extrapolated above its table [-].
    """

    cross_shear: NDArray[np.float64]
    pressure_mean: NDArray[np.float64]
    sliding_distance: NDArray[np.float64]
    pressure_velocity: NDArray[np.float64]
    touched: NDArray[np.bool_]
    wear_depth: dict[str, NDArray[np.float64]]
    outside_validity_volume_fraction: dict[str, float]
    trace_time: NDArray[np.float64]
    trace_load: NDArray[np.float64]
    trace_p_max: NDArray[np.float64]
    trace_psi_max: NDArray[np.float64]
    trace_contact_area: NDArray[np.float64]
    trace_edge: NDArray[np.bool_]
    trace_rim_load: NDArray[np.float64]
    trace_contact_centre: NDArray[np.float64]
    edge_loading_fraction: float
    extrapolated_fraction: float


@dataclass(frozen=True)
class StepPlan:
    """What one step's held inputs mean, computed once per step: the load magnitude [N] and vector,
    its direction, the contact patch, the (9 x 3) step matrix of hipwear.model.kinematics, and a field
    model's nodal pressure [Pa] (None for the axisymmetric models)."""

    f: float
    load: NDArray[np.float64]
    u: NDArray[np.float64]
    patch: Patch
    y: NDArray[np.float64]
    field_p: NDArray[np.float64] | None
    from_pole: float = 0.0           # angle between the load and the cup pole [rad] (axisymmetric models)
    rim_cut: float | None = None     # rim_pressure = "rescale": the load the cut patch lacked before rescaling [N]


@dataclass
class StepRates:
    """The integrand rates a plan yields (per node; computed on the first sub-step, reused on the
    others) and the step's contact area [m^2] and carried resultant [N] (None until needed)."""

    area: float = 0.0
    carried: NDArray[np.float64] | None = None
    p: NDArray[np.float64] | None = None
    rates: NDArray[np.float64] | None = None
    contact: NDArray[np.bool_] | None = None


@dataclass
class CycleIntegrals:
    """The running cycle: per-node integrals (rows A [Pa m], S [m], P [Pa s], M11, M12, M22 [m]),
    the nodes touched so far, the time into the cycle and the time at the rim or extrapolated [s],
    and the per-step traces. Cleared at each cycle end."""

    integrals: NDArray[np.float64]
    touched: NDArray[np.bool_]
    t_cycle: float = 0.0
    edge_time: float = 0.0
    extrap_time: float = 0.0
    nominal_pressure_time: float = 0.0   # integral of |L| / contact area over the loaded time [Pa s]
    loaded_time: float = 0.0             # time with load and contact [s]
    steps: int = 0                       # steps integrated into the running cycle
    traces: list = field(default_factory=list)

    @classmethod
    def empty(cls, nodes: int) -> "CycleIntegrals":
        return cls(np.zeros((6, nodes)), np.zeros(nodes, dtype=bool))


@dataclass
class RunState:
    """What persists across cycles: the accumulated wear per law [m], the worn surface and creep the
    contact sees [m], the clock [s], the head centre of the last loaded step [m], the cycle count,
    the last completed cycle and step, messages said once, and the history per booked cycle; how
    cycles are cut (hipwear.model.cycle_marks): whether the first cycle has begun, the time before it
    [s], the last booked cycle's length [s], and the heel-strike detector (the load range seen [N],
    armed by a swing, the last strike's time [s], the fixed clock's mismatch said)."""

    wear_depth: NDArray[np.float64]
    geometry_depth: NDArray[np.float64]
    creep_depth: NDArray[np.float64]
    time: float = 0.0
    centre_prev: NDArray[np.float64] | None = None
    cycles_completed: int = 0
    last_cycle: CycleResult | None = None
    current: StepState = field(default_factory=StepState)
    warned_extrapolation: bool = False
    warned_outward: bool = False
    notices: list = field(default_factory=list)
    since_update: float = 0.0
    history: list = field(default_factory=list)
    cycle_started: bool = True
    partial_time: float = 0.0
    last_cycle_duration: float = 0.0
    load_min: float = math.inf
    load_max: float = -math.inf
    strike_armed: bool = False
    last_strike: float = math.nan
    warned_period: bool = False

    @classmethod
    def empty(cls, laws: int, nodes: int) -> "RunState":
        return cls(np.zeros((laws, nodes)), np.zeros(nodes), np.zeros(nodes))


#: the dataclasses a saved accumulator state is made of (hipwear.io.state_codec rebuilds only these)
STATE_CLASSES = {"StepState": StepState, "CycleResult": CycleResult, "CycleIntegrals": CycleIntegrals,
                 "RunState": RunState}

#: fields of the state that may be None
_OPTIONAL = {"centre_prev", "last_cycle"}


def check_like(mine, theirs, where: str) -> None:
    """`theirs` must be a dataclass of mine's class whose fields have mine's types, and arrays
    mine's shape and dtype (a state of another mesh or set of laws is refused)."""
    if type(theirs) is not type(mine):
        raise StateFormatError(f"the accumulator state's {where} is a {type(theirs).__name__}, "
                               f"expected a {type(mine).__name__}")
    for f in dc_fields(mine):
        a, b = getattr(mine, f.name), getattr(theirs, f.name)
        if b is None and f.name in _OPTIONAL:
            continue
        if isinstance(a, np.ndarray) or f.name == "centre_prev":
            if not isinstance(b, np.ndarray) or (isinstance(a,
                                                            np.ndarray) and (b.shape != a.shape or b.dtype != a.dtype)):
                desc = f"{b.dtype}{list(b.shape)}" if isinstance(b, np.ndarray) else type(b).__name__
                want = f"{a.dtype}{list(a.shape)}" if isinstance(a, np.ndarray) else "an array"
                raise StateFormatError(f"the accumulator state's {f.name} is {desc}, this model's is {want} "
                                       "(another mesh or set of laws)")
        elif f.name == "last_cycle":
            if not isinstance(b, CycleResult):
                raise StateFormatError("the accumulator state's last cycle is not a CycleResult of this hipwear")
        elif isinstance(a, bool) or isinstance(b, bool):
            if not (isinstance(a, bool) and isinstance(b, bool)):
                raise StateFormatError(f"the accumulator state's {f.name} is a {type(b).__name__}, expected a bool")
        elif isinstance(a, (int, float)):
            if not isinstance(b, (int, float)) or (isinstance(a, int) and not isinstance(b, int)):
                raise StateFormatError(f"the accumulator state's {f.name} is a {type(b).__name__}, "
                                       f"expected a {type(a).__name__}")
        elif not isinstance(b, type(a)):
            raise StateFormatError(f"the accumulator state's {f.name} is a {type(b).__name__}, "
                                   f"expected a {type(a).__name__}")


