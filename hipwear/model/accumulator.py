"""The streaming wear accumulator: the one per-step core that the batch simulation and the FMU share
(docs/model.md, section 9).

Feed it steps (dt [s], load vector [N], angular velocity [rad/s]) with inputs held constant over
each step (zero-order hold, as an FMI master communicates them). Per step it evaluates the
contact patch, the pressure and sliding velocity at every cup node, and adds to the running
cycle's integrals per node:

    A = integral p |v| dt [Pa m],  S = integral_(p > 0) |v| dt [m],  P = integral p dt [Pa s],
    M = integral w v v^T / |v| dt  (three components; w per cross_shear_weighting),

where the integrals of the 'sliding' cross-shear definition run only while the node is in
contact and those of the 'relative' definition over the whole cycle.

Cross-shear and the mean pressure are cycle quantities, so wear is booked at cycle ends: when the
accumulated time reaches cycle_period (a step that crosses the end is split there, its held
inputs continuing into the next cycle), the cycle is closed: CS = lambda_min / trace(M),
p_mean = P / cycle_period, every law's factor is evaluated with CS clamped to >= cross_shear_min
on the nodes that touched, and h = k A (Archard) or k S (Liu) is added, times
cycles_per_period, to the accumulated wear depth. Between cycle ends the accumulated wear stays
at its last cycle-end value (it never decreases, and a partial cycle at the end of a run is not
booked). Nodes that never touched get CS = NaN and no wear.

Head-centre velocity: v_Oh is the backward difference of the head-centre position e u between
steps (zero at the first loaded step; the centre holds its last position while unloaded).

Long-term (params.update_interval > 0, contact model 'worn_elastic_foundation'): after each booked
cycle, once update_interval real cycles have passed since the last update, the wear of the
geometry law (plus creep, if on) becomes the worn surface the contact sees. Creep (params.creep)
is recomputed at every cycle end from the cycle's mean pressure (hipwear.model.creep). `history` keeps,
per booked cycle, the real cycle count, V and h_max per law and the penetration.

The class holds a Setup and the two state dataclasses (hipwear.model.state) and calls the functions
of hipwear.model.step (validate, plan, rim rule, integrate, record) and hipwear.model.cycle (close
the cycle, book the long-term update) in order. The per-step arithmetic is in hipwear.model.kernels
(numba where available, numpy otherwise).
"""
from __future__ import annotations

import copy
import math
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from ..citations import collect
from ..errors import ParameterError, StateFormatError
from .contact import NO_CONTACT, ContactModel, make_contact_model
from .cycle import cross_shear_mean
from .cycle_marks import check_marks, heel_strike, period_notice
from .kernels import SHAPE_LINEAR, SHAPE_POWER, WEIGHT_FRICTION, WEIGHT_PRESSURE, WEIGHT_SIMPLIFIED
from .kernels import load_numba_integrate
from .laws import BUILTIN_LAWS, get_law
from .limits import CYCLE_END_TOLERANCE, MAX_CYCLES, MAX_LOAD, MAX_OMEGA, NUMBA_WORTH  # noqa: F401  (re-exported)
from .limits import MAX_STEP_NODE_STEPS, longest_step, step_node_steps
from .longterm import penetration
from .mesh import CupMesh
from .parameters import Parameters
from .sums import weighted_sum
from .state import STATE_CLASSES, CycleIntegrals, CycleResult, RunState, Setup, StepState, check_like
from .step import dot3, integrate_clocked, integrate_marked, node_cosines, norm3, plan_step, rim_rule, validate_step

__all__ = ["WearAccumulator", "CycleResult", "StepState", "STATE_CLASSES", "MAX_CYCLES", "MAX_LOAD", "MAX_OMEGA"]


def default_geometry_law(names: Sequence[str]) -> str:
    """The law that shapes the worn surface when none is named: liu_cross_shear where it is computed,
    else the first law."""
    return "liu_cross_shear" if "liu_cross_shear" in names else names[0]


def run_references(params: Parameters, laws: Sequence, contact: ContactModel,
                   activity_references: Sequence[str] = ()) -> list[str]:
    """Keys (hipwear.citations) of what a run of these parameters, laws and contact model rests on
    (WearAccumulator.references; the native core's batch run says the same)."""
    cs = ("mattei2012",) if params.cross_shear_definition == "sliding" else ("kang2008", "liu2011")
    return collect(("mattei2012", "murray1993"), *(law.references for law in laws), contact.references,
                   cs, ("findley1976",) if params.creep else (), activity_references)


class WearAccumulator:
    """Streams steps into per-cycle integrals and books wear at cycle ends (module docstring).

    Args:
        params: model parameters.
        laws: law names to evaluate (default: all built-ins, one pass gives all).
        cycles_per_period: real gait cycles that one simulated cycle stands for.
        mesh, contact: prebuilt mesh / contact model (default: from params).
        backend: "auto" (numba where installed, the contact model has a compiled shape and
            expected_node_steps says the work repays numba's start-up, else
            numpy), "numpy" or "numba" (the two give the same numbers to rounding).
        geometry_law: the law whose wear shapes the worn surface (params.update_interval > 0) and
            the penetration outputs (default liu_cross_shear, else the first law).
    """

    def __init__(self, params: Parameters | None = None, laws: Sequence[str] | None = None,
                 cycles_per_period: float = 1.0, mesh: CupMesh | None = None,
                 contact: ContactModel | None = None, backend: str = "auto",
                 geometry_law: str | None = None, expected_node_steps: float | None = None) -> None:
        params = params or Parameters()
        if isinstance(cycles_per_period, bool) or not (0 < cycles_per_period <= MAX_CYCLES):
            raise ParameterError("cycles_per_period", cycles_per_period,
                                 f"(0, {MAX_CYCLES:g}] (about 10 000 years of walking)")
        law_list = tuple(get_law(n) for n in (laws or BUILTIN_LAWS))
        names = [law.name for law in law_list]
        mesh = mesh or CupMesh.for_parameters(params)
        contact = contact or make_contact_model(params)
        if params.update_interval > 0 and not contact.field:
            raise ParameterError("contact_model", params.contact_model,
                                 "'worn_elastic_foundation' (the contact model that sees the worn surface) when "
                                 f"update_interval = {params.update_interval:g} > 0")
        if geometry_law is None:
            geometry_law = default_geometry_law(names)
        if geometry_law not in names:
            raise ParameterError("wear_law", geometry_law, "one of " + ", ".join(names))
        shape = None if contact.field else {"power": SHAPE_POWER, "linear": SHAPE_LINEAR}.get(contact.shape or "")
        if backend not in ("auto", "numpy", "numba"):
            raise ParameterError("backend", backend, "'auto', 'numpy' or 'numba'")
        worth = backend == "numba" or (expected_node_steps is not None and expected_node_steps >= NUMBA_WORTH)
        kernel = None if backend == "numpy" or shape is None or not worth else load_numba_integrate()
        if backend == "numba" and kernel is None:
            raise ParameterError("backend", backend, "'numpy' or 'auto' (numba is not installed, or the contact "
                                 "model has no compiled pressure shape)")
        weighting = {"simplified": WEIGHT_SIMPLIFIED, "pressure": WEIGHT_PRESSURE,
                     "friction": WEIGHT_FRICTION}[params.cross_shear_weighting]
        self.setup = Setup(params, mesh, contact, law_list, float(cycles_per_period), names.index(geometry_law),
                           mesh.frame[:, 2].copy(), weighting, shape, kernel,
                           mesh.theta > mesh.coverage - 1.5 * params.mesh_resolution)
        self.geometry_law = geometry_law
        self.backend = "numba" if kernel is not None else "numpy"
        self.cycle_integrals = CycleIntegrals.empty(mesh.size)   # cleared at each cycle end
        self.run_state = RunState.empty(len(law_list), mesh.size)   # everything else that changes
        self.run_state.cycle_started = params.cycle_mode == "period"

    # ------------------------------------------------------------------ what the run fixed
    params = property(lambda self: self.setup.params)
    mesh = property(lambda self: self.setup.mesh)
    contact = property(lambda self: self.setup.contact)
    cycles_per_period = property(lambda self: self.setup.cycles_per_period)
    field = property(lambda self: self.setup.field)
    pole = property(lambda self: self.setup.pole)

    @property
    def laws(self) -> list:
        return list(self.setup.laws)

    @property
    def law_names(self) -> list[str]:
        return self.setup.law_names

    @staticmethod
    def validate_step(dt: float, load: Sequence[float], omega: Sequence[float]) -> tuple[float, NDArray, NDArray]:
        """Check a step's inputs; raise ParameterError naming the first bad one."""
        return validate_step(dt, load, omega)

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float, load: Sequence[float], omega: Sequence[float], new_cycle: bool = False) -> int:
        """Advance by dt with inputs held; returns the number of cycles closed in this step.

        new_cycle: with cycle_mode 'master', this step is the first of a new cycle (the running
        one is booked before it; the first mark ends the partial cycle before it, unbooked).
        Ignored by the other modes (hipwear.model.cycle_marks).

        Raises ParameterError (nothing changed) on bad inputs, ContactRangeError (nothing
        changed) where the contact model is undefined for the load."""
        dt, lv, wv = validate_step(dt, load, omega)
        if not isinstance(new_cycle, (bool, np.bool_)):
            raise ParameterError("new_cycle", new_cycle, "True or False")
        setup, cycle, run = self.setup, self.cycle_integrals, self.run_state
        mode = setup.params.cycle_mode
        period, n = setup.params.cycle_period, setup.mesh.size
        if step_node_steps(n, dt, period, setup.field) > MAX_STEP_NODE_STEPS:
            longest = longest_step(n, period, setup.field)
            raise ParameterError("step_size", dt, f"(0, {longest:.10g}) s on this mesh (a step may cost at most "
                                 f"{MAX_STEP_NODE_STEPS:g} node-steps: {n} nodes times the cycles it spans; book "
                                 "real cycles with cycles_per_period)", "s")
        f = norm3(lv)
        strike, low, high, armed = heel_strike(run, f)
        mark = bool(new_cycle) if mode == "master" else strike if mode == "load" else False
        check_marks(mode, run, cycle, dt, mark)
        # may raise before any state changes; a field model solves its own pressure in plan_step
        patch = NO_CONTACT if setup.field else setup.contact.patch(f)
        plan = plan_step(setup, run, dt, lv, wv, f, patch)
        closed = 0
        if mode == "period":
            if strike:
                said = period_notice(run, period, dt)
                if said:
                    run.notices.append(said)
            closed = integrate_clocked(setup, cycle, run, dt, plan)
        else:
            closed = integrate_marked(setup, cycle, run, dt, plan, mark)
        if strike:
            run.last_strike = run.time
        run.load_min, run.load_max, run.strike_armed = low, high, armed
        run.time += dt
        return closed

    def probe(self, load: Sequence[float]) -> StepState:
        """Contact state for a load vector [N], without advancing or changing anything."""
        lv = np.asarray(load, dtype=float)
        f = norm3(lv)
        if not math.isfinite(f) or f <= 0.0:
            return StepState(self.time)
        patch = self.contact.patch(f)
        u = lv / f
        p = self.contact.pressure(node_cosines(self.mesh.normal, u), patch)
        angle = math.acos(max(-1.0, min(1.0, dot3(u, self.pole))))
        return StepState(self.time, f, patch.p_max, patch.psi_max, float(self.mesh.area[p > 0].sum()),
                         bool(angle + patch.psi_max > self.mesh.coverage), 0.0, self.mesh.radius * u)

    def pressure_field(self, load: Sequence[float]) -> NDArray[np.float64]:
        """Nodal contact pressure [Pa] for a load vector [N], the rim rule of `rim_pressure` applied,
        without advancing or changing anything."""
        lv = np.asarray(load, dtype=float)
        f = norm3(lv)
        if not math.isfinite(f) or f <= 0.0:
            return np.zeros(self.mesh.size)
        if self.field:
            p, _ = self.contact.solve_field(lv, self.mesh, self.geometry_depth, guess=self.run_state.centre_prev)
            return p
        u = lv / f
        from_pole = math.acos(max(-1.0, min(1.0, dot3(u, self.pole))))
        patch, _ = rim_rule(self.setup, self.contact.patch(f), u, f, from_pole)
        return self.contact.pressure(node_cosines(self.mesh.normal, u), patch)

    # ------------------------------------------------------------------ outputs
    def penetration(self) -> tuple[float, float]:
        """(total, creep) linear penetration [m] (hipwear.model.longterm.penetration of the geometry law)."""
        return penetration(self.wear_depth[self.setup.geometry], self.creep_depth)

    def law_index(self, name: str) -> int:
        try:
            return self.law_names.index(name)
        except ValueError:
            raise ParameterError("wear_law", name, "one of " + ", ".join(self.law_names)) from None

    def wear_depth_max(self, law: str) -> float:
        """Accumulated maximum wear depth h_max [m] of a law (booked cycles x cycles_per_period)."""
        return float(self.wear_depth[self.law_index(law)].max())

    def wear_volume(self, law: str) -> float:
        """Accumulated wear volume V [m^3] of a law."""
        return weighted_sum(self.wear_depth[self.law_index(law)], self.mesh.area)

    def references(self, activity_references: Sequence[str] = ()) -> list[str]:
        """Keys (hipwear.citations) of what this run rests on: the model and its frames, every law
        computed, the contact model and its calibration, the cross-shear definition, creep if on,
        and the activity's own (given by the caller: the accumulator does not know its inputs)."""
        return run_references(self.params, self.laws, self.contact, activity_references)

    def worn_through(self) -> list[str]:
        """Laws whose accumulated wear depth has reached the cup thickness somewhere."""
        t = self.params.cup_thickness
        return [n for k, n in enumerate(self.law_names) if float(self.wear_depth[k].max()) >= t]

    def cross_shear_mean(self) -> float:
        """Area-weighted mean CS over the nodes in contact in the last completed cycle [-] (0 before)."""
        return cross_shear_mean(self.setup, self.last_cycle)

    # ------------------------------------------------------------------ state
    def get_state(self) -> dict:
        """A deep copy of all that changes while stepping (for FMU get/set state): the running cycle
        and the run state, two dataclasses of plain data, so saving a state is copying them."""
        return {"cycle": copy.deepcopy(self.cycle_integrals), "run": copy.deepcopy(self.run_state)}

    def set_state(self, state: dict) -> None:
        """Restore a state of get_state. Raises StateFormatError, changing nothing, where the state
        is not of this form or holds arrays of another shape or type than this accumulator's (a
        state of another mesh or law set)."""
        if not isinstance(state, dict) or set(state) != {"cycle", "run"}:
            got = sorted(state) if isinstance(state, dict) else type(state).__name__
            raise StateFormatError(f"the accumulator state has keys {got}, expected ['cycle', 'run']")
        check_like(self.cycle_integrals, state["cycle"], "running cycle")
        check_like(self.run_state, state["run"], "run state")
        if not isinstance(state["run"].current, StepState):
            raise StateFormatError("the accumulator state's current step is not a StepState of this hipwear")
        self.cycle_integrals = copy.deepcopy(state["cycle"])
        self.run_state = copy.deepcopy(state["run"])

    # ------------------------------------------------------------------ read-only views of the run state
    time = property(lambda self: self.run_state.time, doc="Time stepped so far [s].")
    wear_depth = property(lambda self: self.run_state.wear_depth,
                          doc="(laws, nodes) accumulated wear depth [m] (booked cycles x cycles_per_period).")
    cycles_completed = property(lambda self: self.run_state.cycles_completed)
    last_cycle = property(lambda self: self.run_state.last_cycle)
    current = property(lambda self: self.run_state.current)
    notices = property(lambda self: self.run_state.notices,
                       doc="Messages for the user, each said once (the batch run warns, the FMU logs fmi2Warning).")
    history = property(lambda self: self.run_state.history)
    geometry_depth = property(lambda self: self.run_state.geometry_depth)
    creep_depth = property(lambda self: self.run_state.creep_depth)
    warned_extrapolation = property(lambda self: self.run_state.warned_extrapolation)
    time_in_cycle = property(lambda self: self.cycle_integrals.t_cycle, doc="Time since the running cycle began [s].")
    last_cycle_duration = property(lambda self: self.run_state.last_cycle_duration,
                                   doc="Length of the last booked cycle [s] (0 before the first).")
    cycle_started = property(lambda self: self.run_state.cycle_started,
                             doc="The first cycle has begun (always, with cycle_mode 'period').")
