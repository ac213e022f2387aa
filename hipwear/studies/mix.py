"""A day's (a year's) activities combined: wear per year from a mix of activities.

A mix file (TOML) names each activity (a shipped name or an activity CSV) and how many times a year
it happens; a non-cyclic activity (standing up, sitting down) is one event per "cycle", its CSV
holding one event over its period:

    source = "where the counts come from"
    references = ["mattei2012"]          # optional keys of hipwear.citations
    [mix]
    opensim-gait2392-walk = 1.0e6        # events (cycles) per year
    "my-stairs-up.csv" = 5.0e4

    res = simulate_mix(load_mix("mix.toml"), Parameters(), years=1.0)
    res.wear_volume("liu_cross_shear")   # V [m^3] after `years`
    res.shares("liu_cross_shear")        # {activity: share of V}

Without geometry update every activity wears the new cup, and the mix's wear is the sum of the
activities' wear times their counts (tested); h_max is the maximum of the summed depth map, not
the sum of the maxima. With `update_every_years`, the activities are interleaved within each update
interval: each activity's cycle is run once per interval, standing for its count in that interval,
on the worn surface left by all of them (worn_elastic_foundation contact), and the worn surface of
the geometry law is updated after all have run (explicit in time, like hipwear.model.longterm).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..model.accumulator import MAX_CYCLES, WearAccumulator
from ..model.activity import Activity
from ..io.activities import load_activity
from ..citations import check_keys, collect, formatted
from ..io.data import mix_path, shipped_mixes
from ..errors import HipwearError, HipwearWarning, ParameterError
from ..model.limits import FIELD_SOLVE_ITERATIONS, check_run_work
from ..model.mesh import CupMesh, mesh_size
from ..model.laws import BUILTIN_LAWS
from ..model.parameters import Parameters
from ..model.simulation import NativeStopped, native_entry
from ..model.sums import weighted_sum
from ..io.config import read_toml
from ..io.files import resolve_in
from ..model.simulation import Result, simulate

MIX_KEYS = ("mix", "source", "references")
SECONDS_PER_YEAR = 365.25 * 24 * 3600.0


@dataclass(frozen=True)
class Mix:
    """Activities and their counts per year.

    Attributes:
        events: {activity name or CSV path: events (cycles) per year}.
        source: where the counts come from, in words.
        references: keys in hipwear.citations of the counts' source.
    """

    events: dict[str, float]
    source: str = ""
    references: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.events, dict) or not self.events:
            raise ParameterError("mix", self.events, "a [mix] table of activity = events per year, at least one")
        for name, n in self.events.items():
            if isinstance(n, bool) or not isinstance(n, (int, float)) or not (0 < n <= MAX_CYCLES):
                raise ParameterError(f"mix.{name}", n, f"a number of events per year in (0, {MAX_CYCLES:g}]")
        object.__setattr__(self, "references", check_keys(self.references, "mix references"))


def load_mix(path: str | Path) -> Mix:
    """Read and check a mix file, or a shipped mix by name (every problem names the file and the key)."""
    p = Path(path)
    if not p.exists():
        if str(path) not in shipped_mixes():
            raise ParameterError("mix", str(path), "a mix TOML file, or a shipped mix: " + ", ".join(shipped_mixes()))
        p = mix_path(str(path))
    data = read_toml(p)
    for k in data:
        if k not in MIX_KEYS:
            raise ParameterError(k, data[k], f"a key of a mix file ({p}): {', '.join(MIX_KEYS)}")
    table = data.get("mix")
    if not isinstance(table, dict):
        raise ParameterError("mix", table, f"a [mix] table of activity = events per year (in {p})")
    source = data.get("source", "")
    refs = data.get("references", [])
    if not isinstance(source, str):
        raise ParameterError("source", source, f"a text (in {p})")
    if not (isinstance(refs, list) and all(isinstance(r, str) for r in refs)):
        raise ParameterError("references", refs, f"a list of reference keys (in {p})")
    try:
        return Mix({resolve_in(str(k), p): v for k, v in table.items()}, source, tuple(refs))
    except HipwearError as exc:
        raise ParameterError("mix", str(p), str(exc)) from None


@dataclass
class MixResult:
    """Wear of a mix after `years` (SI). `depth` holds the accumulated depth map per activity and law."""

    mix: Mix
    years: float
    params: Parameters
    mesh: CupMesh
    laws: list[str]
    depth: dict[str, dict[str, NDArray[np.float64]]]       # activity -> law -> depth map [m]
    references: list[str]
    warnings: list[str] = field(default_factory=list)
    results: dict[str, Result] = field(default_factory=dict)
    history: list[dict] = field(default_factory=list)

    def wear_depth(self, law: str) -> NDArray[np.float64]:
        """Depth map of the whole mix after `years` [m]."""
        return np.sum([d[law] for d in self.depth.values()], axis=0)

    def wear_depth_max(self, law: str) -> float:
        return float(self.wear_depth(law).max())

    def wear_volume(self, law: str) -> float:
        return weighted_sum(self.wear_depth(law), self.mesh.area)

    def shares(self, law: str) -> dict[str, float]:
        """Each activity's share of the mix's wear volume [-]."""
        total = self.wear_volume(law)
        return {a: (weighted_sum(d[law], self.mesh.area) / total if total > 0 else 0.0) for a, d in self.depth.items()}

    def summary(self) -> dict:
        """JSON summary (SI; per year = after `years`, divided by `years`)."""
        return {"years": self.years, "events_per_year": dict(self.mix.events), "mix_source": self.mix.source,
                "laws": {law: {"wear_volume_m3_per_year": self.wear_volume(law) / self.years,
                               "wear_depth_max_m_per_year": self.wear_depth_max(law) / self.years,
                               "worn_through": self.wear_depth_max(law) >= self.params.cup_thickness,
                               "share_of_volume": self.shares(law)} for law in self.laws},
                "parameters": self.params.to_dict(), "references": formatted(self.references),
                "warnings": self.warnings, "history": self.history}


def _activities(mix: Mix) -> dict[str, Activity]:
    return {name: load_activity(name) for name in mix.events}


def simulate_mix(mix: Mix, params: Parameters | None = None, *, years: float = 1.0,
                 update_every_years: float | None = None, steps_per_cycle: int | None = None,
                 geometry_law: str = "liu_cross_shear", work_limit: float | None = None) -> MixResult:
    """Wear of `mix` over `years` years (section docstring). Each activity runs with its own period
    (cycle_period is set to it); everything else is `params`."""
    params = params or Parameters()
    if isinstance(years, bool) or not (isinstance(years, (int, float)) and 0 < years <= 1e3):
        raise ParameterError("years", years, "a number of years in (0, 1000]")
    acts = _activities(mix)
    _check_mix_work(acts, params, years, update_every_years, steps_per_cycle, work_limit)
    mesh = CupMesh.for_parameters(params)
    if update_every_years is not None:
        return _mix_long_term(mix, acts, params, mesh, float(years), float(update_every_years), steps_per_cycle,
                              geometry_law)
    depth: dict[str, dict[str, NDArray[np.float64]]] = {}
    results: dict[str, Result] = {}
    said: list[str] = []
    for name, act in acts.items():
        with warnings.catch_warnings():          # said once below, with the activity's name
            warnings.simplefilter("ignore", HipwearWarning)
            res = simulate(act, params.replace(cycle_period=act.period), cycles=mix.events[name] * years,
                           steps_per_cycle=steps_per_cycle)   # the C core where it runs; the mesh the shared one
        said += [f"{name}: {w}" for w in res.warnings]
        results[name] = res
        depth[name] = {law: res.wear_depth(law) for law in res.laws}
    laws = next(iter(results.values())).laws
    refs = collect(*(r.references for r in results.values()), mix.references)
    for m in said:
        warnings.warn(m, HipwearWarning, stacklevel=2)
    out = MixResult(mix, float(years), params, mesh, laws, depth, refs, said, results)
    _say_worn_through(out)
    return out


def _say_worn_through(res: MixResult) -> None:
    through = [law for law in res.laws if res.wear_depth_max(law) >= res.params.cup_thickness]
    if through:
        msg = (f"worn through: the mix's h_max reaches the cup thickness ({1e3 * res.params.cup_thickness:g} mm) "
               f"for {', '.join(through)} within {res.years:g} years")
        warnings.warn(msg, HipwearWarning, stacklevel=3)
        res.warnings.append(msg)


def _check_mix_work(acts: dict, params: Parameters, years: float, every: float | None, steps: int | None,
                    limit: float | None) -> None:
    """The mix's work, estimated before any (every activity's cycle in each update interval), against
    the one run bound of hipwear.model.limits."""
    if every is not None and not (isinstance(every, (int, float)) and math.isfinite(every) and 0 < every <= years):
        raise ParameterError("update_every_years", every, f"(0, years = {years:g}]", "years")
    intervals = 1 if every is None else math.ceil(years / every - 1e-9)
    nodes = mesh_size(params.mesh_resolution, params.cup_coverage)
    per_cycle = sum(len(a.samples(steps)[0]) for a in acts.values())
    field = 1 + (FIELD_SOLVE_ITERATIONS + 1 if every is not None else 0)
    check_run_work(float(intervals) * per_cycle * nodes * field, limit,
                   f"{intervals} update interval(s) x {per_cycle} steps of the mix's cycles x {nodes} nodes"
                   + (" x a worn-surface solve" if every is not None else ""))


def _mix_long_term(mix: Mix, acts: dict[str, Activity], params: Parameters, mesh: CupMesh, years: float,
                   every: float, steps_per_cycle: int | None, geometry_law: str) -> MixResult:
    if not (math.isfinite(every) and 0 < every <= years):
        raise ParameterError("update_every_years", every, f"(0, years = {years:g}]", "years")
    if params.creep:
        raise ParameterError("creep", True, "false with a mix's geometry update (creep of a mix is not "
                                            "modelled yet)")
    n = math.ceil(years / every - 1e-9)
    interval = years / n
    prm = params.replace(contact_model="worn_elastic_foundation", update_interval=0.0)
    samples = {}
    for name, act in acts.items():
        a = act.for_side(prm.side)
        t, loads, omegas = a.samples(steps_per_cycle)
        samples[name] = (np.diff(np.append(t, t[0] + a.period)), loads, omegas)
    accs = _mix_accumulators(mix, acts, prm, mesh, interval, geometry_law, native=True)
    try:
        try:
            history = _mix_intervals(accs, samples, mesh, n, interval, geometry_law)
        except NativeStopped:   # the native core met an error: the Python core reruns the mix and says it its way
            _close(accs)
            accs = _mix_accumulators(mix, acts, prm, mesh, interval, geometry_law, native=False)
            history = _mix_intervals(accs, samples, mesh, n, interval, geometry_law)
        first = next(iter(accs.values()))
        depth = {name: {law: acc.wear_depth[i].copy() for i, law in enumerate(acc.law_names)}
                 for name, acc in accs.items()}
        refs = collect(*(acc.references(acts[name].references) for name, acc in accs.items()), mix.references)
        said = [f"{name}: {m}" for name, acc in accs.items() for m in acc.notices]
    finally:
        _close(accs)
    out = MixResult(mix, years, params, mesh, first.law_names, depth, refs, said, history=history)
    _say_worn_through(out)
    return out


class _PythonCycles:
    """A WearAccumulator stepped a cycle at a time, as hipwear.fmi.native_core.NativeCycles is."""

    def __init__(self, acc: WearAccumulator) -> None:
        self.acc = acc
        self.law_names, self.law_index, self.references = acc.law_names, acc.law_index, acc.references

    wear_depth = property(lambda self: self.acc.wear_depth)
    notices = property(lambda self: self.acc.notices)

    def set_geometry(self, depth: NDArray[np.float64]) -> None:
        self.acc.run_state.geometry_depth = depth.copy()

    def run_cycle(self, dts: NDArray, loads: NDArray, omegas: NDArray) -> None:
        for j in range(len(dts)):
            self.acc.step(float(dts[j]), loads[j], omegas[j])

    def close(self) -> None:
        pass


def _mix_accumulators(mix: Mix, acts: dict[str, Activity], prm: Parameters, mesh: CupMesh, interval: float,
                      geometry_law: str, native: bool) -> dict:
    """Each activity's accumulator of the mix's geometry update: the native core's where it runs them
    (native), else the Python core's WearAccumulator."""
    opened: dict = {}
    make = native_entry("accumulator") if native else None
    for name, act in acts.items():
        p, cycles = prm.replace(cycle_period=act.period), mix.events[name] * interval
        acc = make(p, list(BUILTIN_LAWS), cycles, geometry_law) if make is not None else "Python core asked for"
        if isinstance(acc, str):   # one activity the native core does not run: all on the Python core
            _close(opened)
            return {n: _PythonCycles(WearAccumulator(prm.replace(cycle_period=a.period), mesh=mesh,
                                                     geometry_law=geometry_law,
                                                     cycles_per_period=mix.events[n] * interval))
                    for n, a in acts.items()}
        opened[name] = acc
    return opened


def _close(accs: dict) -> None:
    for acc in accs.values():
        acc.close()


def _mix_intervals(accs: dict, samples: dict, mesh: CupMesh, n: int, interval: float, geometry_law: str) -> list:
    """The update intervals: every activity's cycle on the surface they all wore, the history row after each."""
    first = next(iter(accs.values()))
    g = first.law_index(geometry_law)
    history = []
    wear = [acc.wear_depth for acc in accs.values()]   # each activity's (laws x n), read once an interval
    for k in range(n):
        worn = np.sum([w[g] for w in wear], axis=0)     # all activities so far
        for name, acc in accs.items():
            acc.set_geometry(worn)                      # the surface they all wore
            acc.run_cycle(*samples[name])
        wear = [acc.wear_depth for acc in accs.values()]
        total = {law: weighted_sum(np.sum([w[i] for w in wear], axis=0), mesh.area)
                 for i, law in enumerate(first.law_names)}
        history.append({"years": (k + 1) * interval, "wear_volume_m3": total})
    return history

