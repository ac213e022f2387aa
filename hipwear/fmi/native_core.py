"""The C core HipWear.fmu carries, as the library's core: `hipwear.simulate` runs its cycles through it.

The core's C files (fmu_src/native, mirroring hipwear/model by module and function) and
fmu_src/native/library.c, the batch run's step loop, are compiled once into a shared library of this
machine (cc, gcc or clang; else zig cc from the extra 'targets'), kept in the content-keyed cache
of the FMU build (HIPWEAR_CACHE, else ~/.cache/hipwear: the same sources and compiler give the same
binary, a change of either a new one), and called through ctypes: one accumulator per run, one call
per simulated cycle, the maps read back at the end. The arithmetic is the native FMU's, step for
step; the property tests hold it equal to the Python core (hipwear.model), which stays the readable
reference and the fallback where nothing compiles.

Importing this module installs `run` as the model's native core (hipwear.model.simulation.
set_native_core), with `run_trial` as its whole-trial run (hipwear.model.trial.simulate_trial's) and
`open_cycles` as an accumulator stepped a cycle at a time (hipwear.studies.mix's geometry update);
nothing is compiled until a run asks for it. HIPWEAR_NATIVE=off keeps every run on the Python core."""
from __future__ import annotations

import ctypes
import os
import tempfile
import threading
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ..model.accumulator import run_references
from ..model.contact import make_contact_model
from ..model.contact.registry import get_contact_model_class
from ..model.cycle import cycle_result
from ..model.laws import BUILTIN_LAWS, get_law
from ..model.longterm import history_row
from ..model.mesh import CupMesh
from ..model.parameters import Parameters
from ..model.simulation import NativeStopped, set_native_core
from ..model.trial import TrialStep

#: the interface version library.c states (hw_lib_abi)
ABI = 5
TRACE, REPORT, MSG = 10, 5, 1024

_LIB: ctypes.CDLL | None = None
_WHY = ""   # why there is no library ('' before the first try)
_LOCK = threading.Lock()   # one compile a process, whichever thread asks first


def _compile() -> ctypes.CDLL:
    """Compile (or take from the cache) and load the core's shared library."""
    from ..fmu_src.native_build import check_native, compile_shared, find_cc, find_zig, write_library_sources
    check_native()
    cc = find_cc() or find_zig()
    if cc is None:
        raise OSError("no C compiler (cc, gcc or clang on the PATH, or zig cc from pip install 'hipwear[targets]')")
    with tempfile.TemporaryDirectory(prefix="hipwear_core_") as tmp:
        sources = write_library_sources(Path(tmp) / "sources")
        lib = compile_shared(sources, Path(tmp) / "hipwear_core.so", cc, libs=() if os.name == "nt" else ("-pthread",))
        handle = ctypes.CDLL(str(lib))   # loaded before the folder goes (the mapping stays)
    _declare(handle)
    if handle.hw_lib_abi() != ABI:
        raise OSError(f"the native core states interface {handle.hw_lib_abi()}, this hipwear needs {ABI}")
    return handle


def _declare(h: ctypes.CDLL) -> None:
    d, i, p, c = ctypes.c_double, ctypes.c_int, ctypes.c_void_p, ctypes.c_char_p
    dp, ip = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_int)
    h.hw_lib_abi.restype = i
    h.hw_lib_laws.restype = i
    h.hw_lib_variables.restype = i
    h.hw_lib_open.restype = p
    h.hw_lib_open.argtypes = [dp, ip, ctypes.POINTER(c), d, c, c]
    h.hw_lib_close.argtypes = [p]
    h.hw_lib_nodes.restype = i
    h.hw_lib_nodes.argtypes = [p]
    h.hw_lib_cycles.restype = ctypes.c_longlong
    h.hw_lib_cycles.argtypes = [p]
    h.hw_lib_cycle.restype = i
    h.hw_lib_cycle.argtypes = [p, i, dp, dp, dp, dp, dp, c]
    h.hw_lib_maps.argtypes = [p, dp, dp, dp, dp, dp, dp, ctypes.POINTER(ctypes.c_ubyte), dp, dp]
    h.hw_lib_note.restype = c
    h.hw_lib_note.argtypes = [p, i]
    h.hw_lib_pow.restype = i
    h.hw_lib_pow.argtypes = [i, dp, d, dp, i]
    h.hw_lib_threads.restype = i
    h.hw_lib_threads.argtypes = [p, i]
    h.hw_lib_reset.argtypes = [p]
    h.hw_lib_clock.argtypes = [p, d]
    h.hw_lib_set_geometry.argtypes = [p, dp]
    h.hw_lib_trial.restype = i
    h.hw_lib_trial.argtypes = [p, i, dp, dp, dp, ip, dp, c]


def library() -> ctypes.CDLL | None:
    """The loaded core, compiled on first use; None where it cannot be had (why(): the reason)."""
    global _LIB, _WHY
    with _LOCK:
        return _library()


def _library() -> ctypes.CDLL | None:
    global _LIB, _WHY
    if _LIB is None and not _WHY:
        if os.environ.get("HIPWEAR_NATIVE", "").lower() in ("off", "0", "no"):
            _WHY = "HIPWEAR_NATIVE is off"
            return None
        try:
            _LIB = _compile()
        except Exception as exc:   # noqa: BLE001  (any failure to build or load: the Python core runs)
            _WHY = f"the native core could not be built here: {str(exc).splitlines()[0] if str(exc) else exc!r}"
    return _LIB


def why() -> str:
    """Why library() is None ('' when it is not)."""
    return _WHY


def _ptr(a: NDArray, ctype=ctypes.c_double):
    return a.ctypes.data_as(ctypes.POINTER(ctype))


def unsupported(params: Parameters, laws: Sequence[str]) -> str:
    """Why these parameters and laws are not the native core's ('' when they are): a law or contact
    model registered in Python only, or a calibration CSV given by path."""
    from ..fmu_src.native_build import NATIVE_CONTACT_MODELS
    builtin_module = get_contact_model_class("fitted").__module__.rsplit(".", 1)[0]
    if params.contact_model not in NATIVE_CONTACT_MODELS or \
            not get_contact_model_class(params.contact_model).__module__.startswith(builtin_module):
        return f"contact_model {params.contact_model!r} is not one of the native core's {NATIVE_CONTACT_MODELS}"
    model = __name__.rsplit(".", 2)[0] + ".model"   # hipwear.model (another name where an FMU bundles it)
    other = [n for n in laws if n not in BUILTIN_LAWS or not type(get_law(n)).__module__.startswith(model)]
    if other:
        return f"the law(s) {', '.join(other)} are not the native core's (built-in laws only)"
    return ""


def _values(params: Parameters) -> tuple:
    """The parameters as FMU variable values indexed by value reference (hw_params_from_values)."""
    from .variables import all_variables
    names = [v.name for v in all_variables()]
    n = len(names)
    reals, bools = np.zeros(n), np.zeros(n, dtype=np.intc)
    texts = (ctypes.c_char_p * n)()
    keep = []
    for key, value in params.to_dict().items():
        vr = names.index(key)
        if isinstance(value, bool):
            bools[vr] = int(value)
        elif isinstance(value, str):
            keep.append(value.encode())
            texts[vr] = keep[-1]
        else:
            reals[vr] = float(value)
    return reals, bools, texts, keep


def _read_maps(lib, handle, n: int) -> dict:
    """The run's arrays read back (hw_lib_maps): accumulated wear and the last cycle's depth (every built-in
    law x n), the last cycle's maps, the nodes it touched, the worn surface and creep."""
    out: dict[str, NDArray] = {"wear": np.empty((len(BUILTIN_LAWS), n)), "depth": np.zeros((len(BUILTIN_LAWS), n))}
    out.update({k: np.empty(n) for k in ("cs", "p_mean", "sliding", "pv", "geometry", "creep")})   # all written
    touched = np.empty(n, dtype=np.ubyte)
    lib.hw_lib_maps(handle, *(_ptr(out[k]) for k in ("wear", "depth", "cs", "p_mean", "sliding", "pv")),
                    _ptr(touched, ctypes.c_ubyte), _ptr(out["geometry"]), _ptr(out["creep"]))
    out["touched"] = touched.astype(bool)
    return out


def _prepare(params: Parameters, laws: Sequence[str]):
    """What a native run needs first: (the library, the mesh, the contact model, the parameters as values,
    an error buffer), or the line saying why the native core does not run these."""
    why_not = unsupported(params, laws)
    lib = library() if not why_not else None
    if lib is None:
        return why_not or _WHY
    return lib, CupMesh.for_parameters(params), make_contact_model(params), _values(params), \
        ctypes.create_string_buffer(MSG)


def _samples(dts: NDArray, loads: NDArray, omegas: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """The held samples as the library reads them: dt (steps,), load and omega (steps, 3), contiguous."""
    steps = len(dts)
    return (np.ascontiguousarray(dts, dtype=float), np.ascontiguousarray(loads, dtype=float).reshape(steps, 3),
            np.ascontiguousarray(omegas, dtype=float).reshape(steps, 3))


class NativeRun:
    """A finished batch run of the native core, read back: what hipwear.model.simulation needs of an
    accumulator (cycles_completed, last_cycle, wear_depth, notices, history, mesh, law_names, field,
    references)."""

    def __init__(self, params: Parameters, laws: Sequence[str], mesh: CupMesh, lib: ctypes.CDLL, handle: int,
                 history: list, last: dict, contact, maps: dict | None = None) -> None:
        maps = maps if maps is not None else _read_maps(lib, handle, mesh.size)   # given: read after the last step
        pick = [list(BUILTIN_LAWS).index(x) for x in laws]
        self.params, self.mesh, self.law_names, self.contact = params, mesh, list(laws), contact
        self.laws = [get_law(x) for x in laws]
        self.field = contact.field
        self.cycles_completed = int(lib.hw_lib_cycles(handle))
        self.wear_depth = maps["wear"][pick]
        self.geometry_depth, self.creep_depth = maps["geometry"], maps["creep"]
        self.history = history
        self.notices: list[str] = []
        while (text := lib.hw_lib_note(handle, len(self.notices))) is not None:
            self.notices.append(text.decode("utf-8", "replace"))
        self.last_cycle = None
        if self.cycles_completed:
            rep = last["report"]
            depth = {x: maps["depth"][k].copy() for x, k in zip(laws, pick)}
            self.last_cycle = cycle_result(params, self.laws, mesh.area, maps["cs"], maps["p_mean"], maps["sliding"],
                                           maps["pv"], maps["touched"], depth, float(rep[3]), last["trace"],
                                           float(rep[1]), float(rep[2]), float(rep[0]))

    def references(self, activity_references: Sequence[str] = ()) -> list[str]:
        return run_references(self.params, self.laws, self.contact, activity_references)


def run(params: Parameters, laws: Sequence[str], cycles_per_period: float, geometry_law: str, dts: NDArray,
        loads: NDArray, omegas: NDArray, cycles_simulated: int,
        progress: Callable[[int, int], None] | None = None, threads: int | None = None) -> NativeRun | str:
    """`cycles_simulated` cycles of the held samples (dts [s], loads [N], omegas [rad/s]) through the
    native core, its node passes on `threads` threads (None: default_threads); a NativeRun, or a line
    saying why the native core does not run them (unsupported, not compiled here, or an error the core
    met: the Python core then runs the case and says it its own way)."""
    ready = _prepare(params, laws)
    if isinstance(ready, str):
        return ready
    lib, mesh, contact, (reals, bools, texts, _keep), err = ready
    want = default_threads(mesh.size) if threads is None else int(threads)
    key = b"\0".join([reals.tobytes(), bools.tobytes(), *(t or b"" for t in texts), repr(cycles_per_period).encode(),
                      geometry_law.encode()])
    with _KEPT_LOCK:
        handle = _KEPT.pop(key, None) if want == 1 else None
    if handle:
        lib.hw_lib_reset(handle)   # the run as it began at hw_lib_open, its set-up kept
    else:
        handle = lib.hw_lib_open(_ptr(reals), _ptr(bools, ctypes.c_int), texts, float(cycles_per_period),
                                 geometry_law.encode(), err)
    if not handle:
        return "the native core refused the run: " + err.value.decode("utf-8", "replace")
    keep = False
    try:
        if lib.hw_lib_nodes(handle) != mesh.size:
            return f"the native core's mesh has {lib.hw_lib_nodes(handle)} nodes, the Python core's {mesh.size}"
        one = lib.hw_lib_threads(handle, want) == 1
        steps = len(dts)
        dt, ld, om = _samples(dts, loads, omegas)
        trace, report = np.zeros((steps, TRACE)), np.zeros(REPORT)
        history: list = []
        geometry = list(laws).index(geometry_law)   # simulate names one of the laws
        maps = None
        for k in range(int(cycles_simulated)):
            closed = lib.hw_lib_cycle(handle, steps, _ptr(dt), _ptr(ld), _ptr(om), _ptr(trace), _ptr(report), err)
            if closed < 0:
                return "the native core stopped: " + err.value.decode("utf-8", "replace")
            maps = None
            if closed:
                maps = _read_maps(lib, handle, mesh.size)
                history.append(_history_row(lib, handle, maps, mesh, laws, geometry, cycles_per_period))
            if progress is not None:
                progress((k + 1) * steps, int(cycles_simulated) * steps)
        out = NativeRun(params, laws, mesh, lib, handle, history, {"trace": trace, "report": report}, contact, maps)
        keep = one
        return out
    finally:
        _release(lib, handle, key if keep else None)


class NativeTrial:
    """A finished whole-trial run of the native core, read back: what hipwear.model.trial.simulate_trial
    needs (steps: one book a step; wear, notices, time_in_cycle, partial_time, mesh, references)."""

    def __init__(self, params: Parameters, laws: Sequence[str], mesh: CupMesh, lib: ctypes.CDLL, handle: int,
                 rows: NDArray, contact) -> None:
        pick = [list(BUILTIN_LAWS).index(x) for x in laws]
        n_laws = len(BUILTIN_LAWS)
        self.params, self.mesh, self.laws, self.contact, self.backend = params, mesh, [get_law(x) for x in laws], \
            contact, "native"
        self.steps = [TrialStep(int(r[0]), bool(r[1]), float(r[2]), float(r[3]) if r[0] else 0.0,
                            {x: float(r[6 + k]) for x, k in zip(laws, pick)} if r[0] else {},
                            {x: float(r[6 + n_laws + k]) for x, k in zip(laws, pick)} if r[0] else {})
                      for r in rows]
        self.time_in_cycle, self.partial_time = float(rows[-1, 4]), float(rows[-1, 5])
        self.wear = _read_maps(lib, handle, mesh.size)["wear"][pick]
        self.notices: list[str] = []
        while (text := lib.hw_lib_note(handle, len(self.notices))) is not None:
            self.notices.append(text.decode("utf-8", "replace"))

    def references(self, activity_references: Sequence[str] = ()) -> list[str]:
        return run_references(self.params, self.laws, self.contact, activity_references)


def run_trial(params: Parameters, laws: Sequence[str], cycles_per_period: float, geometry_law: str, t0: float,
              dts: NDArray, loads: NDArray, omegas: NDArray, marks: NDArray,
              progress: Callable[[int, int], None] | None = None, threads: int | None = None) -> NativeTrial | str:
    """A whole trial through the native core (hw_lib_trial), its clock starting at t0 [s]: the samples held
    over steps dts [s], marks nonzero where a cycle starts (cycle_mode 'master'); a NativeTrial, or a
    line saying why the native core does not run it (as run's)."""
    opened = _open(params, laws, cycles_per_period, geometry_law)
    if isinstance(opened, str):
        return opened
    lib, mesh, contact, handle, err = opened
    try:
        lib.hw_lib_threads(handle, default_threads(mesh.size) if threads is None else int(threads))
        lib.hw_lib_clock(handle, float(t0))
        steps = len(dts)
        dt, ld, om = _samples(dts, loads, omegas)
        mk = np.ascontiguousarray(marks, dtype=np.intc)
        rows = np.zeros((steps, 6 + 2 * len(BUILTIN_LAWS)))
        part = steps if progress is None else max(1, steps // 100)   # progress about every 1 %
        for a in range(0, steps, part):
            b = min(steps, a + part)
            if lib.hw_lib_trial(handle, b - a, _ptr(dt[a:]), _ptr(ld[a:]), _ptr(om[a:]), _ptr(mk[a:], ctypes.c_int),
                                _ptr(rows[a:]), err) < 0:
                return "the native core stopped: " + err.value.decode("utf-8", "replace")
            if progress is not None:
                progress(b, steps)
        return NativeTrial(params, laws, mesh, lib, handle, rows, contact)
    finally:
        lib.hw_lib_close(handle)


class NativeCycles:
    """An accumulator of the native core stepped a cycle at a time from Python, for a caller that changes
    its worn surface between cycles (hipwear.studies.mix's geometry update): wear_depth (laws x n),
    law_names, law_index, set_geometry, run_cycle, notices, references, close. run_cycle raises
    NativeStopped where the core meets an error (the caller reruns on the Python core, which says it)."""

    def __init__(self, params: Parameters, laws: Sequence[str], mesh: CupMesh, lib: ctypes.CDLL, handle: int,
                 contact) -> None:
        self.params, self.mesh, self.law_names, self.contact = params, mesh, list(laws), contact
        self._lib, self._handle, self._pick = lib, handle, [list(BUILTIN_LAWS).index(x) for x in laws]
        self._err = ctypes.create_string_buffer(MSG)

    def law_index(self, name: str) -> int:
        return self.law_names.index(name)

    @property
    def wear_depth(self) -> NDArray:
        return _read_maps(self._lib, self._handle, self.mesh.size)["wear"][self._pick]

    def set_geometry(self, depth: NDArray) -> None:
        self._lib.hw_lib_set_geometry(self._handle, _ptr(np.ascontiguousarray(depth, dtype=float)))

    def run_cycle(self, dts: NDArray, loads: NDArray, omegas: NDArray) -> None:
        dt, ld, om = _samples(dts, loads, omegas)
        trace, report = np.zeros((len(dt), TRACE)), np.zeros(REPORT)
        if self._lib.hw_lib_cycle(self._handle, len(dt), _ptr(dt), _ptr(ld), _ptr(om), _ptr(trace), _ptr(report),
                                  self._err) < 0:
            raise NativeStopped(self._err.value.decode("utf-8", "replace"))

    @property
    def notices(self) -> list[str]:
        out: list[str] = []
        while (text := self._lib.hw_lib_note(self._handle, len(out))) is not None:
            out.append(text.decode("utf-8", "replace"))
        return out

    def references(self, activity_references: Sequence[str] = ()) -> list[str]:
        return run_references(self.params, [get_law(x) for x in self.law_names], self.contact, activity_references)

    def close(self) -> None:
        if self._handle:
            self._lib.hw_lib_close(self._handle)
            self._handle = 0


def open_cycles(params: Parameters, laws: Sequence[str], cycles_per_period: float,
                geometry_law: str) -> NativeCycles | str:
    """A NativeCycles of these parameters (one thread), or the line saying why the native core does not
    run them."""
    opened = _open(params, laws, cycles_per_period, geometry_law)
    if isinstance(opened, str):
        return opened
    lib, mesh, contact, handle, _err = opened
    return NativeCycles(params, laws, mesh, lib, handle, contact)


def _open(params: Parameters, laws: Sequence[str], cycles_per_period: float, geometry_law: str):
    """A fresh accumulator of the native core: (the library, the mesh, the contact model, its handle, an
    error buffer), or the line saying why there is none (closed again where its mesh is not the Python
    core's)."""
    ready = _prepare(params, laws)
    if isinstance(ready, str):
        return ready
    lib, mesh, contact, (reals, bools, texts, _keep), err = ready
    handle = lib.hw_lib_open(_ptr(reals), _ptr(bools, ctypes.c_int), texts, float(cycles_per_period),
                             geometry_law.encode(), err)
    if not handle:
        return "the native core refused the run: " + err.value.decode("utf-8", "replace")
    nodes = lib.hw_lib_nodes(handle)
    if nodes != mesh.size:
        lib.hw_lib_close(handle)
        return f"the native core's mesh has {nodes} nodes, the Python core's {mesh.size}"
    return lib, mesh, contact, handle, err


#: accumulators kept for a next run of the same parameters (hw_lib_reset instead of building the mesh,
#: contact model and arrays again), the last KEEP of them; only those of one thread, so that no thread
#: outlives a run (a fork finds none), and none across a fork
KEEP = 2
_KEPT: dict[bytes, int] = {}
_KEPT_LOCK = threading.Lock()


def _release(lib, handle: int, key: bytes | None) -> None:
    """Keep a finished run's accumulator under `key` (None: close it), closing the oldest kept past KEEP."""
    drop = [handle] if key is None else []
    with _KEPT_LOCK:
        if key is not None:
            if key in _KEPT:
                drop.append(_KEPT.pop(key))
            _KEPT[key] = handle
            while len(_KEPT) > KEEP:
                drop.append(_KEPT.pop(next(iter(_KEPT))))
    for h in drop:
        lib.hw_lib_close(h)


def _forget_kept() -> None:   # in a forked child: the parent's accumulators are not this process's to reuse
    global _KEPT_LOCK
    _KEPT.clear()
    _KEPT_LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_kept)


#: nodes a thread is given at least before a run takes a second one: below, the threads' hand-over each
#: step (tens of microseconds) costs about what they save (docs/benchmarks.md measures 1 and 2 threads)
NODES_PER_THREAD = 40_000


def default_threads(nodes: int) -> int:
    """Threads a run of `nodes` nodes takes by default: one per NODES_PER_THREAD nodes, at most the
    processors this process may use."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, nodes // NODES_PER_THREAD))


def _history_row(lib, handle, maps: dict, mesh: CupMesh, laws: Sequence[str], geometry: int,
                 cycles_per_period: float) -> dict:
    """The history row of the cycle just booked (hipwear.model.longterm.history_row), from its maps."""
    pick = [list(BUILTIN_LAWS).index(x) for x in laws]
    real = float(lib.hw_lib_cycles(handle)) * cycles_per_period
    return history_row(real, maps["wear"][pick], maps["creep"], geometry, laws, mesh.area)


set_native_core(run, run_trial, open_cycles)
