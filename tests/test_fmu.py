import math
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.fmu_src.build import module_names
from hipwear.model.parameters import RANGES, names as parameter_names
from hipwear.io.tables import read_table

from fmu_driver import Driver

LAWS = hw.BUILTIN_LAWS


# ------------------------------------------------------------------ build and model description
def test_fmu_validates_with_fmpy_and_the_fmi2_schema(fmu_path):
    assert validate_fmu(str(fmu_path)) == []
    from pathlib import Path
    import fmpy
    from lxml import etree
    xsd = Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"
    schema = etree.XMLSchema(etree.parse(str(xsd)))
    with zipfile.ZipFile(fmu_path) as z:
        doc = etree.fromstring(z.read("modelDescription.xml"))
    assert schema.validate(doc), schema.error_log


def test_model_description_contract(fmu_path):
    md = read_model_description(str(fmu_path))
    assert md.coSimulation.modelIdentifier == "HipWear"
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    v = {x.name: x for x in md.modelVariables}
    for name in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z"):
        assert v[name].causality == "input" and v[name].type == "Real" and float(v[name].start) == 0.0
    assert v["load_z"].unit == "N" and v["omega_y"].unit == "rad/s"
    defaults = hw.Parameters()
    for name in parameter_names():
        assert v[name].causality == "parameter" and v[name].variability == "fixed"
        start = v[name].start
        want = getattr(defaults, name)
        if isinstance(want, bool):
            assert str(start).lower() == str(want).lower() and v[name].type == "Boolean"
        elif isinstance(want, float):
            assert float(start) == pytest.approx(want)
        else:
            assert start == want
    for name in ("wear_law", "cycles_per_period", "result_file", "cycle_start_time"):
        assert v[name].causality == "parameter"
    assert v["wear_law"].start == "liu_cross_shear" and float(v["cycles_per_period"].start) == 1.0
    from hipwear.fmi.variables import outputs as fmu_outputs
    outs = [o.name for o in fmu_outputs()]           # the one table the slave registers from
    assert {"wear_depth_max", "wear_volume", *(f"wear_volume_{x}" for x in LAWS), "worn_through"} <= set(outs)
    for o in fmu_outputs():
        assert v[o.name].causality == "output" and v[o.name].type == o.type, o.name
        assert (v[o.name].unit or "") == o.unit and v[o.name].description == o.description, o.name
    assert v["cycles_completed"].type == "Integer" and v["edge_loading"].type == "Boolean"
    assert v["wear_depth_max"].unit == "m" and v["wear_depth_max"].displayUnit == "mm"
    assert v["wear_volume"].unit == "m3" and v["wear_volume"].displayUnit == "mm3"
    assert v["contact_pressure_max"].unit == "Pa" and v["contact_pressure_max"].displayUnit == "MPa"
    assert v["cup_inclination"].displayUnit == "deg"
    for x in md.modelVariables:
        assert x.description, x.name
        if x.type == "Real":
            assert x.unit, x.name
    assert float(v["head_radius"].min) == RANGES["head_radius"].low
    units = {u.name: u for u in md.unitDefinitions}
    assert units["Pa"].baseUnit.kg == 1 and units["Pa"].baseUnit.m == -1 and units["Pa"].baseUnit.s == -2
    assert {d.name for d in units["m3"].displayUnits} == {"mm3"}
    out_idx = {u.variable.name for u in md.outputs}
    init_idx = {u.variable.name for u in md.initialUnknowns}
    assert set(outs) == out_idx and out_idx <= init_idx


def test_slave_and_core_module_names_are_versioned_and_private(python_fmu_path):
    slave, core = module_names()
    with zipfile.ZipFile(python_fmu_path) as z:
        assert z.read("resources/slavemodule.txt").decode().strip() == slave
        names = z.namelist()
        src = z.read(f"resources/{slave}.py").decode()
    assert slave.startswith("hipwear_fmu_HipWear_v") and core.startswith("hipwear_fmu_core_v")
    assert f'CORE = "{core}"' in src
    assert f"resources/{core}/model/accumulator.py" in names
    assert f"resources/{core}/models/contact/default-implant.csv" in names
    assert not any(n.startswith("resources/hipwear/") for n in names)


# ------------------------------------------------------------------ semantics
def test_fmpy_simulate_equals_batch_at_every_cycle_end_and_never_decreases(fmu_path, iso):
    n = 3
    res = run_fmu(fmu_path, iso, cycles=n)
    t = res["time"]
    for k in range(1, n + 1):
        i = int(np.argmin(np.abs(t - k)))
        assert abs(t[i] - k) < 1e-9
        ref = hw.simulate(iso, cycles_simulated=k)
        assert res["cycles_completed"][i] == k
        for law in LAWS:
            d = ref.accumulated[law]
            assert res[f"wear_depth_max_{law}"][i] == pytest.approx(d.max(), rel=1e-9)
            assert res[f"wear_volume_{law}"][i] == pytest.approx(d @ ref.mesh.area, rel=1e-9)
        assert res["wear_volume"][i] == res["wear_volume_liu_cross_shear"][i]
        assert res["cross_shear_mean"][i] == pytest.approx(ref.cross_shear_mean, rel=1e-9)
    for name in ["wear_volume", "wear_depth_max", *(f"wear_volume_{x}" for x in LAWS)]:
        assert np.all(np.diff(res[name]) >= 0), name
    # between cycle ends the booked wear holds its last cycle-end value
    i = int(np.argmin(np.abs(t - 1.5)))
    j = int(np.argmin(np.abs(t - 1.0)))
    assert res["wear_volume"][i] == res["wear_volume"][j]
    assert res["contact_pressure_max"].max() == pytest.approx(ref.summary()["contact_pressure_max_pa"], rel=1e-12)


def test_cycles_per_period_scales_outputs(fmu_path, iso):
    res = run_fmu(fmu_path, iso, cycles=1, cycles_per_period=1e6, wear_law="archard_constant")
    ref = hw.simulate(iso, cycles=1e6)
    assert res["wear_volume"][-1] == pytest.approx(ref.wear_volume("archard_constant"), rel=1e-9)
    assert res["wear_depth_max"][-1] == pytest.approx(ref.wear_depth_max("archard_constant"), rel=1e-9)


def test_parameters_reach_the_core(fmu_path, iso):
    prm = hw.Parameters(cup_inclination=math.radians(45), contact_model="elastic_foundation", side="right",
                        cross_shear_weighting="pressure")
    res = run_fmu(fmu_path, iso, prm, cycles=1)
    ref = hw.simulate(iso, prm)
    for law in LAWS:
        assert res[f"wear_volume_{law}"][-1] == pytest.approx(ref.wear_volume(law), rel=1e-9)


def test_variable_step_sizes_match_the_core_and_converge(fmu_path, iso):
    rng = np.random.default_rng(7)
    finest = hw.simulate(iso, steps_per_cycle=2000)
    errors = []
    for mean_h in (0.04, 0.01, 0.0025):
        h = rng.uniform(0.5, 1.5, size=int(3 / mean_h))
        h *= 1.0 / h.sum()  # one cycle, variable steps
        d = Driver(fmu_path, instance=f"var{mean_h}")
        acc = hw.WearAccumulator()
        t = 0.0
        for hk in h:
            load, omega = iso.at(t)
            d.inputs(load, omega)
            assert d.step(float(hk)) == 0
            acc.step(float(hk), load, omega)
            t += hk
        assert d.get("cycles_completed") == 1
        for law in LAWS:
            assert d.get(f"wear_volume_{law}") == pytest.approx(acc.wear_volume(law), rel=1e-12)
        errors.append(abs(d.get("wear_volume_archard_constant") - finest.wear_volume("archard_constant"))
                      / finest.wear_volume("archard_constant"))
        d.close()
    assert errors[2] < errors[0] and errors[2] < 0.005


def test_state_get_set_and_serialize_are_bit_identical(fmu_path, iso):
    t, loads, omegas = iso.samples()
    d = Driver(fmu_path, instance="state")
    for k in range(150):
        d.inputs(loads[k % 100], omegas[k % 100])
        assert d.step(0.01) == 0
    state = d.fmu.getFMUstate()
    blob = d.fmu.serializeFMUstate(state)
    t_saved = d.t
    names = ["wear_volume_liu_cross_shear", "wear_depth_max_archard_cross_shear", "cross_shear_mean",
             "contact_area", "cycles_completed"]

    def run_on():
        out = []
        for k in range(150, 320):
            d.inputs(loads[k % 100], omegas[k % 100])
            assert d.step(0.01) == 0
            out.append(tuple(d.get(n) for n in names))
        return out

    first = run_on()
    d.fmu.setFMUstate(state)
    d.t = t_saved
    second = run_on()
    assert first == second
    d.fmu.setFMUstate(d.fmu.deSerializeFMUstate(blob))
    d.t = t_saved
    third = run_on()
    assert first == third
    d.fmu.freeFMUstate(state)
    d.close()


def test_instances_in_one_process_are_independent(fmu_path, iso):
    a = Driver(fmu_path, instance="a")
    b = Driver(fmu_path, instance="b", start_values={"cup_inclination": math.radians(50),
                                                     "wear_law": "archard_constant"})
    t, loads, omegas = iso.samples()
    for k in range(100):
        a.inputs(loads[k], omegas[k])
        b.inputs(loads[k] * 1.2, omegas[k])
        assert a.step(0.01) == 0 and b.step(0.01) == 0
    ra = hw.simulate(iso)
    rb = hw.simulate(iso.scaled_load(1.2), hw.Parameters(cup_inclination=math.radians(50)))
    assert a.get("wear_volume") == pytest.approx(ra.wear_volume("liu_cross_shear"), rel=1e-9)
    assert b.get("wear_volume") == pytest.approx(rb.wear_volume("archard_constant"), rel=1e-9)
    a.close()
    b.close()


def test_result_file_written_at_terminate(fmu_path, iso, tmp_path):
    out = tmp_path / "maps.csv"
    res = run_fmu(fmu_path, iso, cycles=2, result_file=str(out))
    tab = read_table(out, allow_nan=True)
    v = tab.columns["wear_depth_m_liu_cross_shear"] @ tab.columns["area_m2"]
    assert v == pytest.approx(res["wear_volume_liu_cross_shear"][-1], rel=1e-12)
    assert tab.meta["cycles_completed"] == "2"


# ------------------------------------------------------------------ bad input never crashes the host
def _messages(d):
    return "\n".join(m for s, m in d.messages if s >= 3)


@pytest.mark.parametrize("name,value,expect", [
    ("load_x", float("nan"), "load_x = nan N is invalid"),
    ("omega_z", float("inf"), "omega_z = inf rad/s is invalid"),
])
def test_nan_or_inf_input_is_refused_and_loses_nothing(fmu_path, iso, name, value, expect):
    d = Driver(fmu_path, instance="bad")
    t, loads, omegas = iso.samples()
    for k in range(120):
        d.inputs(loads[k % 100], omegas[k % 100])
        assert d.step(0.01) == 0
    before = d.get("wear_volume")
    assert before > 0
    d.set(name, value)
    assert d.step(0.01) == 3  # fmi2Error: the step is refused
    assert expect in _messages(d)
    assert d.get("wear_volume") == before
    d.inputs(loads[20], omegas[20])  # valid again: it goes on (FMI would let a master stop here)
    assert d.step(0.01) == 0
    d.close()


def test_non_positive_step_is_refused(fmu_path):
    d = Driver(fmu_path, instance="step")
    assert d.step(0.0) == 3 and d.step(-0.01) == 3
    assert "communicationStepSize = 0.0 s is invalid" in _messages(d)
    assert d.step(0.01) == 0
    d.close()


@pytest.mark.parametrize("name,value,expect", [
    ("head_radius", -1.0, "head_radius = -1.0 m is invalid: valid is [0.005, 0.05] m"),
    ("cross_shear_min", 0.7, "cross_shear_min = 0.7 is invalid"),
    ("wear_law", "archard", "wear_law = 'archard' is invalid"),
    ("contact_model", "magic", "contact_model = 'magic' is invalid"),
    ("side", "up", "side = 'up' is invalid"),
    ("cycles_per_period", 0.0, "cycles_per_period = 0.0 is invalid"),
])
def test_bad_parameters_are_reported_not_fatal(fmu_path, name, value, expect):
    d = Driver(fmu_path, instance="badparam", start_values={name: value})
    assert d.init_status == 3  # fmi2ExitInitializationMode returns fmi2Error
    assert expect in _messages(d)
    assert d.step(0.01) == 3
    assert d.get("wear_volume") == 0.0
    d.close()


def test_errors_reach_the_master_with_logging_off(fmu_path):
    d = Driver(fmu_path, instance="quiet", start_values={"head_radius": -1.0}, logging_on=False)
    assert d.init_status == 3
    assert "head_radius = -1.0 m is invalid" in _messages(d)
    d.close()


def test_fixed_parameters_cannot_change_after_initialization(fmu_path):
    from fmpy.fmi1 import FMICallException
    d = Driver(fmu_path, instance="fixed")
    with pytest.raises(FMICallException, match="status 3"):  # fmi2Error, as FMI 2.0 section 4.2.4 asks
        d.set("head_radius", 0.016)
    assert "fixed parameter" in _messages(d)
    assert d.get("head_radius") == 0.014
    d.close()


def test_fmpy_runs_report_the_fmus_errors(fmu_path, iso):
    from hipwear.fmi.cosim import FMURunError
    # the core resolves contact_model names when it builds the model, so the FMU is the first to refuse
    with pytest.raises(FMURunError, match=r"fmi2ExitInitializationMode failed with status 3 \(error\).*"
                                           r"contact_model = 'magic' is invalid"):
        run_fmu(fmu_path, iso, hw.Parameters(contact_model="magic"), cycles=1)


def test_contact_table_extrapolation_is_an_fmi_warning(fmu_path, iso):
    messages = []
    run_fmu(fmu_path, iso.scaled_load(2.5), cycles=1, outputs=["wear_volume"], messages=messages)
    warns = [m for st, m in messages if st == 1]
    assert len(warns) == 1 and "above the contact table's range" in warns[0]


def test_the_fmu_needs_only_numpy_and_scipy_in_the_host(fmu_path, iso, tmp_path):
    """The host's optional packages blocked (numba, matplotlib, scikit-fem, dask, meshio, SALib):
    the FMU runs on the numpy path and agrees with the batch simulation to rounding."""
    import json
    import subprocess
    import sys
    code = f"""
import sys, json
for name in ("numba", "matplotlib", "skfem", "dask", "distributed", "meshio", "SALib", "hipwear"):
    sys.modules[name] = None  # import of these fails in this interpreter
from fmpy import simulate_fmu
import numpy as np
t = np.arange(101) / 100.0
data = np.genfromtxt({str(tmp_path / 'in.csv')!r}, delimiter=",")
sig = np.zeros(101, dtype=[("time", float)] + [(n, float) for n in
      ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")])
sig["time"] = t
for k, n in enumerate(("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")):
    sig[n] = data[:, k]
r = simulate_fmu({str(fmu_path)!r}, stop_time=1.0, step_size=0.01, output_interval=0.01, input=sig,
                 output=["wear_volume_archard_constant", "cycles_completed"])
json.dump({{"v": float(r["wear_volume_archard_constant"][-1]), "c": int(r["cycles_completed"][-1])}},
          open({str(tmp_path / 'out.json')!r}, "w"))
"""
    t, loads, omegas = iso.samples()
    rows = np.vstack([np.hstack([loads, omegas]), np.hstack([loads[:1], omegas[:1]])])
    np.savetxt(tmp_path / "in.csv", rows, delimiter=",")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    out = json.loads((tmp_path / "out.json").read_text())
    ref = hw.simulate(iso)
    assert out["c"] == 1
    assert out["v"] == pytest.approx(ref.wear_volume("archard_constant"), rel=1e-12)
