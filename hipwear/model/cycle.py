"""The cycle end (docs/model.md, section 9): cross-shear and mean pressure from the running cycle's
integrals, every law's wear booked times cycles_per_period, the long-term update, the cycle's maps
kept as a CycleResult and the running cycle cleared. fmu_src/native/hw_cycle.c is the same in C."""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .cross_shear import cross_shear as cross_shear_closed_form
from .laws import LawInputs
from .longterm import book_cycle
from .state import CycleIntegrals, CycleResult, RunState, Setup
from .sums import weighted_sum


def cycle_cross_shear(setup: Setup, cycle: CycleIntegrals) -> NDArray[np.float64]:
    """CS per node of the running cycle, NaN where it is undefined."""
    cs = cross_shear_closed_form(cycle.integrals[3], cycle.integrals[4], cycle.integrals[5])
    # 'sliding' integrates only in contact: CS is undefined where a node never touched. 'relative'
    # integrates the relative velocity over the whole cycle: CS is defined wherever the head moved
    # over the node (the paper's Fig. 14a), though wear stays zero off contact (close_cycle)
    if setup.params.cross_shear_definition == "sliding":
        defined = cycle.touched
    else:
        defined = (cycle.integrals[3] + cycle.integrals[5]) > 0.0
    cs[~defined] = np.nan
    return cs


def nominal_pressure(cycle: CycleIntegrals) -> float:
    """The cycle's nominal pressure [Pa]: |L| / contact area averaged over the loaded time (0 unloaded)."""
    return cycle.nominal_pressure_time / cycle.loaded_time if cycle.loaded_time > 0 else 0.0


def law_inputs(prm, cs: NDArray[np.float64], touched: NDArray[np.bool_], p_mean: NDArray[np.float64],
               nominal: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(CS, p) as the laws see them: CS clamped to >= cross_shear_min (cross_shear_min where a node never
    touched), and the per-node mean pressure or the cup's nominal one (pressure_mean_definition)."""
    cs_eval = np.maximum(np.where(touched, cs, prm.cross_shear_min), prm.cross_shear_min)
    p_law = np.full_like(p_mean, nominal) if prm.pressure_mean_definition == "nominal" else p_mean
    return cs_eval, p_law


def cycle_result(prm, laws, area: NDArray[np.float64], cs: NDArray[np.float64], p_mean: NDArray[np.float64],
                 sliding: NDArray[np.float64], pv: NDArray[np.float64], touched: NDArray[np.bool_],
                 depth: dict[str, NDArray[np.float64]], nominal: float, trace: NDArray[np.float64],
                 edge_time: float, extrap_time: float, period: float) -> CycleResult:
    """A completed cycle's CycleResult from its maps, each law's depth of the cycle and the per-step
    trace (steps x 10: time, load, p_max, psi_max, area, edge, rim load, centre x y z), with each law's
    share of V from nodes outside its ranges. The Python core's close_cycle and the native core's
    batch run (hipwear.fmi.native_core) both make theirs here."""
    cs_eval, p_law = law_inputs(prm, cs, touched, p_mean, nominal)
    outside: dict[str, float] = {}
    for law in laws:
        h = depth[law.name]
        vol = weighted_sum(h, area)
        out = law.outside_validity(cs_eval, p_law) & touched
        outside[law.name] = weighted_sum(h[out], area[out]) / vol if vol > 0 else 0.0
    tr = np.asarray(trace, dtype=float).reshape(-1, 10)
    return CycleResult(
        cross_shear=cs, pressure_mean=p_mean, sliding_distance=sliding, pressure_velocity=pv, touched=touched,
        wear_depth=depth, outside_validity_volume_fraction=outside,
        trace_time=tr[:, 0].copy(), trace_load=tr[:, 1].copy(), trace_p_max=tr[:, 2].copy(),
        trace_psi_max=tr[:, 3].copy(), trace_contact_area=tr[:, 4].copy(), trace_edge=tr[:, 5] != 0,
        trace_rim_load=tr[:, 6].copy(), trace_contact_centre=tr[:, 7:10].copy(),
        edge_loading_fraction=edge_time / period, extrapolated_fraction=extrap_time / period)


def close_cycle(setup: Setup, cycle: CycleIntegrals, run: RunState) -> None:
    """Book the running cycle's wear into `run` and clear `cycle`."""
    prm = setup.params
    # 'period': the fixed clock's length; 'master' and 'load': the cycle's own (hipwear.model.cycle_marks)
    period = prm.cycle_period if prm.cycle_mode == "period" else cycle.t_cycle
    touched = cycle.touched.copy()
    a_int, s_int, p_int = cycle.integrals[0], cycle.integrals[1], cycle.integrals[2]
    cs = cycle_cross_shear(setup, cycle)
    p_mean = p_int / period
    nominal = nominal_pressure(cycle)
    cs_eval, p_law = law_inputs(prm, cs, touched, p_mean, nominal)
    inputs = LawInputs(cs_eval, p_law, prm.head_roughness_ra)
    depth: dict[str, NDArray] = {}
    for law in setup.laws:
        factor = law.evaluate(inputs)
        base = a_int if law.kind == "archard" else s_int
        depth[law.name] = np.where(touched, factor * base, 0.0)
    for k, law in enumerate(setup.laws):
        run.wear_depth[k] += setup.cycles_per_period * depth[law.name]
    book_cycle(run, prm, p_mean, setup.geometry, setup.law_names, setup.mesh.area, setup.cycles_per_period)
    trace = np.array([(t[0], t[1], t[2], t[3], t[4], float(t[5]), t[6], *np.asarray(t[7]).reshape(3))
                      for t in cycle.traces], dtype=float).reshape(-1, 10)
    run.last_cycle = cycle_result(prm, setup.laws, setup.mesh.area, cs, p_mean, s_int.copy(), a_int.copy(), touched,
                                  depth, nominal, trace, cycle.edge_time, cycle.extrap_time, period)
    run.cycles_completed += 1
    run.last_cycle_duration = period
    clear_cycle(cycle)


def clear_cycle(cycle: CycleIntegrals) -> None:
    """Start a new running cycle."""
    cycle.integrals[:] = 0.0
    cycle.touched[:] = False
    cycle.t_cycle = 0.0
    cycle.edge_time = 0.0
    cycle.extrap_time = 0.0
    cycle.nominal_pressure_time = 0.0
    cycle.loaded_time = 0.0
    cycle.steps = 0
    cycle.traces = []


def cross_shear_mean(setup: Setup, last: CycleResult | None) -> float:
    """Area-weighted mean CS over the nodes in contact in the last completed cycle [-] (0 before)."""
    if last is None or not last.touched.any():
        return 0.0
    a = setup.mesh.area[last.touched]
    return weighted_sum(last.cross_shear[last.touched], a) / float(a.sum())
