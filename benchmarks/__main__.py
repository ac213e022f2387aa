"""Benchmarks of hipwear, measured side by side in one run (ratios, not absolute timings alone).

    python -m benchmarks            # full: 1 deg and 0.8 deg meshes, FMU overhead, scaling
    python -m benchmarks --short    # a quick pass on small meshes (run by the test suite)

Each row states its target (issues 7 and 34, 2 cores): the cores of hipwear.simulate and the native
FMU against simulate with numba (<= 0.35), the native step loop against the bound of the bandwidth
and flop rate measured in the same run, the FMU's overhead under fmpy, the FE calibration, long-term
runs, a rebuilt FMU, sweep workers and start-up. Prints a Markdown table at the end; docs/benchmarks.md
quotes one such run.
"""
from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import hipwear as hw
from hipwear.model.cross_shear import cross_shear


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cycle_runner(params, activity, backend, steps=None):
    mesh = hw.CupMesh.for_parameters(params)
    t, loads, omegas = activity.samples(steps)
    dt = activity.period / len(t)

    def run():
        acc = hw.WearAccumulator(params, mesh=mesh, backend=backend)
        for k in range(len(t)):
            acc.step(dt, loads[k], omegas[k])
        return acc
    run()  # warm-up (numba compiles on first use)
    return mesh, run


def bench_cross_shear(rows, short):
    """Closed form against the paper's numerical minimisation over the orientation angle, per node,
    on the same accumulated tensors M."""
    from scipy.optimize import minimize_scalar
    act = hw.load_activity("iso14242-1")
    acc = hw.WearAccumulator(hw.Parameters(mesh_resolution=math.radians(3 if short else 1)))
    t, loads, omegas = act.samples()
    for k in range(len(t) - 1):
        acc.step(0.01, loads[k], omegas[k])
    m11, m12, m22 = acc.cycle_integrals.integrals[3], acc.cycle_integrals.integrals[4], acc.cycle_integrals.integrals[5]
    nodes = np.flatnonzero(acc.cycle_integrals.touched)
    nodes = nodes[: 300 if short else 2000]
    a, b, c = m11[nodes], m12[nodes], m22[nodes]

    def closed():
        return cross_shear(a, b, c)

    def numeric():
        out = np.empty(nodes.size)
        for i in range(nodes.size):
            tr = a[i] + c[i]

            def w_perp(al, i=i, tr=tr):  # work across orientation al: trace - mu^T M mu
                ca, sa = math.cos(al), math.sin(al)
                return tr - (a[i] * ca * ca + 2 * b[i] * ca * sa + c[i] * sa * sa)
            grid = np.linspace(0.0, math.pi, 37)
            k = int(np.argmin([w_perp(g) for g in grid]))
            d = grid[1] - grid[0]  # W_perp is pi-periodic: the bracket may cross 0 or pi
            r = minimize_scalar(w_perp, bounds=(grid[k] - d, grid[k] + d), method="bounded",
                                options={"xatol": 1e-10})
            out[i] = r.fun / tr if tr > 0 else 0.0
        return out
    cf = closed()
    nm = numeric()
    err = float(np.max(np.abs(cf - nm)))
    t_cf = best_of(closed, 20)
    t_nm = best_of(numeric, 1)
    rows.append(("cross-shear: closed form vs per-node minimisation (scipy)",
                 f"{nodes.size} nodes: {t_nm * 1e3:.1f} ms vs {t_cf * 1e6:.1f} us", f"{t_nm / t_cf:,.0f}x faster",
                 f"max abs diff {err:.1e}", ">= 1000x, 1e-6"))


def bench_cycle(rows, short):
    act = hw.load_activity("iso14242-1")
    degs = (2.0,) if short else (1.0, 0.8)
    for deg in degs:
        prm = hw.Parameters(mesh_resolution=math.radians(deg))
        res = {}
        for backend in ("numpy", "numba"):
            mesh, run = cycle_runner(prm, act, backend)
            res[backend] = best_of(run, 2 if short else 3)
        n = mesh.size * 100
        rows.append((f"one cycle, 100 steps, {deg:g} deg mesh ({mesh.size} nodes), all laws",
                     f"numba {res['numba'] * 1e3:.1f} ms ({n / res['numba']:.2e} node-steps/s); "
                     f"numpy {res['numpy'] * 1e3:.1f} ms", f"numpy/numba {res['numpy'] / res['numba']:.2f}",
                     "", "<= 0.1 s, >= 3e7 node-steps/s"))


def bench_trial(rows, short):
    """A walked trial (strides of 0.9-1.3 s, cycle_mode 'master') through simulate_trial on each core, CPU
    time, interleaved: the C core against the Python core's numba and numpy backends."""
    import warnings
    from dataclasses import replace
    from hipwear.model.trial import Trial, simulate_trial
    iso = hw.load_activity("iso14242-1")
    strides = (0.9, 1.1) if short else (0.9, 1.1, 1.3, 1.0, 1.05)
    trial = Trial.from_activities([replace(iso, time=iso.time * T, omega=iso.omega / T, period=T, name=f"iso x{T}")
                                   for T in strides], "warped-iso")
    prm = hw.Parameters(cycle_mode="master", mesh_resolution=math.radians(3.0 if short else 1.0))
    cpu: dict[str, list[float]] = {}
    volume = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        backends = [b for b in ("native", "numba", "numpy")
                    if b == "numpy" or simulate_trial(trial, prm, backend=b).backend == b]
        for _ in range(2 if short else 3):
            for b in backends:
                t0 = time.process_time()
                res = simulate_trial(trial, prm, backend=b, threads=1)
                cpu.setdefault(b, []).append(time.process_time() - t0)
                volume[b] = res.wear_volume("liu_cross_shear")
    m = {b: min(v) for b, v in cpu.items()}
    ref = "numba" if "numba" in m else "numpy"
    nodes = hw.CupMesh.for_parameters(prm).size
    rows.append((f"a walked trial, {len(strides)} strides of 0.9-1.3 s ({trial.steps} steps), "
                 f"{math.degrees(prm.mesh_resolution):g} deg mesh ({nodes} nodes), simulate_trial, CPU time, "
                 "one thread",
                 ", ".join(f"{b} {v:.2f} s" for b, v in m.items()),
                 ", ".join(f"{b}/{ref} {v / m[ref]:.2f}" for b, v in m.items() if b != ref),
                 "same V: " + ", ".join(f"{b} {abs(v / volume['numpy'] - 1):.1e}" for b, v in volume.items()
                                        if b != "numpy"), "the C core, as simulate's"))


def bench_scaling(rows, short):
    """Cost against nodes and against steps: time per node-step should stay flat (linear cost)."""
    act = hw.load_activity("iso14242-1")
    per_node = []
    for deg in ((4.0, 3.0, 2.0) if short else (3.0, 2.0, 1.5, 1.0, 0.8)):
        prm = hw.Parameters(mesh_resolution=math.radians(deg))
        mesh, run = cycle_runner(prm, act, "auto")
        per_node.append((mesh.size, best_of(run, 2) / (mesh.size * 100)))
    per_step = []
    prm = hw.Parameters(mesh_resolution=math.radians(2.0))
    for steps in ((50, 100) if short else (50, 100, 200, 400)):
        mesh, run = cycle_runner(prm, act, "auto", steps)
        per_step.append((steps, best_of(run, 2) / (mesh.size * steps)))
    base = per_node[-1][1]
    rows.append(("scaling with nodes (ns per node-step)",
                 ", ".join(f"{n}: {1e9 * t:.1f}" for n, t in per_node),
                 f"largest/smallest mesh cost ratio per node-step {per_node[0][1] / base:.2f}", "", "linear"))
    rows.append(("scaling with steps, 2 deg mesh (ns per node-step)",
                 ", ".join(f"{s}: {1e9 * t:.1f}" for s, t in per_step),
                 f"per node-step, most/fewest steps {per_step[-1][1] / per_step[0][1]:.2f}", "", "linear"))


def bench_fmu(rows, short):
    """HipWear.fmu's two runtimes against the library, the same cycles, measured interleaved: the
    raw FMI calls of fmpy's ctypes bindings (the FMU's own cost), fmpy's FMU2Slave methods (plus
    fmpy's per-call wrappers) and fmpy.simulate_fmu (plus input interpolation and recording), beside
    hipwear.simulate (its default core: the native one where it compiles), the numba kernel's accumulator and the direct
    accumulator call."""
    from fmpy import extract, read_model_description
    from hipwear.fmi.cosim import run_fmu
    from hipwear.fmu_src.build import build_fmu
    from hipwear.model.kernels import load_numba_integrate
    act = hw.load_activity("iso14242-1")
    t, loads, omegas = act.samples()
    cycles = 1 if short else 3
    with tempfile.TemporaryDirectory() as tmp:
        fmus = {"native": build_fmu(Path(tmp) / "native" / "HipWear.fmu", runtime="auto"),
                "python": build_fmu(Path(tmp) / "python" / "HipWear.fmu", runtime="python")}
        mds = {k: read_model_description(str(f)) for k, f in fmus.items()}
        if mds["native"].coSimulation.needsExecutionTool:
            del fmus["native"]   # no C compiler: only the Python runtime exists here
        unz = {k: extract(str(f)) for k, f in fmus.items()}
        vr = {v.name: v.valueReference for v in mds["python"].modelVariables}
        ins = [vr[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")]
        outs = [vr["wear_volume"], vr["wear_depth_max"], vr["contact_pressure_max"]]
        for deg in ((2.0,) if short else (1.0, 0.8)):
            prm = hw.Parameters(mesh_resolution=math.radians(deg))
            mesh = hw.CupMesh.for_parameters(prm)

            def make_fmu(kind, prm=prm):
                return _make_fmu(mds[kind], unz[kind], vr, prm)

            def slave_loop(f):
                return _slave_loop(f, ins, outs, vr["wear_volume"], loads, omegas, cycles)

            def raw_loop(f):
                return _raw_loop(f, ins, outs, vr["wear_volume"], loads, omegas, cycles)

            def direct_loop(backend, prm=prm, mesh=mesh):
                acc = hw.WearAccumulator(prm, mesh=mesh, backend=backend)
                t0 = time.perf_counter()
                for _ in range(cycles):
                    for k in range(len(t)):
                        acc.step(0.01, loads[k], omegas[k])
                return time.perf_counter() - t0, acc.wear_volume("liu_cross_shear")

            numba = load_numba_integrate() is not None
            if numba:
                direct_loop("numba")   # compile (or load the cache) before timing
            res: dict[str, list[float]] = {}
            v_fmu: dict[str, float] = {}
            for _ in range(2 if short else 5):  # interleaved: all see the same machine state
                for kind in fmus:
                    for name, loop in (("raw", raw_loop), ("slave", slave_loop)):
                        f = make_fmu(kind)
                        t0 = time.perf_counter()
                        v_fmu[kind] = loop(f)
                        res.setdefault(f"{kind} {name}", []).append(time.perf_counter() - t0)
                        f.terminate()
                        f.freeInstance()
                    t0 = time.perf_counter()
                    run_fmu(fmus[kind], act, prm, cycles=cycles, outputs=["wear_volume"])
                    res.setdefault(f"{kind} simulate_fmu", []).append(time.perf_counter() - t0)
                dt_direct, v_direct = direct_loop("numpy")
                res.setdefault("direct", []).append(dt_direct)
                if numba:
                    res.setdefault("numba", []).append(direct_loop("numba")[0])
                t0 = time.perf_counter()
                hw.simulate(act, prm, cycles_simulated=cycles)
                res.setdefault("batch", []).append(time.perf_counter() - t0)
            label = f"{deg:g} deg mesh ({mesh.size} nodes), {cycles} cycle(s) of 100 steps"
            _fmu_rows(rows, {k: min(v) for k, v in res.items()}, v_fmu, v_direct, label)


def _make_fmu(md, unzipdir, vr, prm):
    from fmpy.fmi2 import FMU2Slave
    f = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="HipWear", instanceName="bench")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.setReal([vr["mesh_resolution"]], [prm.mesh_resolution])
    f.exitInitializationMode()
    return f


def _slave_loop(f, ins, outs, volume, loads, omegas, cycles) -> float:
    """fmpy's FMU2Slave methods, a step at a time."""
    time_ = 0.0
    for _ in range(cycles):
        for k in range(len(loads)):
            f.setReal(ins, [*loads[k], *omegas[k]])
            f.doStep(currentCommunicationPoint=time_, communicationStepSize=0.01)
            f.getReal(outs)
            time_ += 0.01
    return f.getReal([volume])[0]


def _raw_loop(f, ins, outs, volume, loads, omegas, cycles) -> float:
    """The raw FMI calls through fmpy's ctypes bindings: the FMU's own cost."""
    from ctypes import c_double, c_uint
    vin, vout, buf = (c_uint * 6)(*ins), (c_uint * 3)(*outs), (c_double * 3)()
    rows_ = [(c_double * 6)(*loads[k], *omegas[k]) for k in range(len(loads))]
    time_ = 0.0
    for _ in range(cycles):
        for k in range(len(loads)):
            f.fmi2SetReal(f.component, vin, 6, rows_[k])
            f.fmi2DoStep(f.component, time_, 0.01, 1)
            f.fmi2GetReal(f.component, vout, 3, buf)
            time_ += 0.01
    return f.getReal([volume])[0]


def _fmu_rows(rows, m: dict, v_fmu: dict, v_direct: float, label: str) -> None:
    """The FMU benchmark's rows from the best times `m` [s] of each way."""
    if "native raw" in m:
        rows.append((f"HipWear.fmu native, raw FMI calls through fmpy's bindings vs hipwear.simulate, {label}",
                     f"{m['native raw'] * 1e3:.1f} ms vs {m['batch'] * 1e3:.1f} ms",
                     f"ratio {m['native raw'] / m['batch']:.3f}",
                     f"same V: {abs(v_fmu['native'] / v_direct - 1):.1e}", "<= 1.0"))
        if "numba" in m:
            rows.append((f"HipWear.fmu native, raw FMI calls vs the numba kernel's accumulator, {label}",
                         f"{m['native raw'] * 1e3:.1f} ms vs {m['numba'] * 1e3:.1f} ms",
                         f"ratio {m['native raw'] / m['numba']:.3f}", "", ""))
        rows.append((f"HipWear.fmu native, fmpy.simulate_fmu vs hipwear.simulate (both with setup), {label}",
                     f"{m['native simulate_fmu'] * 1e3:.1f} ms vs {m['batch'] * 1e3:.1f} ms",
                     f"ratio {m['native simulate_fmu'] / m['batch']:.3f}", "", ""))
    rows.append((f"HipWear.fmu python runtime, raw FMI calls vs direct accumulator, {label}",
                 f"{m['python raw'] * 1e3:.1f} ms vs {m['direct'] * 1e3:.1f} ms",
                 f"ratio {m['python raw'] / m['direct']:.3f}",
                 f"same V: {abs(v_fmu['python'] / v_direct - 1):.1e}", "<= 1.10"))
    rows.append((f"HipWear.fmu python runtime, fmpy FMU2Slave methods vs direct accumulator, {label}",
                 f"{m['python slave'] * 1e3:.1f} ms vs {m['direct'] * 1e3:.1f} ms",
                 f"ratio {m['python slave'] / m['direct']:.3f}", "", "<= 1.10"))


def bench_fe(rows, short):
    """FE calibration of the default implant, 0-3000 N in 100 N steps at the converged mesh."""
    from hipwear.model.contact.fe import FEMeshSpec, calibrate
    spec = FEMeshSpec(90, 8) if short else FEMeshSpec()
    loads = np.arange(0.0, 3000.0 + 1e-9, 500.0 if short else 100.0)
    t0 = time.perf_counter()
    res = calibrate(hw.Parameters(), loads, spec)
    dt = time.perf_counter() - t0
    one = ""
    try:
        from threadpoolctl import threadpool_limits
        with threadpool_limits(1):
            t0 = time.perf_counter()
            calibrate(hw.Parameters(), loads, spec)
            one = f"; default / one BLAS thread {dt / (time.perf_counter() - t0):.2f}"
    except ImportError:
        one = "; one-thread run skipped (threadpoolctl absent)"
    from hipwear.model.contact import ElasticFoundation
    ef = ElasticFoundation(hw.Parameters())
    t0 = time.perf_counter()
    for f in loads[1:]:
        ef.patch(float(f))
    t_ef = time.perf_counter() - t0
    rows.append((f"FE contact calibration 0-3000 N, {len(loads)} loads, {spec.n_theta}x{spec.n_thickness} mesh",
                 f"{dt:.2f} s (elastic foundation, same loads: {t_ef * 1e3:.2f} ms)", f"FE/EF {dt / t_ef:,.0f}{one}",
                 f"fit error max {res['fit_error'].max():.3f} p_max", "<= 60 s"))


def bench_long_term(rows, short):
    """10 Mc with the geometry updated every 0.25 Mc (40 cycles on the worn-surface contact)."""
    from hipwear.model.simulation import simulate_long_term
    act = hw.load_activity("iso14242-1")
    cycles, every = (2e6, 0.5e6) if short else (10e6, 0.25e6)
    prm = hw.Parameters()
    t0 = time.perf_counter()
    res = simulate_long_term(act, prm, cycles=cycles, update_every=every, geometry_law="archard_constant")
    dt = time.perf_counter() - t0
    t0 = time.perf_counter()
    hw.simulate(act, prm, cycles=cycles)
    t_one = time.perf_counter() - t0
    rows.append((f"long-term: {cycles / 1e6:g} Mc, geometry update every {every / 1e6:g} Mc ({res.mesh.size} nodes)",
                 f"{dt:.2f} s (one cycle scaled, no update: {t_one * 1e3:.0f} ms)", f"{dt / t_one:.0f}x one cycle",
                 f"V {1e9 * res.wear_volume('archard_constant'):.0f} mm^3", "<= 5 s"))


def _process_seconds(cmd, repeat: int, **kw) -> list[float]:
    """Wall times of `cmd` run as whole processes, after one untimed warm-up run (which fills the
    caches: numba's kernel cache, the OS file cache)."""
    import subprocess
    subprocess.run(cmd, check=True, capture_output=True, **kw)
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, **kw)
        out.append(time.perf_counter() - t0)
    return out


FMU_SCRIPT = """instantiate {guid} {uri}
setup 0
enter
exit
setr {load} 2000
setr {omega} 1.0
step 0 0.01
term
free
"""


def bench_startup(rows, short):
    """Start-up as whole processes: `hipwear run` on the defaults, and HipWear.fmu loaded by a fresh
    C host process (tests/c_host, no Python of its own) up to its first step."""
    import shutil
    import subprocess
    import xml.etree.ElementTree as ET
    import zipfile
    from hipwear.fmu_src.build import build_fmu
    repeat = 3 if short else 7
    exe = [sys.executable, "-m", "hipwear", "run", "--activity", "iso14242-1"]
    with tempfile.TemporaryDirectory() as tmp:
        ts = _process_seconds(exe, repeat, cwd=tmp)
        rows.append(("start-up: `hipwear run` on the defaults, whole process (wall)",
                     f"median {np.median(ts):.2f} s (min {min(ts):.2f}, max {max(ts):.2f}) of {repeat}",
                     "", "second run on", "<= 0.4 s"))
        cc = shutil.which("cc") or shutil.which("gcc")
        if cc is None:
            rows.append(("start-up: HipWear.fmu in a fresh C host", "skipped: no C compiler", "", "", "<= 0.5 s"))
            return
        host = Path(tmp) / "host"
        subprocess.run([cc, "-O1", "-o", str(host), str(Path(__file__).resolve().parent.parent / "tests" / "c_host"
                                                     / "fmi2_script_host.c"), "-ldl"], check=True)
        for runtime, target in (("native", "<= 0.05 s"), ("python", "<= 0.5 s")):
            fmu = build_fmu(Path(tmp) / runtime / "HipWear.fmu", runtime=runtime)
            unz = Path(tmp) / f"unz_{runtime}"
            with zipfile.ZipFile(fmu) as z:
                z.extractall(unz)
            md = ET.parse(unz / "modelDescription.xml").getroot()
            vr = {v.get("name"): v.get("valueReference") for v in md.find("ModelVariables")}
            script = FMU_SCRIPT.format(guid=md.get("guid"), uri=(unz / "resources").as_uri(), load=vr["load_z"],
                                       omega=vr["omega_y"])
            env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "LD_PRELOAD"))}
            ts = _process_seconds([str(host), str(unz / "binaries" / "linux64" / "HipWear.so")], repeat,
                                  input=script.encode(), env=env)
            rows.append((f"start-up: HipWear.fmu ({runtime} runtime) in a fresh C host process: load, instantiate, "
                         "initialize, first step", f"median {np.median(ts):.3f} s (min {min(ts):.3f}, max "
                         f"{max(ts):.3f}) of {repeat}", "", "second use on", target))


#: per node-step of the kernel, as counted in issue 34's profile: floating-point operations and bytes
#: moved (the basis row, the integrals read and written, the area and normal of a node in contact)
KERNEL_FLOPS, KERNEL_BYTES = 22, 113


def copy_bandwidth(nbytes: int, repeat: int = 5) -> float:
    """Copy bandwidth [B/s, read and write] for a working set of `nbytes`: copied again and again, so that
    it stays in whichever cache level it fits (as the kernel's arrays do between steps)."""
    n = max(1024, nbytes // 16)   # two buffers of nbytes / 2
    a, b = np.ones(n), np.empty(n)
    reps = max(1, int(2e8 // (2 * a.nbytes)))   # about 0.2 GB moved a timing

    def copies():
        for _ in range(reps):
            np.copyto(b, a)
    copies()
    return reps * 2 * a.nbytes / best_of(copies, repeat)


def machine_bound(short: bool) -> tuple[float, float, str]:
    """This run's memory bandwidth [B/s] (a large copy: read and write) and one core's floating-point
    rate [flop/s] (a matrix product on one BLAS thread where threadpoolctl can pin it), and how."""
    n = (8 if short else 32) * 2 ** 20
    a, b = np.ones(n), np.empty(n)
    bw = 2 * a.nbytes / best_of(lambda: np.copyto(b, a), 3 if short else 5)
    m = np.random.default_rng(1).random((1000, 1000))
    try:
        from threadpoolctl import threadpool_limits
        limit, how = threadpool_limits(1), "one BLAS thread"
    except ImportError:
        limit, how = None, "all BLAS threads (threadpoolctl absent)"
    try:
        flops = 2e9 / best_of(lambda: m @ m, 3)
    finally:
        if limit is not None:
            limit.restore_original_limits()
    return bw, flops, how


def bench_core(rows, short):
    """One ISO cycle (100 steps, all laws) through hipwear.simulate's cores and the native FMU, as
    CPU time, ratios to simulate with numba; the native step loop alone (hipwear.fmi.native_core's
    hw_lib_cycle, no set-up) against the bound of this run's bandwidth and flop rate."""
    import warnings
    from hipwear.fmi import native_core
    from hipwear.fmu_src.build import build_fmu
    from fmpy import extract, read_model_description
    act = hw.load_activity("iso14242-1")
    t, loads, omegas = act.samples()
    dts = np.full(len(t), act.period / len(t))
    bw, flops, how = machine_bound(short)
    bound = max(KERNEL_FLOPS / flops, KERNEL_BYTES / bw)
    rows.append(("the machine's bound for the kernel (this run; memory: a copy far larger than the caches)",
                 f"{bw / 1e9:.1f} GB/s copy, {flops / 1e9:.1f} GFLOP/s ({how})", f"{1e9 * bound:.2f} ns per node-step",
                 f"{KERNEL_FLOPS} flops, {KERNEL_BYTES} B a node-step", ""))
    lib = native_core.library()
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build_fmu(Path(tmp) / "HipWear.fmu", runtime="auto")
        md = read_model_description(str(fmu))
        native_fmu = not md.coSimulation.needsExecutionTool
        unz = extract(str(fmu))
        vr = {v.name: v.valueReference for v in md.modelVariables}
        ins = [vr[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")]
        outs = [vr["wear_volume"], vr["wear_depth_max"], vr["contact_pressure_max"]]
        for deg in ((3.0, 2.0) if short else (2.0, 1.0, 0.5)):
            prm = hw.Parameters(mesh_resolution=math.radians(deg), cycle_period=act.period)
            nodes = hw.CupMesh.for_parameters(prm).size
            work = nodes * len(t)
            cpu: dict[str, list[float]] = {}

            def timed(key, fn, cpu=cpu):
                t0 = time.process_time()
                fn()
                cpu.setdefault(key, []).append(time.process_time() - t0)

            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for b in ("native", "numba", "numpy"):
                    hw.simulate(act, prm, backend=b if b != "native" or lib is not None else "numpy", threads=1)
                for _ in range(2 if short else 5):   # interleaved: every way sees the same machine
                    for b in ("native", "numba", "numpy"):
                        if b == "native" and lib is None:
                            continue
                        timed(b, lambda b=b, prm=prm: hw.simulate(act, prm, backend=b, threads=1))
                    if native_fmu:
                        f = _make_fmu(md, unz, vr, prm)
                        timed("fmu", lambda f=f: _raw_loop(f, ins, outs, vr["wear_volume"], loads, omegas, 1))
                        f.terminate()
                        f.freeInstance()
                    if lib is not None:
                        run, close = _native_loop(lib, prm, dts, loads, omegas)
                        timed("loop", run)
                        close()
            m = {k: min(v) for k, v in cpu.items()}
            ref = m["numba"]
            cells = [f"simulate numba {1e9 * ref / work:.1f} ns/node-step"]
            ratios = []
            for key, name in (("native", "simulate native (default)"), ("numpy", "simulate numpy"),
                              ("fmu", "native FMU, raw FMI calls"), ("loop", "native step loop alone")):
                if key in m:
                    cells.append(f"{name} {1e9 * m[key] / work:.1f}")
                    ratios.append(f"{key} {m[key] / ref:.2f}")
            cache_bw = copy_bandwidth(nodes * KERNEL_BYTES, 3 if short else 5)
            near = max(KERNEL_FLOPS / flops, KERNEL_BYTES / cache_bw)   # the bound at this working set
            check = (f"step loop / bound {m['loop'] / work / bound:.1f}; / the bound at its working set "
                     f"({nodes * KERNEL_BYTES / 1e6:.1f} MB, {cache_bw / 1e9:.1f} GB/s: {1e9 * near:.2f} ns) "
                     f"{m['loop'] / work / near:.1f}" if "loop" in m else "")
            rows.append((f"one ISO cycle, 100 steps, {deg:g} deg mesh ({nodes} nodes), CPU time, one thread",
                         "; ".join(cells),
                         "ratio to simulate numba: " + ", ".join(ratios), check,
                         "simulate and FMU <= 0.35 numba; loop <= 3x bound at 1 deg"))
    if lib is not None:
        bench_threads(rows, short, lib, act, dts, loads, omegas)


def bench_threads(rows, short, lib, act, dts, loads, omegas):
    """The native step loop of one ISO cycle on one thread and on two (wall and CPU time, interleaved), at
    the mesh size where simulate takes two by default (hipwear.fmi.native_core.default_threads)."""
    from hipwear.fmi import native_core
    deg = 3.0 if short else 0.5
    prm = hw.Parameters(mesh_resolution=math.radians(deg), cycle_period=act.period)
    nodes = hw.CupMesh.for_parameters(prm).size
    best: dict[int, list[float]] = {}
    for _ in range(2 if short else 5):
        for k in (1, 2):
            run, close = _native_loop(lib, prm, dts, loads, omegas, threads=k)
            w0, c0 = time.perf_counter(), time.process_time()
            run()
            w, c = time.perf_counter() - w0, time.process_time() - c0
            close()
            b = best.setdefault(k, [math.inf, math.inf])
            b[0], b[1] = min(b[0], w), min(b[1], c)
    work = nodes * len(dts)
    rows.append((f"native step loop, one ISO cycle, {deg:g} deg mesh ({nodes} nodes): 1 and 2 threads",
                 "; ".join(f"{k} thread{'s' if k > 1 else ''}: wall {1e9 * v[0] / work:.1f}, "
                           f"CPU {1e9 * v[1] / work:.1f} ns/node-step" for k, v in best.items()),
                 f"wall 1 / 2 threads {best[1][0] / best[2][0]:.2f}, CPU 2 / 1 {best[2][1] / best[1][1]:.2f}",
                 f"default here: {native_core.default_threads(nodes)} thread(s)", "both cores where a run is big"))


def _native_loop(lib, prm, dts, loads, omegas, threads: int = 1):
    """(run, close): the native core's step loop for one cycle on an accumulator made before the clock
    starts (run), its node passes on `threads` threads, and its release (close)."""
    import ctypes
    from hipwear.fmi import native_core as nc
    reals, bools, texts, keep = nc._values(prm)
    err = ctypes.create_string_buffer(nc.MSG)
    h = lib.hw_lib_open(nc._ptr(reals), nc._ptr(bools, ctypes.c_int), texts, 1.0, b"liu_cross_shear", err)
    lib.hw_lib_threads(h, threads)
    trace, report = np.zeros((len(dts), nc.TRACE)), np.zeros(nc.REPORT)
    ld, om = np.ascontiguousarray(loads, dtype=float), np.ascontiguousarray(omegas, dtype=float)

    def run(keep=keep):
        lib.hw_lib_cycle(h, len(dts), nc._ptr(dts), nc._ptr(ld), nc._ptr(om), nc._ptr(trace), nc._ptr(report), err)
    return run, lambda: lib.hw_lib_close(h)


def bench_build(rows, short):
    """HipWear.fmu built twice from the same sources into a fresh cache: the second build (what a second
    `hipwear cosimulate` does) takes the binaries from the content-keyed cache, not the compiler."""
    from hipwear.fmu_src.build import build_fmu
    with tempfile.TemporaryDirectory() as tmp:
        old = os.environ.get("HIPWEAR_CACHE")
        os.environ["HIPWEAR_CACHE"] = str(Path(tmp) / "cache")
        try:
            times = []
            for k in range(2):
                t0 = time.perf_counter()
                build_fmu(Path(tmp) / f"{k}" / "HipWear.fmu", runtime="auto")
                times.append(time.perf_counter() - t0)
        finally:
            if old is None:
                os.environ.pop("HIPWEAR_CACHE", None)
            else:
                os.environ["HIPWEAR_CACHE"] = old
    rows.append(("HipWear.fmu built again with nothing changed (the second cosimulate)",
                 f"first {times[0]:.2f} s, second {times[1]:.2f} s", f"second/first {times[1] / times[0]:.2f}",
                 "binaries from the cache", "the build skipped"))


SWEEP = """[base]
activity = "iso14242-1"
[base.parameters]
mesh_resolution = {res}
[design]
method = "grid"
[vary.cup_inclination]
range = [0.5, 0.9, {n}]
[vary.load_scale]
values = [0.9, 1.1]
"""


def bench_sweep(rows, short):
    """A sweep in this process, on a LocalCluster of one worker and of two: wall time with the cluster's
    start-up, and the cases' time alone (the sweep's own clock, after the cluster is up)."""
    from hipwear.studies.sweep import run_sweep
    res, n = (math.radians(3), 3) if short else (math.radians(1), 10)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "sweep.toml"
        cfg.write_text(SWEEP.format(res=res, n=n))
        out = {}
        for name, kw in (("serial", {"scheduler": "serial"}), ("1 worker", {"workers": 1}),
                         ("2 workers", {"workers": 2})):
            t0 = time.perf_counter()
            r = run_sweep(cfg, Path(tmp) / name.replace(" ", "_"), quiet=True, **kw)
            out[name] = (time.perf_counter() - t0, r["cases_seconds"])
    cases = 2 * n
    rows.append((f"sweep of {cases} ISO cases, {math.degrees(res):g} deg mesh: serial, 1 worker, 2 workers (wall, "
                 "with the cluster's start-up; the cases alone by the sweep's own clock)",
                 ", ".join(f"{k} {v[0]:.1f} s (cases {v[1]:.1f} s)" for k, v in out.items()),
                 f"1 worker / 2 workers {out['1 worker'][0] / out['2 workers'][0]:.2f} with start-up, "
                 f"{out['1 worker'][1] / out['2 workers'][1]:.2f} the cases alone; "
                 f"serial / 2 workers {out['serial'][0] / out['2 workers'][0]:.2f}", "",
                 "2 workers >= 1.7x one"))


def bench_version(rows, short):
    """`hipwear --version` against `python -c pass`, whole processes (wall)."""
    repeat = 3 if short else 7
    hv = _process_seconds([sys.executable, "-m", "hipwear", "--version"], repeat)
    py = _process_seconds([sys.executable, "-c", "pass"], repeat)
    rows.append(("start-up: `python -m hipwear --version` vs `python -c pass` (wall)",
                 f"median {np.median(hv):.3f} s vs {np.median(py):.3f} s",
                 f"ratio {np.median(hv) / np.median(py):.1f}", "no numpy imported (tested)", "<= 3x"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n")[0])
    ap.add_argument("--short", action="store_true", help="small meshes, few repeats (for CI)")
    args = ap.parse_args(argv)
    rows: list[tuple] = []
    steps = [("cross-shear", bench_cross_shear), ("the cores, one cycle", bench_core), ("one cycle", bench_cycle),
             ("a trial", bench_trial), ("scaling", bench_scaling), ("FMU overhead", bench_fmu),
             ("FE calibration", bench_fe), ("long-term", bench_long_term), ("FMU rebuild", bench_build),
             ("sweep workers", bench_sweep), ("start-up", bench_startup), ("--version", bench_version)]
    import warnings
    with warnings.catch_warnings(record=True) as caught:   # a run's warnings: said once, at the end
        warnings.simplefilter("always", hw.HipwearWarning)
        for k, (name, fn) in enumerate(steps, 1):
            print(f"[{k}/{len(steps)}] {name} ...", file=sys.stderr, flush=True)
            fn(rows, args.short)
    said: dict[str, int] = {}
    for w in caught:
        if issubclass(w.category, hw.HipwearWarning):
            said[str(w.message)] = said.get(str(w.message), 0) + 1
    for text, n in said.items():
        print(f"note ({n} run{'s' if n > 1 else ''}): {text}", file=sys.stderr)
    try:
        import numba
        nb = f"numba {numba.__version__}"
    except ImportError:
        nb = "no numba"
    print(f"\nhipwear {hw.__version__} benchmarks{' (short)' if args.short else ''}, "
          f"{datetime.date.today().isoformat()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}, {nb}; "
          f"command: python -m benchmarks{' --short' if args.short else ''}\n")
    print("| benchmark | measured | ratio | check | target |")
    print("|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
