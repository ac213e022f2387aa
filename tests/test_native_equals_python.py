"""The native runtime computes what the Python core computes (#21): property tests over seeded random
parameter sets drawn from the declared ranges and random step sequences, HipWear.fmu's native binary
against hipwear.model.accumulator.WearAccumulator, every output after every step and the maps at
the end, to 1e-12 relative. A step one refuses the other refuses too.

Profiles (hypothesis): the suite runs `HIPWEAR_NATIVE_EXAMPLES` examples (default 200, meshes of 3 to
15 deg); `HIPWEAR_NATIVE_EXAMPLES=2000 HIPWEAR_NATIVE_FINE=1 pytest tests/test_native_equals_python.py`
is the long profile on meshes down to 1 deg."""
from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="the property tests need hypothesis (pip install hypothesis)")
from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

import hipwear as hw  # noqa: E402
from hipwear.fmi.variables import OUTPUT_NAMES  # noqa: E402
from hipwear.io.output import map_columns  # noqa: E402
from hipwear.io.tables import read_table  # noqa: E402
from hipwear.model.cross_shear import ROUNDING_FLOOR  # noqa: E402
from hipwear.model.parameters import RANGES  # noqa: E402

EXAMPLES = int(os.environ.get("HIPWEAR_NATIVE_EXAMPLES", "200"))
FINE = os.environ.get("HIPWEAR_NATIVE_FINE") == "1"
REL = 1e-12


#: CS is a ratio in [0, 1/2] known only to its rounding floor in absolute terms (hipwear.model.cross_shear):
#: for a node that slid nearly one way it is a difference of nearly equal eigenvalues, so its relative
#: error grows as 1 / CS while its absolute error stays at a few ulp. CS outputs are compared to 1e-12
#: relative or to that floor absolute, whichever is wider; every other output to 1e-12 relative.
CS_ABS = ROUNDING_FLOOR


def close(a: float, b: float, atol: float = 1e-300) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= REL * max(abs(a), abs(b)) + atol


def in_range(name: str):
    r = RANGES[name]
    lo = math.nextafter(r.low, math.inf) if r.low_open else r.low
    hi = math.nextafter(r.high, -math.inf) if r.high_open else r.high
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def parameter_sets(draw):
    contact = draw(st.sampled_from(["fitted", "fitted", "elastic_foundation", "hertz", "worn_elastic_foundation"]))
    values = {"contact_model": contact,
              "mesh_resolution": math.radians(draw(st.floats(1.0 if FINE else 3.0, 15.0))),
              "cup_inclination": draw(in_range("cup_inclination")),
              "cup_anteversion": draw(in_range("cup_anteversion")),
              "side": draw(st.sampled_from(["left", "right"])), "cup_coverage": draw(in_range("cup_coverage")),
              "cross_shear_definition": draw(st.sampled_from(["sliding", "relative"])),
              "cross_shear_weighting": draw(st.sampled_from(["simplified", "pressure", "friction"])),
              "pressure_mean_definition": draw(st.sampled_from(["node", "nominal"])),
              "rim_pressure": draw(st.sampled_from(["rescale", "drop"])),
              "friction_coefficient": draw(in_range("friction_coefficient")),
              "cross_shear_min": draw(in_range("cross_shear_min")),
              "head_roughness_ra": draw(in_range("head_roughness_ra")),
              "cycle_period": draw(st.floats(0.2, 2.0)), "creep": draw(st.booleans()),
              "cycle_mode": draw(st.sampled_from(["period", "period", "master", "load"])),
              "creep_coefficient": draw(in_range("creep_coefficient")),
              "creep_exponent": draw(in_range("creep_exponent"))}
    if contact != "fitted":   # the shipped calibration is of the default implant; the others take any
        values.update(head_radius=draw(st.floats(0.011, 0.018)), radial_clearance=draw(st.floats(2e-5, 3e-4)),
                      cup_thickness=draw(st.floats(3e-3, 1.2e-2)), cup_youngs_modulus=draw(st.floats(3e8, 2e9)),
                      cup_poisson_ratio=draw(st.floats(0.2, 0.46)))
    if contact == "worn_elastic_foundation" and draw(st.booleans()):
        values["update_interval"] = draw(st.floats(1.0, 5.0))
    return hw.Parameters(**values)


@st.composite
def step_sequences(draw, period: float):
    n = draw(st.integers(3, 30))
    steps = []
    for _ in range(n):
        dt = draw(st.floats(0.005, 0.6)) * period
        mag = draw(st.sampled_from([0.0, draw(st.floats(1.0, 4000.0))]))
        polar = math.radians(draw(st.floats(0.0, 100.0)))
        az = draw(st.floats(0.0, 2 * math.pi))
        omega = [draw(st.floats(-3.0, 3.0)) for _ in range(3)]
        steps.append((dt, mag, polar, az, omega, draw(st.booleans())))
    return steps


def load_vector(prm: hw.Parameters, mag: float, polar: float, az: float) -> list[float]:
    """A load of `mag` N at `polar` from the cup pole (beyond the rim past cup_coverage), azimuth az."""
    frame = hw.CupMesh.build(prm.cup_radius, math.radians(15), prm.cup_anteversion, prm.cup_inclination,
                             prm.side, prm.cup_coverage).frame
    local = np.array([math.sin(polar) * math.cos(az), math.sin(polar) * math.sin(az), math.cos(polar)])
    return list(mag * (frame @ local))


@pytest.fixture(scope="module")
def native(fmu_path, tmp_path_factory):
    import zipfile

    from fmpy import extract
    with zipfile.ZipFile(fmu_path) as z:
        if b'needsExecutionTool="false"' not in z.read("modelDescription.xml"):
            pytest.skip("the default FMU here is the Python runtime (no C compiler)")
    return str(fmu_path), extract(str(fmu_path), unzipdir=str(tmp_path_factory.mktemp("native_unzip")))


def compare_step(d, acc, where: str) -> None:
    for law in acc.law_names:
        assert close(d.get(f"wear_volume_{law}"), acc.wear_volume(law)), (where, law)
        assert close(d.get(f"wear_depth_max_{law}"), acc.wear_depth_max(law)), (where, law)
    cur = acc.current
    assert close(d.get("contact_pressure_max"), cur.p_max), where
    assert close(d.get("contact_semi_angle"), cur.psi_max), where
    assert close(d.get("contact_area"), cur.contact_area), where
    assert bool(d.get("edge_loading")) == bool(cur.edge_loading), where
    assert d.get("cycles_completed") == acc.cycles_completed, where
    assert close(d.get("last_cycle_duration"), acc.last_cycle_duration), where
    assert close(d.get("time_in_cycle"), acc.time_in_cycle), where
    assert close(d.get("cross_shear_mean"), acc.cross_shear_mean(), CS_ABS), where
    total, creep = acc.penetration()
    assert close(d.get("penetration_total"), total) and close(d.get("penetration_creep"), creep), where


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_native_equals_python_over_random_parameters_and_steps(native, data, tmp_path_factory):
    from fmu_driver import Driver
    fmu, unzipdir = native
    prm = data.draw(parameter_sets(), label="parameters")
    wear_law = data.draw(st.sampled_from(list(hw.BUILTIN_LAWS)), label="wear_law")
    cpp = data.draw(st.sampled_from([1.0, 3.0, 1e6]), label="cycles_per_period")
    steps = data.draw(step_sequences(prm.cycle_period), label="steps")
    maps = tmp_path_factory.mktemp("maps") / "maps.csv"
    start = {**prm.to_dict(), "wear_law": wear_law, "cycles_per_period": cpp, "result_file": str(maps)}
    d = Driver(fmu, instance="prop", start_values=start, unzipdir=unzipdir)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                acc = hw.WearAccumulator(prm, cycles_per_period=cpp, geometry_law=wear_law, backend="numpy")
            except hw.HipwearError:
                assert d.init_status == 3, "Python refused the parameters, the native runtime took them"
                return
            assert d.init_status == 0, d.messages
            index = 0   # the master's cycle_index (cycle_mode 'master'; the other modes ignore the marks)
            for k, (dt, mag, polar, az, omega, mark) in enumerate(steps):
                load = load_vector(prm, mag, polar, az)
                d.inputs(load, omega)
                d.set("cycle_index", index + (1 if mark and prm.cycle_mode == "master" else 0))
                try:
                    acc.step(dt, load, omega, new_cycle=mark)
                    refused = False
                except hw.HipwearError:
                    refused = True
                status = d.step(dt)
                assert (status == 3) == refused, (k, status, refused, d.messages[-1:])
                if refused:
                    continue    # neither advanced; step on from the same point with the next inputs
                index += 1 if mark and prm.cycle_mode == "master" else 0
                compare_step(d, acc, f"step {k}")
    finally:
        d.close()
    if acc.last_cycle is None:
        return
    tab = read_table(maps, allow_nan=True)
    cols = map_columns(acc.mesh, acc.last_cycle, 1.0, acc.law_names)
    for k, law in enumerate(acc.law_names):
        cols[f"wear_depth_m_{law}"] = acc.wear_depth[k]
    for name, ref in cols.items():
        got = tab.columns[name]
        atol = REL * prm.cup_radius if name.endswith("_m") and name[0] in "xyz" else 1e-300   # positions near 0
        atol = CS_ABS if name == "cross_shear" else atol
        ok = np.isclose(got, ref, rtol=REL, atol=atol) | (np.isnan(got) & np.isnan(ref))
        assert ok.all(), (name, int((~ok).sum()))


def test_the_outputs_compared_are_all_the_fmus():
    compared = {"contact_pressure_max", "contact_semi_angle", "contact_area", "edge_loading", "cycles_completed",
                "last_cycle_duration", "time_in_cycle",
                "cross_shear_mean", "penetration_total", "penetration_creep", "wear_depth_max", "wear_volume",
                "worn_through"}
    laws = {n for n in OUTPUT_NAMES if n.startswith(("wear_volume_", "wear_depth_max_"))}
    assert set(OUTPUT_NAMES) == compared | laws
