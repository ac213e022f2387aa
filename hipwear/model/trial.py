"""Whole trials: a gait as it was walked, strides of any length one after another (docs/model.md, section 9).

A Trial holds samples at increasing times (not necessarily uniform); sample k is held over the step
[t_k, t_k+1), exactly as a master communicates it, and the last sample only ends the trial. Its
cycle starts (heel strikes) are times; each falls on the first step that begins at or after it
(steps are the finest a cycle boundary can be), so cycle k runs over whole steps.

simulate_trial feeds it through one accumulator (the C core's where it runs the trial, the steps its
library.c's hw_lib_trial, else the Python core's WearAccumulator), the cycles cut as params.cycle_mode says:
'master' at the trial's cycle starts (what HipWear.fmu does with the master's cycle_index), 'load' at
the heel strikes the accumulator detects, 'period' every cycle_period (and says so where that is not
the gait's period). Each booked cycle is reported with its start, length, wear per law and mean
cross-shear, and the totals are their sum. The time before the first cycle start is a partial cycle,
not booked (said), and so is the time after the last one.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..citations import check_keys, formatted
from ..errors import ActivityError, HipwearWarning, ParameterError
from .accumulator import WearAccumulator, default_geometry_law
from .activity import Activity
from .frames import mirror_axial_vectors, mirror_vectors
from .laws import BUILTIN_LAWS, get_law
from .limits import check_run_work
from .mesh import CupMesh, mesh_size
from .parameters import Parameters
from .simulation import check_core, native_run
from .sums import weighted_sum

#: a cycle start within this of a sample time [s] (plus 1e-6 of the step) is taken to be at it
START_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Trial:
    """A recorded gait (SI): sample times [s], load on the head pressing it into the cup [N] and the
    head's angular velocity relative to the cup [rad/s] in the pelvis frame, the hip side, and the
    cycle starts (heel strikes) [s], in increasing order, within the trial."""

    name: str
    time: NDArray[np.float64]
    load: NDArray[np.float64]
    omega: NDArray[np.float64]
    side: str = "left"
    cycle_starts: tuple[float, ...] = ()
    source: str = ""
    references: tuple[str, ...] = ()
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "references", check_keys(self.references, f"trial {self.name!r}"))
        t = np.asarray(self.time, dtype=float)
        object.__setattr__(self, "time", t)
        if t.ndim != 1 or t.size < 3:
            raise ActivityError(f"trial {self.name!r}: needs at least 3 samples (two steps)")
        for label in ("load", "omega"):
            arr = np.asarray(getattr(self, label), dtype=float)
            if arr.shape != (t.size, 3):
                raise ActivityError(f"trial {self.name!r}: {label} has shape {arr.shape}, expected ({t.size}, 3)")
            if not np.all(np.isfinite(arr)):
                raise ActivityError(f"trial {self.name!r}: {label} has NaN or infinite values")
            object.__setattr__(self, label, arr)
        if not np.all(np.isfinite(t)) or not np.all(np.diff(t) > 0):
            k = int(np.argmin(np.diff(t))) if np.all(np.isfinite(t)) else 0
            raise ActivityError(f"trial {self.name!r}: time is not increasing at sample {k + 1}")
        if self.side not in ("left", "right"):
            raise ActivityError(f"trial {self.name!r}: side = {self.side!r} is invalid: valid is 'left' or 'right'")
        starts = tuple(float(x) for x in self.cycle_starts)
        if any(not math.isfinite(x) for x in starts) or any(b <= a for a, b in zip(starts, starts[1:])):
            raise ActivityError(f"trial {self.name!r}: cycle_starts = {list(starts)} is invalid: valid is "
                                "increasing finite times [s]")
        if starts and (starts[0] < t[0] - START_TOLERANCE or starts[-1] > t[-1] + START_TOLERANCE):
            raise ActivityError(f"trial {self.name!r}: cycle_starts = {list(starts)} is invalid: valid is times "
                                f"within the trial, [{t[0]:g}, {t[-1]:g}] s")
        object.__setattr__(self, "cycle_starts", starts)

    @property
    def steps(self) -> int:
        return int(self.time.size - 1)

    def start_steps(self) -> NDArray[np.int64]:
        """Index of the step each cycle start falls on: the first step beginning at or after it."""
        t = self.time[:-1]
        dt = np.diff(self.time)
        out = []
        for s in self.cycle_starts:
            k = int(np.searchsorted(t, s - START_TOLERANCE - 1e-6 * float(np.min(dt)), side="left"))
            if k < t.size:
                out.append(k)
        ks = np.array(out, dtype=np.int64)
        if ks.size and np.any(np.diff(ks) < 2):
            k = int(np.argmin(np.diff(ks)))
            raise ActivityError(f"trial {self.name!r}: cycle starts {self.cycle_starts[k]:g} s and "
                                f"{self.cycle_starts[k + 1]:g} s fall on steps {ks[k]} and {ks[k + 1]}: valid is a "
                                "cycle of at least two steps")
        return ks

    def cycle_index(self) -> NDArray[np.int64]:
        """Per step, the cycle it belongs to (0 before the first start): the FMU's cycle_index input."""
        index = np.zeros(self.steps, dtype=np.int64)
        for k in self.start_steps():
            index[k:] += 1
        return index

    def for_side(self, side: str) -> "Trial":
        if side == self.side:
            return self
        return Trial(f"{self.name} (mirrored to {side})", self.time, mirror_vectors(self.load),
                     mirror_axial_vectors(self.omega), side, self.cycle_starts, self.source, self.references,
                     dict(self.meta))

    def cycle_activity(self, k: int) -> Activity:
        """Cycle k (0-based, between cycle starts k and k + 1) as a one-cycle Activity of its own samples
        (period: its length), for simulate."""
        ks = self.start_steps()
        if not 0 <= k < ks.size - 1:
            raise ParameterError("cycle", k, f"0 to {ks.size - 2} (the trial's complete cycles)")
        a, b = int(ks[k]), int(ks[k + 1])
        t = self.time[a:b] - self.time[a]
        return Activity(f"{self.name} cycle {k + 1}", t, self.load[a:b], self.omega[a:b],
                        float(self.time[b] - self.time[a]), self.side, self.source, {}, self.references)

    @classmethod
    def from_activities(cls, activities: Sequence[Activity], name: str = "trial", steps: int = 100) -> "Trial":
        """Cycles of activities one after another, each sampled in `steps` equal steps of its own period;
        cycle starts at each activity's first sample."""
        if not activities:
            raise ParameterError("activities", [], "at least one activity")
        side = activities[0].side
        times, loads, omegas, starts = [], [], [], []
        t0 = 0.0
        for act in activities:
            a = act.for_side(side)
            t, load, omega = a.samples(steps)
            starts.append(t0)
            times.append(t0 + (t - t[0]))
            loads.append(load)
            omegas.append(omega)
            t0 += a.period
        end_load, end_omega = activities[-1].for_side(side).at(activities[-1].time[0])
        time = np.concatenate(times + [np.array([t0])])
        return cls(name, time, np.vstack(loads + [end_load[None, :]]), np.vstack(omegas + [end_omega[None, :]]),
                   side, tuple(starts), "; ".join(dict.fromkeys(a.source for a in activities)),
                   tuple(dict.fromkeys(r for a in activities for r in a.references)))


@dataclass
class TrialCycle:
    """One booked cycle of a trial: start and length [s], wear per law (V [m^3], h_max [m], times
    cycles_per_period), the area-weighted mean cross-shear [-]."""

    start: float
    duration: float
    wear_volume: dict[str, float]
    wear_depth_max: dict[str, float]
    cross_shear_mean: float


@dataclass
class TrialResult:
    """What simulate_trial produced (SI): every booked cycle, the accumulated wear maps, the time of
    the partial cycle before the first start, references and warnings."""

    params: Parameters
    trial: Trial
    mesh: CupMesh
    laws: list[str]
    cycles: list[TrialCycle]
    accumulated: dict[str, NDArray[np.float64]]
    partial_time: float
    references: list[str]
    warnings: list[str] = field(default_factory=list)
    backend: str = ""   # the core that ran: "native", "numba" or "numpy"

    def wear_volume(self, law: str) -> float:
        """V accumulated over the booked cycles [m^3]."""
        return weighted_sum(self._depth(law), self.mesh.area)

    def wear_depth_max(self, law: str) -> float:
        """h_max accumulated over the booked cycles [m]."""
        return float(self._depth(law).max())

    def _depth(self, law: str) -> NDArray[np.float64]:
        if law not in self.accumulated:
            raise ParameterError("wear_law", law, "one of " + ", ".join(self.laws))
        return self.accumulated[law]

    def summary(self) -> dict:
        """The JSON summary (SI): per cycle and in total."""
        return {"trial": self.trial.name, "cycle_mode": self.params.cycle_mode, "cycles_booked": len(self.cycles),
                "partial_time_s": self.partial_time,
                "cycles": [{"start_s": c.start, "duration_s": c.duration, "cross_shear_mean": c.cross_shear_mean,
                            "laws": {law: {"wear_volume_m3": c.wear_volume[law],
                                           "wear_depth_max_m": c.wear_depth_max[law]} for law in self.laws}}
                           for c in self.cycles],
                "laws": {law: {"wear_volume_m3": self.wear_volume(law), "wear_depth_max_m": self.wear_depth_max(law)}
                         for law in self.laws},
                "parameters": self.params.to_dict(), "references": formatted(self.references),
                "warnings": self.warnings}


@dataclass
class TrialStep:
    """What a trial's step leaves for the cycles' report: the cycles it closed, whether a cycle is running
    after it, the last cycle's length [s] and mean CS, and the last closed cycle's V and h_max per law."""

    closed: int
    started: bool
    duration: float
    cross_shear_mean: float
    wear_volume: dict[str, float]
    wear_depth_max: dict[str, float]


def simulate_trial(trial: Trial, params: Parameters | None = None, *, laws: Sequence[str] | None = None,
                   cycles_per_period: float = 1.0, mesh: CupMesh | None = None, work_limit: float | None = None,
                   progress: Callable[[int, int], None] | None = None, backend: str = "auto",
                   threads: int | None = None) -> TrialResult:
    """Wear of a whole trial, cycle by cycle (module docstring). Raises ParameterError where no cycle
    is complete, or cycle_mode 'master' meets a trial without cycle starts. `backend` and `threads` as
    simulate's: the native C core where it runs the trial (TrialResult.backend says which ran)."""
    params = params or Parameters(cycle_mode="master")
    mode = params.cycle_mode
    check_core(backend, threads)
    if mode == "master" and not trial.cycle_starts:
        raise ParameterError("cycle_starts", [], "at least one heel-strike time with cycle_mode 'master' (or "
                             "cycle_mode 'load' to detect them from the load)", "s")
    tr = trial.for_side(params.side)
    starts = set(tr.start_steps().tolist()) if mode == "master" else set()
    nodes = mesh.size if mesh is not None else mesh_size(params.mesh_resolution, params.cup_coverage)
    check_run_work(float(tr.steps) * nodes, work_limit, f"{nodes} nodes x {tr.steps} steps")
    names = [get_law(n).name for n in (laws or BUILTIN_LAWS)]
    run = _native(tr, params, names, cycles_per_period, starts, mesh, progress, backend, threads)
    if run is None:
        run = _PythonTrial(tr, params, names, cycles_per_period, mesh, starts, progress, backend)
    cycles = _cycles(tr, params, run.steps)
    if not cycles:
        raise ParameterError("cycle_mode" if mode != "master" else "cycle_starts", mode if mode != "master" else
                             list(tr.cycle_starts), "a trial with at least one complete cycle: none was booked in "
                             f"{tr.time[-1] - tr.time[0]:g} s ({_why_none(mode, tr)})")
    messages = list(run.notices)
    if run.time_in_cycle > 0.0:
        messages.append(f"the last {run.time_in_cycle:.6g} s, after the last cycle start, are a partial cycle: "
                        "not booked")
    res = TrialResult(params, tr, run.mesh, names, cycles, {n: run.wear[k].copy() for k, n in enumerate(names)},
                      float(run.partial_time), run.references(tr.references), messages, run.backend)
    for m in messages:
        warnings.warn(m, HipwearWarning, stacklevel=2)
    return res


def _native(tr: Trial, params: Parameters, names: list[str], cycles_per_period: float, starts: set, mesh,
            progress, backend: str, threads: int | None):
    """The native core's finished trial, or None where the Python core runs it (simulation.native_run)."""
    marks = np.array([k in starts for k in range(tr.steps)], dtype=np.intc)
    return native_run("trial", backend, mesh, lambda core: core(
        params, names, cycles_per_period, default_geometry_law(names), float(tr.time[0]), np.diff(tr.time),
        tr.load[:-1], tr.omega[:-1], marks, progress, threads))


class _PythonTrial:
    """The trial stepped through the Python core's WearAccumulator, its steps' books made as it goes."""

    def __init__(self, tr: Trial, params: Parameters, names: list[str], cycles_per_period: float, mesh, starts: set,
                 progress, backend: str) -> None:
        self.mesh = mesh or CupMesh.for_parameters(params)
        self.acc = WearAccumulator(params, laws=names, cycles_per_period=cycles_per_period, mesh=self.mesh,
                                   backend="auto" if backend == "native" else backend,
                                   expected_node_steps=float(tr.steps) * self.mesh.size)
        self.acc.run_state.time = float(tr.time[0])   # the accumulator's clock on the trial's: messages name its times
        self.backend = self.acc.backend
        self.steps = list(self._steps(tr, cycles_per_period, starts, progress))
        self.wear = self.acc.wear_depth
        self.notices, self.references = self.acc.notices, self.acc.references
        self.time_in_cycle, self.partial_time = float(self.acc.time_in_cycle), self.acc.run_state.partial_time

    def _steps(self, tr: Trial, cycles_per_period: float, starts: set, progress):
        acc, dts = self.acc, np.diff(tr.time)
        for k in range(tr.steps):
            closed = acc.step(float(dts[k]), tr.load[k], tr.omega[k], new_cycle=k in starts)
            book = TrialStep(closed, acc.cycle_started, acc.last_cycle_duration, 0.0, {}, {})
            if closed:
                depth = {n: cycles_per_period * d for n, d in acc.last_cycle.wear_depth.items()}
                book.wear_volume = {n: weighted_sum(d, self.mesh.area) for n, d in depth.items()}
                book.wear_depth_max = {n: float(d.max()) for n, d in depth.items()}
                book.cross_shear_mean = acc.cross_shear_mean()
            yield book
            if progress is not None:
                progress(k + 1, tr.steps)


def _cycles(tr: Trial, params: Parameters, books: Sequence[TrialStep]) -> list[TrialCycle]:
    """The booked cycles from the steps' books: each begins where the cycle before it closed or where the
    first began ('master', 'load'), or every cycle_period from the trial's start ('period')."""
    mode, cycles = params.cycle_mode, list[TrialCycle]()
    begun, was_started = float(tr.time[0]), mode == "period"
    for k, b in enumerate(books):
        for _ in range(b.closed):   # more than one only where a step spans cycle ends of the fixed clock
            start = float(tr.time[0]) + len(cycles) * params.cycle_period if mode == "period" else begun
            cycles.append(TrialCycle(start, b.duration, dict(b.wear_volume), dict(b.wear_depth_max),
                                     b.cross_shear_mean))
        if mode != "period" and (b.closed or (b.started and not was_started)):
            begun = float(tr.time[k])
        was_started = b.started
    return cycles


def _why_none(mode: str, trial: Trial) -> str:
    if mode == "master":
        return f"{len(trial.cycle_starts)} cycle start(s): a cycle needs a start and the next"
    if mode == "load":
        return "fewer than two heel strikes were detected from the load"
    return "the trial is shorter than cycle_period"
