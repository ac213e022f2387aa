"""hipwear.simulate through the C core HipWear.fmu carries (hipwear.fmi.native_core) against the Python
core (hipwear.model): one implementation against another, output by output, the maps, the traces, the
long-term history, the warnings and the references included; and which core runs when."""
from __future__ import annotations

import math
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import hipwear as hw
from hipwear.fmi import native_core

pytestmark = pytest.mark.skipif(native_core.library() is None, reason=native_core.why() or "no native core")

#: the stated tolerance between the two cores: both sum in the same order and round alike (the kernel's
#: term-by-term sums, hipwear.model.kernels.step_columns); what is left is the C core's own power-law
#: pow (POW_REL below, a few 1e-15) and libm's last bit
REL = 1e-12
#: the C core's pow (kernels.c, hw_pow_shape_path) against the C library's: relative error at most
#: POW_REL (1 + |e ln b|)
POW_REL = 1e-15

CASES = [
    ("iso14242-1", {}),
    ("prosim", {"side": "right", "cup_inclination": "35 deg"}),
    ("opensim-gait2392-walk", {"cross_shear_definition": "relative", "cross_shear_weighting": "pressure"}),
    ("invivo-walk-surrogate", {"contact_model": "elastic_foundation", "pressure_mean_definition": "nominal"}),
    ("iso14242-1", {"contact_model": "hertz", "head_radius": 0.016, "radial_clearance": 5e-4,
                    "cross_shear_weighting": "friction"}),
    ("iso14242-1", {"rim_pressure": "drop", "cup_inclination": "60 deg", "cup_coverage": "80 deg"}),
    ("opensim-rajagopal-run", {"mesh_resolution": "3 deg"}),
]


def _close(a, b, what: str) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape, what
    assert np.array_equal(np.isnan(a), np.isnan(b)), what
    m = ~np.isnan(a)
    scale = np.max(np.abs(b[m]), initial=0.0)
    assert np.max(np.abs(a[m] - b[m]), initial=0.0) <= REL * scale + 1e-300, what


def assert_same_result(nat: hw.Result, py: hw.Result) -> None:
    assert nat.laws == py.laws and nat.references == py.references and nat.warnings == py.warnings
    for law in py.laws:
        _close(nat.wear_depth(law), py.wear_depth(law), f"wear depth {law}")
        _close(nat.accumulated[law], py.accumulated[law], f"accumulated {law}")
        _close(nat.cycle.wear_depth[law], py.cycle.wear_depth[law], f"cycle depth {law}")
        assert nat.cycle.outside_validity_volume_fraction[law] == pytest.approx(
            py.cycle.outside_validity_volume_fraction[law], rel=REL, abs=1e-15)
    c, d = nat.cycle, py.cycle
    assert np.array_equal(c.touched, d.touched) and np.array_equal(c.trace_edge, d.trace_edge)
    for name in ("cross_shear", "pressure_mean", "sliding_distance", "pressure_velocity", "trace_time", "trace_load",
                 "trace_p_max", "trace_psi_max", "trace_contact_area", "trace_rim_load", "trace_contact_centre"):
        _close(getattr(c, name), getattr(d, name), name)
    assert c.edge_loading_fraction == pytest.approx(d.edge_loading_fraction, rel=REL, abs=1e-15)
    assert c.extrapolated_fraction == pytest.approx(d.extrapolated_fraction, rel=REL, abs=1e-15)
    assert nat.cross_shear_mean == pytest.approx(py.cross_shear_mean, rel=REL)
    assert len(nat.history) == len(py.history)
    for h, g in zip(nat.history, py.history):
        assert h["cycles"] == g["cycles"]
        for key in ("wear_volume_m3", "wear_depth_max_m"):
            for law in py.laws:
                assert h[key][law] == pytest.approx(g[key][law], rel=REL, abs=1e-300)
        assert h["penetration_total_m"] == pytest.approx(g["penetration_total_m"], rel=REL, abs=1e-300)
        assert h["penetration_creep_m"] == pytest.approx(g["penetration_creep_m"], rel=REL, abs=1e-300)


def _both(activity: str, params: hw.Parameters, **kw) -> tuple[hw.Result, hw.Result]:
    act = hw.load_activity(activity)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nat = hw.simulate(act, params, backend="native", **kw)
        py = hw.simulate(act, params, backend="numpy", **kw)
    assert (nat.backend, py.backend) == ("native", "numpy")
    return nat, py


def _pow(b, e, path):
    out = np.empty_like(b)
    ran = native_core.library().hw_lib_pow(len(b), native_core._ptr(b), e, native_core._ptr(out), path)
    return ran, out


def test_the_cores_pow_is_numpys_to_its_stated_accuracy_and_its_copies_agree_bit_for_bit():
    """The power-law pressure's b^e (b in (0, 1], the patch's shape) against the C library's pow (math.pow:
    glibc's is within 1 ulp; numpy's power may be its own SIMD one), over uniform and log-uniform bases
    down to 1e-300 and the exponents the contact models give (the fitted table's equilibrium exponents
    lie between; 1 and 1/2 exactly); the baseline and AVX2 copies give the same bits."""
    rng = np.random.default_rng(7)
    b = np.concatenate([rng.uniform(0.0, 1.0, 20_000), 10.0 ** rng.uniform(-17, 0, 20_000),
                        10.0 ** rng.uniform(-300, -17, 2_000), [1.0, 0.5, 2.0 ** -1000, 2.0 ** -1001, 5e-324, 0.0]])
    for e in (0.05, 0.3, 0.5, 0.7321, 1.0, 1.5, 2.37, 4.0, 9.0):
        ran, out = _pow(b, e, 0)
        assert ran in (1, 2)
        ref = np.array([math.pow(x, e) for x in b])
        if e in (0.5, 1.0):
            assert np.array_equal(out, np.sqrt(b) if e == 0.5 else b), e   # exact: sqrt, and b itself
            continue
        y = np.abs(e * np.log(np.where(b > 0, b, 1.0)))
        assert np.all(np.abs(out - ref) <= POW_REL * (1 + y) * ref), e
        assert out[b == 1.0].tolist() == [1.0] and out[b == 0.0].tolist() == [0.0]
        outside = (b < 2.0 ** -1000) | (y > 40.01)   # clear of the boundary |e ln b| = 40
        assert np.array_equal(out[outside], ref[outside]), e   # outside its range: the C library's pow
        base_ran, base = _pow(b, e, 1)
        assert base_ran == 1
        avx_ran, avx = _pow(b, e, 2)
        if avx_ran:
            assert np.array_equal(avx, base), e


@pytest.mark.parametrize("activity, prm", CASES, ids=[f"{a}-{k}" for k, (a, _) in enumerate(CASES)])
def test_simulate_native_equals_python(activity, prm):
    nat, py = _both(activity, hw.Parameters(**prm), cycles=2.5e6, cycles_simulated=2)
    assert_same_result(nat, py)


def test_long_term_native_equals_python_with_creep():
    """The worn-surface contact, the geometry fed back every interval, creep: history row for row."""
    act = hw.load_activity("iso14242-1")
    prm = hw.Parameters(mesh_resolution=math.radians(3), creep=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nat = hw.simulate_long_term(act, prm, cycles=2e6, update_every=0.5e6, backend="native")
        py = hw.simulate_long_term(act, prm, cycles=2e6, update_every=0.5e6, backend="numpy")
    assert len(py.history) == 4 and py.history[-1]["penetration_creep_m"] > 0
    assert_same_result(nat, py)


def test_a_subset_of_laws_and_another_geometry_law():
    nat, py = _both("iso14242-1", hw.Parameters(update_interval=1e6, contact_model="worn_elastic_foundation",
                                                mesh_resolution=math.radians(3)),
                    cycles=2e6, cycles_simulated=2, cycles_per_period=1e6,
                    laws=["archard_constant", "liu_cross_shear_pressure"], geometry_law="archard_constant")
    assert nat.laws == ["archard_constant", "liu_cross_shear_pressure"]
    assert_same_result(nat, py)


def test_auto_takes_the_native_core_and_falls_back_where_it_cannot():
    act = hw.load_activity("iso14242-1")
    assert hw.simulate(act).backend == "native"
    mesh = hw.CupMesh.for_parameters(hw.Parameters())
    assert hw.simulate(act, mesh=mesh).backend in ("numba", "numpy")
    with pytest.raises(hw.ParameterError, match="backend.*a mesh is given"):
        hw.simulate(act, mesh=mesh, backend="native")
    with pytest.raises(hw.ParameterError, match="backend = 'fast'.*'auto', 'native', 'numba', 'numpy'"):
        hw.simulate(act, backend="fast")


def test_a_python_only_law_runs_on_the_python_core():
    act = hw.load_activity("iso14242-1")
    extra = [n for n in hw.law_names() if n not in hw.BUILTIN_LAWS]
    assert extra, "a registered law beyond the built-ins is expected (hw.law_names)"
    assert hw.simulate(act, laws=extra[:1]).backend in ("numba", "numpy")
    with pytest.raises(hw.ParameterError, match="not the native core's"):
        hw.simulate(act, laws=extra[:1], backend="native")


def test_an_error_the_native_core_meets_is_the_python_cores_error():
    """Above Hertz's range the C core stops; the Python core reruns the case and raises its own
    ContactRangeError, the same exception and text as with the Python core alone."""
    act = hw.load_activity("iso14242-1")
    prm = hw.Parameters(contact_model="hertz")
    with pytest.raises(hw.ContactRangeError) as auto:
        hw.simulate(act, prm)
    with pytest.raises(hw.ContactRangeError) as py:
        hw.simulate(act, prm, backend="numpy")
    assert str(auto.value) == str(py.value)


THREAD_CASES = [
    ("iso14242-1", {"mesh_resolution": "2 deg"}),
    ("opensim-gait2392-walk", {"mesh_resolution": "2 deg", "cross_shear_definition": "relative",
                               "cross_shear_weighting": "pressure"}),
    ("invivo-walk-surrogate", {"mesh_resolution": "2 deg", "contact_model": "elastic_foundation"}),
    ("iso14242-1", {"mesh_resolution": "3 deg", "contact_model": "worn_elastic_foundation"}),
]


def _arrays(res: hw.Result) -> list:
    c = res.cycle
    out = [res.accumulated[law] for law in res.laws] + [c.wear_depth[law] for law in res.laws]
    out += [getattr(c, name) for name in ("cross_shear", "pressure_mean", "sliding_distance", "pressure_velocity",
                                          "touched", "trace_p_max", "trace_contact_area", "trace_rim_load",
                                          "trace_contact_centre", "trace_edge")]
    return out


@pytest.mark.parametrize("activity, prm", THREAD_CASES, ids=[f"{a}-{k}" for k, (a, _) in enumerate(THREAD_CASES)])
def test_the_native_core_gives_the_same_bits_on_any_number_of_threads(activity, prm):
    """Threads over the nodes (library.c's pool; simulate(threads=)) change no bit: each part computes its
    own nodes and every sum over nodes is taken after, in node order; 2 and 3 parts against 1, the
    relative cross-shear (every node's sliding) and a field contact model included."""
    act = hw.load_activity(activity)
    params = hw.Parameters(**prm)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        one = hw.simulate(act, params, backend="native", threads=1, cycles_simulated=2)
        for k in (2, 3):
            more = hw.simulate(act, params, backend="native", threads=k, cycles_simulated=2)
            for a, b in zip(_arrays(one), _arrays(more)):
                assert np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True), (activity, k)


def test_a_kept_accumulator_reset_runs_as_a_fresh_one(monkeypatch):
    """A second run of the same parameters reuses the first's accumulator (hw_lib_reset: the run state as
    at hw_lib_open, the set-up kept): every output the same bits as a freshly opened one, for runs that
    booked, warned, crept and slid out of contact; runs on more than one thread are not kept."""
    cases = [("iso14242-1", {"mesh_resolution": "3 deg"}),
             ("opensim-gait2392-walk", {"mesh_resolution": "3 deg", "creep": True,
                                        "cross_shear_definition": "relative"}),
             ("iso14242-1", {"mesh_resolution": "3 deg", "cup_inclination": "60 deg", "cup_coverage": "80 deg"})]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for activity, prm in cases:
            act, params = hw.load_activity(activity), hw.Parameters(**prm)
            monkeypatch.setattr(native_core, "KEEP", 0)
            fresh = hw.simulate(act, params, backend="native", threads=1, cycles_simulated=2)
            assert not native_core._KEPT
            monkeypatch.setattr(native_core, "KEEP", 2)
            hw.simulate(act, params, backend="native", threads=1)   # kept after it
            assert len(native_core._KEPT) == 1
            again = hw.simulate(act, params, backend="native", threads=1, cycles_simulated=2)
            assert again.warnings == fresh.warnings and again.history == fresh.history
            for a, b in zip(_arrays(fresh), _arrays(again)):
                assert np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True), activity
            n = len(native_core._KEPT)
            hw.simulate(act, params, backend="native", threads=2)
            assert len(native_core._KEPT) <= n   # a run of two threads is closed, not kept


def test_threads_is_checked_and_defaults_to_one_below_a_large_mesh():
    from hipwear.errors import ParameterError
    for bad in (0, 17, 1.5, True, "2"):
        with pytest.raises(ParameterError, match="threads"):
            hw.simulate(hw.load_activity("iso14242-1"), hw.Parameters(mesh_resolution="3 deg"), threads=bad)
    assert native_core.default_threads(native_core.NODES_PER_THREAD - 1) == 1
    assert native_core.default_threads(10 ** 9) == len(os.sched_getaffinity(0))


def test_hipwear_native_off_keeps_the_python_core():
    code = ("import hipwear as hw; from hipwear.fmi import native_core as n; "
            "r = hw.simulate(hw.load_activity('iso14242-1')); print(r.backend, '|', n.why())")
    env = {**os.environ, "HIPWEAR_NATIVE": "off"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    backend, why = out.stdout.strip().split(" | ")
    assert backend in ("numba", "numpy") and why == "HIPWEAR_NATIVE is off"


def test_the_native_fmu_and_the_library_share_one_core():
    """The library's core is compiled from the same C files as HipWear.fmu's binary (fmu_src/native):
    one list, CORE_SOURCES, feeds both builds."""
    from hipwear.fmu_src import native_build as nb
    assert set(nb.CORE_SOURCES) <= {p.name for p in nb.NATIVE.glob("*.c")}
    import tempfile
    from pathlib import Path
    with tempfile.TemporaryDirectory() as tmp:
        lib = {p.name for p in nb.write_library_sources(Path(tmp))}
        fmu = {p.name for p in nb.write_sources(Path(tmp) / "fmu", "{x}")}
    assert set(nb.CORE_SOURCES) <= lib and set(nb.CORE_SOURCES) <= fmu
    assert lib - fmu == set(nb.LIBRARY_SOURCES)
