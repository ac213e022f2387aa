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


def law_pressure(setup: Setup, cycle: CycleIntegrals, p_mean: NDArray[np.float64]) -> NDArray[np.float64]:
    """The mean pressure the laws see: per node, or one nominal value for the cup (docs/model.md, 9)."""
    if setup.params.pressure_mean_definition == "nominal":
        nominal = cycle.nominal_pressure_time / cycle.loaded_time if cycle.loaded_time > 0 else 0.0
        return np.full_like(p_mean, nominal)
    return p_mean


def close_cycle(setup: Setup, cycle: CycleIntegrals, run: RunState) -> None:
    """Book the running cycle's wear into `run` and clear `cycle`."""
    prm = setup.params
    # 'period': the fixed clock's length; 'master' and 'load': the cycle's own (hipwear.model.cycle_marks)
    period = prm.cycle_period if prm.cycle_mode == "period" else cycle.t_cycle
    touched = cycle.touched.copy()
    a_int, s_int, p_int = cycle.integrals[0], cycle.integrals[1], cycle.integrals[2]
    cs = cycle_cross_shear(setup, cycle)
    p_mean = p_int / period
    cs_eval = np.maximum(np.where(touched, cs, prm.cross_shear_min), prm.cross_shear_min)
    p_law = law_pressure(setup, cycle, p_mean)
    inputs = LawInputs(cs_eval, p_law, prm.head_roughness_ra)
    depth: dict[str, NDArray] = {}
    outside: dict[str, float] = {}
    area = setup.mesh.area
    for law in setup.laws:
        factor = law.evaluate(inputs)
        base = a_int if law.kind == "archard" else s_int
        h = np.where(touched, factor * base, 0.0)
        depth[law.name] = h
        vol = float(h @ area)
        out = law.outside_validity(cs_eval, p_law) & touched
        outside[law.name] = float(h[out] @ area[out]) / vol if vol > 0 else 0.0
    for k, law in enumerate(setup.laws):
        run.wear_depth[k] += setup.cycles_per_period * depth[law.name]
    book_cycle(run, prm, p_mean, setup.geometry, setup.law_names, area, setup.cycles_per_period)
    tr = cycle.traces
    run.last_cycle = CycleResult(
        cross_shear=cs, pressure_mean=p_mean, sliding_distance=s_int.copy(),
        pressure_velocity=a_int.copy(), touched=touched, wear_depth=depth,
        outside_validity_volume_fraction=outside,
        trace_time=np.array([t[0] for t in tr]), trace_load=np.array([t[1] for t in tr]),
        trace_p_max=np.array([t[2] for t in tr]), trace_psi_max=np.array([t[3] for t in tr]),
        trace_contact_area=np.array([t[4] for t in tr]), trace_edge=np.array([t[5] for t in tr], dtype=bool),
        trace_rim_load=np.array([t[6] for t in tr]),
        trace_contact_centre=np.array([t[7] for t in tr]).reshape(-1, 3),
        edge_loading_fraction=cycle.edge_time / period, extrapolated_fraction=cycle.extrap_time / period)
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
    return float(last.cross_shear[last.touched] @ a / a.sum())
