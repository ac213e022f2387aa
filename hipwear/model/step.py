"""One step of the accumulator, as functions over the state dataclasses (docs/model.md, sections 7-9):
check the held inputs, plan what they mean for every node, apply the rim rule, integrate a sub-step
into the running cycle, and record the step's contact. hipwear.model.accumulator calls them in this
order; fmu_src/native/hw_step.c is the same in C."""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import ParameterError
from .contact import Patch
from .kernels import numpy_rates, step_columns
from .kinematics import step_matrix
from .cycle import clear_cycle, close_cycle
from .limits import CYCLE_END_TOLERANCE, MAX_CYCLE_DURATION, MAX_CYCLE_STEPS, MAX_LOAD, MAX_OMEGA
from .sums import resultant
from .state import CycleIntegrals, RunState, Setup, StepPlan, StepRates, StepState


def norm3(v) -> float:
    """|v| of a 3-vector, summed in index order (as the native runtime)."""
    return math.sqrt(float(v[0]) * float(v[0]) + float(v[1]) * float(v[1]) + float(v[2]) * float(v[2]))


def dot3(a, b) -> float:
    """a . b of two 3-vectors, summed in index order (as the native runtime)."""
    return float(a[0]) * float(b[0]) + float(a[1]) * float(b[1]) + float(a[2]) * float(b[2])


def node_cosines(normal: NDArray, u) -> NDArray:
    """normal @ u per node, summed in index order (as the native runtime)."""
    return normal[:, 0] * float(u[0]) + normal[:, 1] * float(u[1]) + normal[:, 2] * float(u[2])


def cross(a: NDArray, b: NDArray) -> NDArray:
    """a x b of two 3-vectors (np.cross costs tens of microseconds per call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def validate_step(dt: float, load: Sequence[float], omega: Sequence[float]) -> tuple[float, NDArray, NDArray]:
    """Check a step's inputs; raise ParameterError naming the first bad one."""
    if isinstance(dt, (bool, np.bool_)) or not (isinstance(dt, (int, float, np.integer, np.floating))
                                                 and math.isfinite(dt) and dt > 0):
        raise ParameterError("step_size", dt, "a finite number > 0 (not a Boolean)", "s")
    try:
        la, wa = np.asarray(load), np.asarray(omega)
        if la.dtype.kind not in "iuf" or wa.dtype.kind not in "iuf":   # no Booleans, strings, objects
            raise TypeError
        lv = la.astype(float).reshape(-1)
        wv = wa.astype(float).reshape(-1)
    except (TypeError, ValueError):
        raise ParameterError("load, omega", f"{load!r}, {omega!r}",
                             "two sequences of three numbers (N, rad/s)") from None
    for name, vec, unit in (("load", lv, "N"), ("omega", wv, "rad/s")):
        if vec.size != 3:
            raise ParameterError(name, vec.tolist(), "three components (x, y, z)", unit)
        for k, comp in enumerate("xyz"):
            if not math.isfinite(vec[k]):
                raise ParameterError(f"{name}_{comp}", float(vec[k]), "a finite number", unit)
    for name, vec, unit, bound, why in (("load", lv, "N", MAX_LOAD, "above any hip contact force measured in vivo"),
                                        ("omega", wv, "rad/s", MAX_OMEGA, "above any hip motion")):
        size = math.hypot(vec[0], vec[1], vec[2])  # inf where the components are finite but the length is not
        if not size <= bound:
            raise ParameterError(f"|{name}|", float(f"{size:.6g}"), f"at most {bound:g} {unit} ({why})", unit)
    return float(dt), lv, wv


def plan_step(setup: Setup, run: RunState, dt: float, lv: NDArray, wv: NDArray, f: float, patch: Patch) -> StepPlan:
    """What one step's held inputs mean for every node: load direction, step matrix, patch; moves
    the head centre of `run` to this step's."""
    mesh = setup.mesh
    field_p = None
    if f > 0.0 and setup.field:
        u = lv / f
        field_p, centre = setup.contact.solve_field(lv, mesh, run.geometry_depth, guess=run.centre_prev)
        v_centre = np.zeros(3) if run.centre_prev is None else (centre - run.centre_prev) / dt
        run.centre_prev = centre
    elif f > 0.0:
        u = lv / f
        centre = patch.eccentricity * u
        v_centre = np.zeros(3) if run.centre_prev is None else (centre - run.centre_prev) / dt
        run.centre_prev = centre
    else:
        u = np.zeros(3)
        v_centre = np.zeros(3)
        centre = run.centre_prev if run.centre_prev is not None else np.zeros(3)
    g = v_centre - cross(wv, centre)
    y = step_matrix(u, wv, g, mesh.radius)
    rim_cut, from_pole = None, 0.0
    if f > 0.0 and field_p is None:
        from_pole = math.acos(max(-1.0, min(1.0, dot3(u, setup.pole))))
        patch, rim_cut = rim_rule(setup, patch, u, f, from_pole)
    return StepPlan(f, lv, u, patch, y, field_p, from_pole, rim_cut)


def rim_rule(setup: Setup, patch: Patch, u: NDArray, f: float, from_pole: float) -> tuple[Patch, float | None]:
    """rim_pressure = "rescale" and the patch cut at the rim: the patch with p_max scaled so that
    the pressure on the cup's nodes carries |L| along u (every model's pressure is proportional
    to p_max), and the load it lacked before [N]; else the patch unchanged and None
    (docs/model.md, section 7). A load pointing beyond the rim is not rescaled: the head would
    leave the cup (reported in the trace)."""
    mesh = setup.mesh
    if setup.params.rim_pressure != "rescale":
        return patch, None
    if from_pole + patch.psi_max <= mesh.coverage or from_pole > mesh.coverage:
        return patch, None
    p = setup.contact.pressure(node_cosines(mesh.normal, u), patch)
    carried = dot3(resultant(p * mesh.area, mesh.normal), u)   # in node order, as the native runtime
    if carried <= 0.0:
        return patch, None
    return replace(patch, p_max=patch.p_max * f / carried), f - carried


def integrate(setup: Setup, cycle: CycleIntegrals, h: float, plan: StepPlan, rates: StepRates) -> None:
    """Add h times the step's integrand rates to the running cycle (numba or numpy)."""
    prm, mesh, patch = setup.params, setup.mesh, plan.patch
    relative = prm.cross_shear_definition == "relative"
    if setup.kernel is not None:
        s2 = math.sin(patch.psi_max) ** 2
        rates.area = setup.kernel(mesh.basis, plan.y, setup.shape, patch.p_max, patch.cos_psi_max,
                                  s2 if s2 > 0.0 else 1.0, patch.exponent, plan.f > 0.0, setup.weighting,
                                  relative, prm.friction_coefficient, h, mesh.area, mesh.normal, cycle.integrals,
                                  cycle.touched, rates.carried)
        return
    if rates.rates is None:
        cols = step_columns(mesh.basis, plan.y)
        if plan.field_p is not None:
            p = plan.field_p
        else:
            p = setup.contact.pressure(cols[:, 0], patch) if plan.f > 0.0 else np.zeros(mesh.size)
        rates.p = p
        rates.rates, rates.contact = numpy_rates(cols, p, setup.weighting, relative, prm.friction_coefficient)
        rates.area = float(mesh.area[rates.contact].sum())
        rates.carried = None  # the pressure's resultant, computed only where the rim needs it
    assert rates.rates is not None and rates.contact is not None
    cycle.integrals += h * rates.rates
    cycle.touched |= rates.contact


def _field_contact(setup: Setup, run: RunState, plan: StepPlan) -> tuple[Patch, bool, float]:
    """A field model's patch (peak, the widest angle in contact about the head centre), edge flag
    and the outermost band's load [N]."""
    mesh = setup.mesh
    p = plan.field_p
    assert p is not None
    touching = p > 0.0
    e = run.centre_prev
    assert e is not None  # set by plan_step for every loaded step of a field model
    ne = norm3(e)
    axis = e / ne
    psi = float(np.arccos(np.clip(node_cosines(mesh.normal[touching], axis), -1.0, 1.0)).max()) if touching.any() \
        else 0.0
    patch = Patch(plan.f, float(p.max()), psi, float("nan"), ne)
    band = touching & setup.rim_band
    edge = bool(band.any())
    rim = norm3(resultant(p[band] * mesh.area[band], mesh.normal[band])) if edge else 0.0
    return patch, edge, rim


def _notices(setup: Setup, run: RunState, plan: StepPlan, patch: Patch, rim: float, edge: bool, t: float) -> None:
    """Say once that a load points beyond the rim, and once that the contact table is extrapolated."""
    f = plan.f
    if edge and plan.from_pole > setup.mesh.coverage and not run.warned_outward:
        run.warned_outward = True
        run.notices.append(
            f"load at t = {t:g} s points {math.degrees(plan.from_pole):.1f} deg from the cup "
            f"pole, beyond the rim ({math.degrees(setup.mesh.coverage):.1f} deg): the cup carries only "
            f"{100 * max(0.0, 1 - rim / f):.0f} % of it; in a patient the head would leave the cup "
            "(dislocation), which this model does not represent")
    if patch.extrapolated and not run.warned_extrapolation:
        run.warned_extrapolation = True
        run.notices.append(f"load = {f:.6g} N at t = {t:g} s is above the contact table's "
                           f"range ({setup.contact.validity()}): extrapolating")


def record_step(setup: Setup, cycle: CycleIntegrals, run: RunState, plan: StepPlan, rates: StepRates,
                time_in_step: float) -> tuple[bool, bool]:
    """The step's instantaneous state and trace; returns (edge loading, extrapolated)."""
    mesh, f, patch, u = setup.mesh, plan.f, plan.patch, plan.u
    edge = False
    rim = 0.0
    if f > 0.0 and plan.field_p is not None:
        patch, edge, rim = _field_contact(setup, run, plan)
    elif f > 0.0:
        edge = plan.from_pole + patch.psi_max > mesh.coverage
        if edge and plan.rim_cut is not None:
            rim = plan.rim_cut
        elif edge:
            if rates.carried is not None:   # the compiled kernel sums it as it goes
                carried = rates.carried
            else:
                assert rates.p is not None
                carried = resultant(rates.p * mesh.area, mesh.normal)
            rim = float(np.linalg.norm(plan.load - carried))
        _notices(setup, run, plan, patch, rim, bool(edge), time_in_step)
    run.current = StepState(time_in_step, f, patch.p_max, patch.psi_max, rates.area, bool(edge), rim,
                            mesh.radius * u if f > 0.0 else np.full(3, np.nan))
    cycle.traces.append((time_in_step, f, patch.p_max, patch.psi_max, rates.area, bool(edge), rim,
                         run.current.contact_centre))
    return bool(edge), bool(patch.extrapolated and f > 0.0)


def integrate_clocked(setup: Setup, cycle: CycleIntegrals, run: RunState, dt: float, plan: StepPlan) -> int:
    """cycle_mode 'period': the step integrated into the running cycle, cut at the fixed clock's cycle ends
    (each booked there); returns the cycles closed."""
    period = setup.params.cycle_period
    closed = 0
    remaining = dt
    tol = CYCLE_END_TOLERANCE * period
    recorded = False
    rates = StepRates(carried=np.zeros(3))
    while remaining > 0.0:
        to_end = period - cycle.t_cycle
        h = min(remaining, to_end)
        if remaining >= to_end - tol:
            h = to_end
        integrate(setup, cycle, h, plan, rates)
        if plan.f > 0.0 and rates.area > 0.0:
            cycle.nominal_pressure_time += h * plan.f / rates.area
            cycle.loaded_time += h
        if not recorded:
            edge, extrapolated = record_step(setup, cycle, run, plan, rates, run.time)
            cycle.steps += 1
            recorded = True
        if edge:
            cycle.edge_time += h
        if extrapolated:
            cycle.extrap_time += h
        cycle.t_cycle += h
        remaining -= h
        if cycle.t_cycle >= period - tol:
            close_cycle(setup, cycle, run)
            closed += 1
        if remaining <= tol:
            break
    return closed


def integrate_marked(setup: Setup, cycle: CycleIntegrals, run: RunState, dt: float, plan: StepPlan,
                     mark: bool) -> int:
    """cycle_mode 'master' or 'load': the running cycle ends where this step is marked, and the
    step is integrated whole into the cycle it begins."""
    closed = 0
    if mark and run.cycle_started:
        close_cycle(setup, cycle, run)
        closed = 1
    elif mark:
        run.cycle_started = True
        if cycle.t_cycle > 0.0 or run.partial_time > 0.0:
            run.partial_time += cycle.t_cycle
            run.notices.append(f"the first {run.partial_time:.6g} s, before the first cycle start at t = "
                               f"{run.time:.6g} s, are a partial cycle: integrated but not booked")
        clear_cycle(cycle)
    elif not run.cycle_started and (cycle.t_cycle + dt > MAX_CYCLE_DURATION or cycle.steps + 1 > MAX_CYCLE_STEPS):
        if run.partial_time == 0.0:   # said once: the cycle input may not be connected
            what = "the master's cycle_index has not risen from 0" if setup.params.cycle_mode == "master" else \
                "no heel strike was detected in the load"
            run.notices.append(f"no cycle has begun in {cycle.t_cycle:.6g} s ({what}): nothing is booked until one "
                               "does; is the cycle input connected?")
        run.partial_time += cycle.t_cycle   # a long wait for the first cycle: its integrals are dropped
        clear_cycle(cycle)
    rates = StepRates(carried=np.zeros(3))
    integrate(setup, cycle, dt, plan, rates)
    if plan.f > 0.0 and rates.area > 0.0:
        cycle.nominal_pressure_time += dt * plan.f / rates.area
        cycle.loaded_time += dt
    edge, extrapolated = record_step(setup, cycle, run, plan, rates, run.time)
    if edge:
        cycle.edge_time += dt
    if extrapolated:
        cycle.extrap_time += dt
    cycle.t_cycle += dt
    cycle.steps += 1
    return closed
