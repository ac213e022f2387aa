"""Batch simulation: an activity's cycle fed step by step through the streaming accumulator (docs/model.md, section 9).

    result = simulate(load_activity("iso14242-1"), Parameters(), cycles=1e6)
    result.wear_depth_max("liu_cross_shear")   # m, after 1e6 cycles (no geometry update)

The activity is sampled at the start of `steps_per_cycle` equal steps (default: its own samples)
and each sample is held over its step, exactly as an FMI master feeds HipWear.fmu, so the FMU's
outputs at a cycle end equal `simulate(...).accumulated` for the same number of simulated
cycles. Without geometry update every cycle wears the same, so results per cycle are those of
the last simulated cycle and `cycles` only scales them: h(n) = n h(1 cycle).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from .accumulator import MAX_CYCLES, CycleResult, WearAccumulator, default_geometry_law
from .activity import Activity
from ..citations import formatted
from ..errors import ContactRangeError, HipwearWarning, ParameterError
from .longterm import WORN_CONTACT
from .contact.registry import contact_model_names, get_contact_model_class
from .limits import FIELD_SOLVE_ITERATIONS, check_run_work
from .laws import BUILTIN_LAWS, get_law
from .mesh import CupMesh, mesh_size
from .parameters import Parameters
from .sums import weighted_sum


#: the declared default of cycle_period [s]: a value left there is taken to mean "the activity's"
DEFAULT_PERIOD = Parameters().cycle_period

#: the cores a run may take (simulate's backend)
BACKENDS = ("auto", "native", "numba", "numpy")
#: the native core, installed by hipwear.fmi.native_core when imported (the model imports no compiler:
#: hipwear.wiring names it, imported on the first run that may take it): "cycles", a callable (params,
#: laws, cycles_per_period, geometry_law, dts, loads, omegas, cycles_simulated, progress, threads) -> an
#: accumulator-like finished run, "trial", simulate_trial's (hipwear.model.trial._native), and
#: "accumulator", (params, laws, cycles_per_period, geometry_law) -> an accumulator stepped a cycle at a
#: time (hipwear.fmi.native_core.NativeCycles); each returns instead a line saying why it does not run these
_NATIVE: dict[str, Callable | None] = {}
_NATIVE_SET = False


def check_core(backend: str, threads: int | None) -> None:
    """simulate's (and simulate_trial's) backend and threads, checked: ParameterError naming the bad one."""
    if backend not in BACKENDS:
        raise ParameterError("backend", backend, "one of " + ", ".join(repr(b) for b in BACKENDS))
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, int) or not 1 <= threads <= 16):
        raise ParameterError("threads", threads, "None (as many as the mesh repays) or an integer in [1, 16]")


def set_native_core(run: Callable | None, trial: Callable | None = None, cycles: Callable | None = None) -> None:
    """Install the native core simulate (run), simulate_trial (trial) and a caller stepping cycles itself
    (cycles: an accumulator a cycle at a time) take by default (None: the Python core only)."""
    global _NATIVE, _NATIVE_SET
    _NATIVE, _NATIVE_SET = {"cycles": run, "trial": trial, "accumulator": cycles}, True


class NativeStopped(Exception):
    """The native core met an error in a run stepped from Python (an "accumulator" entry's run_cycle): its
    message; the caller reruns on the Python core, which says it in its own terms."""


def native_entry(kind: str) -> Callable | None:
    """The installed native core's "cycles" or "trial" run (None where none is installed)."""
    if not _NATIVE_SET:
        from .. import wiring
        wiring.install("native_core")
    return _NATIVE.get(kind)


@dataclass
class Result:
    """What one run produced (SI). Per-cycle maps are in `cycle`; totals scale them by `cycles`.

    Attributes:
        params: the parameters of the run.
        activity: the activity (already mirrored to params.side if needed).
        mesh: the cup mesh.
        cycle: maps and traces of the last simulated cycle (per cycle).
        cycles: number of real cycles the totals stand for (no geometry update).
        laws: law names in order.
        accumulated: {law: depth map [m]} accumulated over the simulated cycles (what the FMU shows).
        cycles_simulated: cycles actually run through the accumulator.
        references: keys (hipwear.citations) of exactly what the run used: model, frames, laws,
            contact model and calibration, cross-shear definition, creep, activity.
        warnings: messages a user must see (edge loading, contact-table extrapolation).
        history: per booked cycle (long-term runs: per update interval): real cycles, V and h_max
            per law [m^3, m], penetration total and creep [m].
        long_term: totals are the accumulated (geometry-updated) wear, not the cycle scaled.
        backend: the core that ran: "native" (the C core of HipWear.fmu), "numba" or "numpy".
    """

    params: Parameters
    activity: Activity
    mesh: CupMesh
    cycle: CycleResult
    cycles: float
    laws: list[str]
    accumulated: dict[str, NDArray[np.float64]]
    cycles_simulated: int
    references: list[str]
    warnings: list[str] = field(default_factory=list)
    history: list[dict] = field(default_factory=list)
    long_term: bool = False
    backend: str = ""

    def wear_depth(self, law: str) -> NDArray[np.float64]:
        """Wear depth map after `cycles` cycles [m]."""
        if self.long_term:
            self._cycle_depth(law)
            return self.accumulated[law]
        return self.cycles * self._cycle_depth(law)

    def _cycle_depth(self, law: str) -> NDArray[np.float64]:
        try:
            return self.cycle.wear_depth[law]
        except KeyError:
            raise ParameterError("wear_law", law, "one of " + ", ".join(self.laws)) from None

    def wear_depth_max(self, law: str) -> float:
        """h_max after `cycles` cycles [m]."""
        return float(self.wear_depth(law).max())

    def wear_volume(self, law: str) -> float:
        """V after `cycles` cycles [m^3]."""
        return weighted_sum(self.wear_depth(law), self.mesh.area)

    def worn_through(self) -> list[str]:
        """Laws whose wear depth after `cycles` reaches the cup thickness somewhere."""
        return [law for law in self.laws if self.wear_depth_max(law) >= self.params.cup_thickness]

    @property
    def cross_shear_mean(self) -> float:
        """Area-weighted mean CS over the nodes in contact [-] (an attribute, as cycle, cycles, laws)."""
        t = self.cycle.touched
        a = self.mesh.area[t]
        return weighted_sum(self.cycle.cross_shear[t], a) / float(a.sum()) if t.any() else 0.0

    def table(self) -> list[dict]:
        """One flat record per law (SI), ready for pandas.DataFrame(res.table()) or csv.DictWriter: the
        activity, the cycles, h_max [m], V [m^3], whether it wore through, and the run's CS mean and
        peak pressure [Pa]."""
        c = self.cycle
        common = {"activity": self.activity.name, "cycles": self.cycles, "cross_shear_mean": self.cross_shear_mean,
                  "contact_pressure_max_pa": float(c.trace_p_max.max(initial=0.0))}
        return [{"law": law, **common, "wear_depth_max_m": self.wear_depth_max(law),
                 "wear_volume_m3": self.wear_volume(law),
                 "worn_through": self.wear_depth_max(law) >= self.params.cup_thickness} for law in self.laws]

    def summary(self) -> dict:
        """The JSON summary (SI): cycles, per-law h_max and V, CS, pressure, edge loading."""
        c = self.cycle
        return {
            "cycles": self.cycles,
            "laws": {law: {"wear_depth_max_m": self.wear_depth_max(law), "wear_volume_m3": self.wear_volume(law),
                           "outside_validity_volume_fraction": c.outside_validity_volume_fraction[law],
                           "worn_through": self.wear_depth_max(law) >= self.params.cup_thickness}
                     for law in self.laws},
            "worn_through_laws": self.worn_through(),
            "cross_shear_mean": self.cross_shear_mean,
            "contact_pressure_max_pa": float(c.trace_p_max.max(initial=0.0)),
            "contact_semi_angle_max_rad": float(c.trace_psi_max.max(initial=0.0)),
            "contact_area_max_m2": float(c.trace_contact_area.max(initial=0.0)),
            "edge_loading_fraction": c.edge_loading_fraction,
            "rim_load_max_n": float(c.trace_rim_load.max(initial=0.0)),
            "contact_extrapolated_fraction": c.extrapolated_fraction,
            "mesh_nodes": self.mesh.size,
            "steps_per_cycle": int(c.trace_time.size),
            "parameters": self.params.to_dict(),
            "activity": self.activity.name,
            "references": formatted(self.references),
            "warnings": self.warnings,
        }


def _figure(x: float) -> str:
    """A number for a message: whole above 10, two significant figures below (0.35 N, not '0 N')."""
    return f"{x:.0f}" if abs(x) >= 10 else f"{x:.2g}"


def _cycle_messages(cyc: CycleResult, name: str, field: bool, rim_pressure: str = "rescale") -> list[str]:
    """What a user must know about a simulated cycle: the patch cut at the rim, no contact, no sliding."""
    out: list[str] = []
    if cyc.edge_loading_fraction > 0:
        share = float(np.max(np.divide(cyc.trace_rim_load, cyc.trace_load, out=np.zeros_like(cyc.trace_load),
                                       where=cyc.trace_load > 0)))
        what = ("the outermost band of nodes carries it (equilibrium is kept on the cup)" if field
                else "the pressure on the cup is scaled up to carry it (rim_pressure = 'rescale')"
                if rim_pressure == "rescale" else
                "the pressure beyond the rim is dropped, not carried by the cup (rim_pressure = 'drop')")
        out.append(f"contact patch cut at the rim during {100 * cyc.edge_loading_fraction:.1f} % of the cycle "
                   f"(up to {_figure(cyc.trace_rim_load.max())} N, {_figure(100 * share)} % of the load); {what}. "
                   "This is the model's patch reaching the rim, not clinical edge loading")
    if not cyc.touched.any():
        out.append(f"no contact in the cycle of {name}: the load is zero throughout (or points out of the "
                   "cup), so there is no wear; check the load columns")
    elif not np.any(cyc.sliding_distance > 0):
        out.append(f"no sliding in the cycle of {name}: the head does not move relative to the cup, so "
                   "there is no wear; check the angular-velocity columns")
    return out


def _periodic_parameters(activity: Activity, params: Parameters) -> Parameters:
    """The parameters of a run of one periodic activity: its period cuts the cycles (a cycle_period left
    at its default becomes the activity's; another one is refused), and cycles from the master or the
    load belong to a trial (refused with where to go)."""
    if params.cycle_mode != "period":
        raise ParameterError("cycle_mode", params.cycle_mode, "'period' for one periodic activity (its period cuts "
                             "the cycles); cycles from the master or the load are a trial's: hipwear.simulate_trial, "
                             "hipwear run-trial, or HipWear.fmu's cycle_index")
    if params.cycle_period == DEFAULT_PERIOD and not math.isclose(params.cycle_period, activity.period, rel_tol=1e-9):
        params = params.replace(cycle_period=activity.period)
    if not math.isclose(params.cycle_period, activity.period, rel_tol=1e-9):
        raise ParameterError("cycle_period", params.cycle_period,
                             f"the activity's period, {activity.period!r} s (set cycle_period to it)", "s")
    return params


def simulate(activity: Activity, params: Parameters | None = None, *, cycles: float = 1.0,
             steps_per_cycle: int | None = None, cycles_simulated: int = 1, laws: Sequence[str] | None = None,
             cycles_per_period: float = 1.0, progress: Callable[[int, int], None] | None = None,
             mesh: CupMesh | None = None, geometry_law: str | None = None, work_limit: float | None = None,
             backend: str = "auto", threads: int | None = None) -> Result:
    """Run `cycles_simulated` cycles of `activity` and report them scaled to `cycles` cycles.

    Args:
        activity: boundary conditions; mirrored automatically if its side differs from params.side.
        params: model parameters. A cycle_period left at its default (1 s) becomes the activity's
            period, as on the command line, in TOML and in run_fmu; another that differs from it is
            refused (an activity is one cycle).
        cycles: real cycles the totals stand for (e.g. 1e6 for one Mc).
        steps_per_cycle: equal steps per cycle (default: the activity's own uniform samples).
        cycles_simulated: cycles run through the accumulator (>= 1).
        laws: law names (default: all built-ins).
        cycles_per_period: passed to the accumulator (scales `accumulated`).
        progress: called as progress(step_done, steps_total).
        geometry_law: the law that shapes the worn surface (see WearAccumulator).
        work_limit: node-steps the run may cost (default hipwear.model.limits.MAX_RUN_NODE_STEPS);
            a run that would cost more is refused before any work, with the estimate.
        backend: "auto" (the native C core, the one HipWear.fmu carries, where it is compiled or a
            compiler is found, and the run is the native core's: built-in laws and contact models, no
            mesh given; else the Python core), "native" (refused where it cannot run), or the Python
            core's "numba" or "numpy" (WearAccumulator's backends). All give the same numbers to
            1e-12 (tested). A run the native core stops on (a load outside the contact model's range)
            is rerun by the Python core, which says why in its own terms. `Result.backend` says which ran.
        threads: the native core's threads over the nodes (None: one per 40 000 nodes, at most the
            processors here, hipwear.fmi.native_core.default_threads; the numbers do not depend on it,
            tested). The Python core runs on one.
    """
    check_core(backend, threads)
    params = _periodic_parameters(activity, params or Parameters())
    if isinstance(cycles, bool) or not (0 < cycles <= MAX_CYCLES):
        raise ParameterError("cycles", cycles, f"(0, {MAX_CYCLES:g}] (about 10 000 years of walking)")
    if isinstance(cycles_simulated, bool) or int(cycles_simulated) != cycles_simulated or cycles_simulated < 1:
        raise ParameterError("cycles_simulated", cycles_simulated, "an integer >= 1")
    long_term = params.update_interval > 0
    if long_term and not math.isclose(cycles, cycles_simulated * cycles_per_period, rel_tol=1e-9):
        # with the geometry updated the cycles differ, so the totals are the accumulated wear, which
        # stands for cycles_simulated x cycles_per_period real cycles, not a scaled last cycle
        raise ParameterError("cycles", cycles, f"cycles_simulated x cycles_per_period = "
                             f"{cycles_simulated * cycles_per_period:g} when update_interval > 0 (or use "
                             "simulate_long_term, which sets them)")
    act = activity.for_side(params.side)
    times, loads, omegas = act.samples(steps_per_cycle)
    dts = np.diff(np.append(times, times[0] + act.period))
    total = len(times) * int(cycles_simulated)
    nodes = mesh.size if mesh is not None else mesh_size(params.mesh_resolution, params.cup_coverage)
    field = get_contact_model_class(params.contact_model).field if params.contact_model in contact_model_names() \
        else False
    per_step = nodes * (1 + (FIELD_SOLVE_ITERATIONS + 1 if field else 0))
    check_run_work(float(total) * per_step, work_limit, f"{nodes} nodes x {len(times)} steps x {int(cycles_simulated)} "
                   f"simulated cycles{' x a worn-surface solve' if field else ''}")
    acc = _native(params, laws, cycles_per_period, geometry_law, dts, loads, omegas, cycles_simulated, progress,
                  backend, mesh, threads)
    stopped, core = "", "native"
    if acc is None:
        acc, stopped, cycles, cycles_simulated = _python_core(params, laws, cycles_per_period, geometry_law, mesh,
                                                              float(total), times, dts, loads, omegas, cycles,
                                                              cycles_simulated, progress, backend, long_term)
        core = acc.backend
    if acc.cycles_completed != int(cycles_simulated) or acc.last_cycle is None:
        raise RuntimeError(f"internal error: {acc.cycles_completed} cycles closed, {cycles_simulated} expected")
    messages = list(acc.notices) + ([stopped] if stopped else [])
    if params.creep and not long_term:
        messages.append("creep = true without a geometry update changes only the penetration outputs "
                        "(penetration_creep, penetration_total): the worn surface, and so the wear, sees creep in "
                        "long-term runs only (update_interval > 0, simulate_long_term, run --update-every)")
    cyc = acc.last_cycle
    messages += _cycle_messages(cyc, act.name, acc.field, params.rim_pressure)
    res = Result(params=params, activity=act, mesh=acc.mesh, cycle=cyc, cycles=float(cycles),
                 laws=acc.law_names, accumulated={n: acc.wear_depth[k].copy() for k, n in enumerate(acc.law_names)},
                 cycles_simulated=int(cycles_simulated), references=acc.references(act.references),
                 warnings=messages,
                 history=acc.history, long_term=long_term, backend=core)
    through = res.worn_through()
    if through:
        t = params.cup_thickness
        worst = max(through, key=res.wear_depth_max)
        msg = (f"worn through: h_max reaches the cup thickness ({1e3 * t:g} mm) for {', '.join(through)} (up to "
               f"{1e3 * res.wear_depth_max(worst):.4g} mm, {worst}) after {cycles:g} cycles; the cup has no "
               "material left there and the wear beyond it has no physical meaning")
        res.warnings.append(msg)
    for m in res.warnings:  # tell the caller (the command line prints them itself), and keep them in the result
        warnings.warn(m, HipwearWarning, stacklevel=2)
    return res


def _native(params, laws, cycles_per_period, geometry_law, dts, loads, omegas, cycles_simulated, progress,
            backend: str, mesh, threads: int | None = None):
    """The native core's finished run, or None where the Python core runs it (native_run)."""
    names = [get_law(n).name for n in (laws or BUILTIN_LAWS)]
    geometry = geometry_law if geometry_law is not None else default_geometry_law(names)
    return native_run("cycles", backend, mesh, lambda core: core(
        params, names, cycles_per_period, geometry, dts, loads, omegas, int(cycles_simulated), progress, threads),
        f"geometry law {geometry!r} is not among the laws" if geometry not in names else "")


def native_run(kind: str, backend: str, mesh, call: Callable, why_not: str = ""):
    """call(the native core's `kind` entry)'s finished run, or None where the backend is the Python core's,
    a mesh is given, why_not says why not, or the native core does not run the case (its line): refused
    with that reason for backend 'native', unless the native core stopped on an error (the Python core
    then runs the case and says it in its own terms)."""
    if backend not in ("auto", "native"):
        return None
    core = native_entry(kind) if mesh is None else None
    if mesh is not None:
        why = "a mesh is given (the native core builds its own)"
    elif core is None:
        why = "no native core is installed (hipwear.model.simulation.set_native_core(None) was called)"
    elif why_not:
        why = why_not
    else:
        out = call(core)
        if not isinstance(out, str):
            return out
        why = out
    if backend == "native" and not why.startswith("the native core stopped"):
        raise ParameterError("backend", backend, f"'auto', 'numba' or 'numpy' here: {why}")
    return None


def _python_core(params, laws, cycles_per_period, geometry_law, mesh, total, times, dts, loads, omegas, cycles,
                 cycles_simulated, progress, backend: str, long_term: bool) -> tuple:
    """The Python core's run: (accumulator, what stopped it early or '', cycles, cycles simulated)."""
    mesh = mesh or CupMesh.for_parameters(params)
    acc = WearAccumulator(params, laws=laws, cycles_per_period=cycles_per_period, mesh=mesh, geometry_law=geometry_law,
                          expected_node_steps=total * mesh.size, backend="auto" if backend == "native" else backend)
    done = 0
    stopped = ""
    try:
        for _ in range(int(cycles_simulated)):
            for k in range(len(times)):
                acc.step(float(dts[k]), loads[k], omegas[k])
                done += 1
                if progress is not None:
                    progress(done, total)
    except ContactRangeError as exc:
        # with the geometry updated the worn surface can end the contact (the cup worn through):
        # what was booked up to there is kept and returned, said plainly; otherwise the error stands
        if not (long_term and acc.cycles_completed > 0):
            raise
        stopped = (f"stopped after {acc.cycles_completed * cycles_per_period:g} of {cycles:g} cycles: {exc}; "
                   "the totals are those of the cycles booked until then")
        cycles = acc.cycles_completed * cycles_per_period
        cycles_simulated = acc.cycles_completed
    return acc, stopped, cycles, cycles_simulated


def simulate_long_term(activity: Activity, params: Parameters | None = None, *, cycles: float = 10e6,
                       update_every: float = 0.25e6, geometry_law: str = "liu_cross_shear",
                       steps_per_cycle: int | None = None, progress: Callable[[int, int], None] | None = None,
                       notes: list | None = None, work_limit: float | None = None, backend: str = "auto",
                       threads: int | None = None) -> Result:
    """Wear over `cycles` real cycles with the geometry updated every `update_every` cycles.

    The interval is shortened, if needed, to divide `cycles` evenly. A contact model that cannot
    see the worn surface is replaced by 'worn_elastic_foundation' (said in `notes` and the result's
    warnings). backend and threads: as simulate's."""
    params = params or Parameters()
    if not (math.isfinite(cycles) and cycles > 0):
        raise ParameterError("cycles", cycles, "a finite number > 0")
    if not (math.isfinite(update_every) and 0 < update_every <= cycles):
        raise ParameterError("update_every", update_every, f"(0, cycles = {cycles:g}]", "cycles")
    n = math.ceil(cycles / update_every - 1e-9)
    interval = cycles / n
    said = []
    if params.contact_model != WORN_CONTACT:
        said.append(f"geometry update: contact_model '{params.contact_model}' cannot see the worn surface; "
                    f"using '{WORN_CONTACT}'")
    prm = params.replace(contact_model=WORN_CONTACT, update_interval=interval, cycle_period=activity.period)
    res = simulate(activity, prm, cycles=cycles, steps_per_cycle=steps_per_cycle, cycles_simulated=n,
                   cycles_per_period=interval, progress=progress, geometry_law=geometry_law, work_limit=work_limit,
                   backend=backend, threads=threads)
    res.warnings = said + res.warnings
    if notes is not None:
        notes.extend(said)
    return res
