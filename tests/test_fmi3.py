"""HipWear for FMI 3.0 (#22): the same native core as HipWear.fmu, the same variables (from
hipwear.fmi.variables) and the wear map as array outputs. It validates, equals the FMI 2.0 FMU and
the Python core to 1e-12 on every shipped activity, its arrays equal the maps CSV node by node, its
states restore, a non-Python master (fmi-sim) runs it, and bad calls are fmi3Error with a line."""
from __future__ import annotations

import shutil
import subprocess
import warnings
import zipfile

import numpy as np
import pytest

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.io.tables import read_table
from hipwear.model.cross_shear import ROUNDING_FLOOR

ACTIVITIES = ["iso14242-1", "prosim", "opensim-gait2392-walk", "invivo-walk-surrogate"]


@pytest.fixture(scope="module")
def fmu3(fmu3_path):
    return fmu3_path


def raw_slave(fmu, name: str, log: list):
    """fmpy's FMU3Slave instantiated with its log into `log`, for raw calls; and the value references."""
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(str(fmu))
    s = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=name)
    s.instantiate(logMessage=lambda env, st, cat, msg: log.append(msg.decode()), loggingOn=True)
    return s, {v.name: v.valueReference for v in md.modelVariables}


class Slave:
    """fmpy's FMU3Slave with the FMU's log captured."""

    last_log: list = []

    def __init__(self, fmu, start=None, nodes=None):
        from fmpy import extract, read_model_description
        from fmpy.fmi3 import FMU3Slave
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log: list[tuple[int, str]] = []
        Slave.last_log = self.log
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=extract(str(fmu)),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="t")
        self.fmu.instantiate(logMessage=lambda env, st, cat, msg: self.log.append((st, msg.decode())), loggingOn=True)
        types = {v.name: v.type for v in self.md.modelVariables}
        for name, value in (start or {}).items():
            if types[name] == "Float64":
                self.fmu.setFloat64([self.vr[name]], [float(value)])
            elif types[name] == "Boolean":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            else:
                self.fmu.setString([self.vr[name]], [str(value)])
        if nodes is not None:
            self.fmu.setUInt64([self.vr["nodes"]], [nodes])
        self.fmu.enterInitializationMode(startTime=0.0)
        self.fmu.exitInitializationMode()
        self.t = 0.0

    def step(self, h, load, omega):
        names = ["load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z"]
        self.fmu.setFloat64([self.vr[n] for n in names], [float(x) for x in (*load, *omega)])
        self.fmu.doStep(self.t, h)
        self.t += h

    def array(self, name):
        n = self.fmu.getUInt64([self.vr["nodes"]])[0]
        return np.array(self.fmu.getFloat64([self.vr[name]], nValues=n))


def test_it_validates_and_is_self_contained(fmu3):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmu3)) == []
    with zipfile.ZipFile(fmu3) as z:
        md = z.read("modelDescription.xml")
        names = z.namelist()
    assert b'fmiVersion="3.0"' in md and b'needsExecutionTool="false"' in md
    assert "binaries/x86_64-linux/HipWear.so" in names and "sources/buildDescription.xml" in names


def test_the_same_variables_as_the_fmi2_fmu(fmu3, fmu_path):
    from fmpy import read_model_description
    a, b = read_model_description(str(fmu3)), read_model_description(str(fmu_path))
    two = {v.name: v for v in b.modelVariables}
    def unit(v):
        return v.unit or (v.declaredType.unit if getattr(v, "declaredType", None) is not None else None)
    for v in a.modelVariables:
        if v.name in two:
            w = two[v.name]
            assert (v.valueReference, v.causality, unit(v), v.description) == (w.valueReference, w.causality,
                                                                                unit(w), w.description), v.name
            assert str(v.min) == str(w.min) and str(v.max) == str(w.max), v.name
    assert set(two) <= {v.name for v in a.modelVariables}
    arrays = [v for v in a.modelVariables if v.dimensions]
    assert {v.name for v in arrays} >= {"wear_depth_map", "cross_shear_map", "pressure_mean_map", "node_x", "node_y",
                                        "node_z"}


@pytest.mark.parametrize("name", ACTIVITIES)
def test_equals_the_fmi2_fmu_and_the_python_core(fmu3, fmu_path, name):
    act = hw.load_activity(name)
    prm = hw.Parameters().replace(cycle_period=act.period)
    a = run_fmu(fmu3, act, prm, cycles=2)
    b = run_fmu(fmu_path, act, prm, cycles=2)
    for n in b.dtype.names:
        np.testing.assert_allclose(a[n], b[n], rtol=1e-12, atol=0, err_msg=n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hw.simulate(act, prm, cycles=2, cycles_simulated=2)
    for law in ref.laws:
        assert a[f"wear_volume_{law}"][-1] == pytest.approx(float(ref.accumulated[law] @ ref.mesh.area), rel=1e-12)


def test_the_array_outputs_equal_the_maps_csv_node_by_node(fmu3, iso, tmp_path):
    maps = tmp_path / "maps.csv"
    s = Slave(fmu3, start={"result_file": str(maps)})
    t, loads, omegas = iso.samples()
    for _ in range(2):
        for load, omega in zip(loads, omegas):
            s.step(0.01, load, omega)
    got = {n: s.array(n) for n in ("wear_depth_map", "cross_shear_map", "pressure_mean_map", "node_x", "node_y",
                                   "node_z", "node_xc", "node_yc", "node_area")}
    s.fmu.terminate()
    s.fmu.freeInstance()
    tab = read_table(maps, allow_nan=True).columns
    pairs = {"wear_depth_map": "wear_depth_m_liu_cross_shear", "cross_shear_map": "cross_shear",
             "pressure_mean_map": "pressure_mean_pa", "node_x": "x_m", "node_y": "y_m", "node_z": "z_m",
             "node_xc": "xc_m", "node_yc": "yc_m", "node_area": "area_m2"}
    for arr, col in pairs.items():
        a, b = got[arr], tab[col]
        assert a.shape == b.shape == (5156,)
        same = (a == b) | (np.isnan(a) & np.isnan(b))   # the same numbers, written with 17 digits
        assert same.all(), (arr, int((~same).sum()))
    assert np.nanmax(got["cross_shear_map"]) <= 0.5 + ROUNDING_FLOOR


def test_the_node_count_is_a_checked_structural_parameter(fmu3):
    import math

    from fmpy.fmi1 import FMICallException
    log: list = []
    with pytest.raises(FMICallException):
        try:
            Slave(fmu3, start={"mesh_resolution": math.radians(5)}, nodes=5156)
        finally:
            log = Slave.last_log
    assert any(st == 3 and "nodes = 5156 is invalid: valid is 827" in m for st, m in log), log
    s2 = Slave(fmu3, start={"mesh_resolution": math.radians(5)}, nodes=827)
    assert not any(st >= 3 for st, _ in s2.log)
    assert s2.array("node_area").shape == (827,)


def test_states_restore_and_bad_calls_are_fmi3error(fmu3, iso):
    from fmpy.fmi1 import FMICallException
    s = Slave(fmu3)
    t, loads, omegas = iso.samples()
    for k in range(60):
        s.step(0.01, loads[k], omegas[k])
    state = s.fmu.getFMUState()
    blob = s.fmu.serializeFMUState(state)
    for k in range(60, 100):
        s.step(0.01, loads[k], omegas[k])
    v1 = s.fmu.getFloat64([s.vr["wear_volume"]])[0]
    s.fmu.setFMUState(s.fmu.deserializeFMUState(blob))
    s.t = 0.6
    for k in range(60, 100):
        s.step(0.01, loads[k], omegas[k])
    assert s.fmu.getFloat64([s.vr["wear_volume"]])[0] == v1 > 0
    with pytest.raises(FMICallException):
        s.fmu.getFloat64([99999])
    with pytest.raises(FMICallException):
        s.fmu.doStep(s.t, 1e9)
    assert any(st == 3 and "fmi3" in m for st, m in s.log)
    assert not any("fmi2" in m for _, m in s.log)


def test_a_c_master_runs_it_like_fmpy_without_python(fmu3, iso, tmp_path):
    """A non-Python master (tests/c_host/fmi3_host.c, dlopen and the FMI 3.0 calls) under env -i:
    its scalars and arrays equal fmpy's. (fmi-sim 0.7 reads one value of every output, arrays
    included, so it cannot run an FMU with array outputs: its FMI 2.0 test stands.)"""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("needs a C compiler for the host")
    exe = tmp_path / "fmi3_host"
    src = __import__("pathlib").Path(__file__).parent / "c_host" / "fmi3_host.c"
    subprocess.run([cc, "-O1", "-o", str(exe), str(src), "-ldl"], check=True)
    from conftest import unpack_for_c_host
    vr, root, _ = unpack_for_c_host(fmu3, tmp_path, iso, 2)
    t, loads, omegas = iso.samples()
    ins = ",".join(vr[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z"))
    scalars = [n for n in vr if n.startswith("wear_volume")]
    arrays = ["wear_depth_map", "node_xc"]
    r = subprocess.run(["env", "-i", str(exe), str(tmp_path / "u" / "binaries" / "x86_64-linux" / "HipWear.so"),
                        root.get("instantiationToken"), str(tmp_path / "in.csv"), ins, vr["nodes"],
                        ",".join(vr[n] for n in scalars), ",".join(vr[n] for n in arrays)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.rstrip().endswith("END"), (r.stdout[-2000:], r.stderr[-500:])
    assert "STEP" not in r.stdout and "LOG 3" not in r.stdout, r.stdout[-2000:]
    out = dict(line.split("=", 1) for line in r.stdout.splitlines() if "=" in line)
    ref = run_fmu(fmu3, iso, cycles=2)
    for n in scalars:
        assert float(out[f"S{vr[n]}"]) == pytest.approx(ref[n][-1], rel=1e-12, abs=0), n
    s = Slave(fmu3)
    for _ in range(2):
        for load, omega in zip(loads, omegas):
            s.step(0.01, load, omega)
    for n in arrays:
        got = np.array([float(x) for x in out[f"A{vr[n]}"].split(",")])
        np.testing.assert_allclose(got, s.array(n), rtol=1e-12, atol=1e-300, err_msg=n)


def test_every_refusal_of_a_getter_or_setter_carries_a_line(fmu3):
    """Wrong nValues, NULL arrays and a structural parameter derived from a value out of its range: each
    fmi3Error comes with one log line naming the fmi3 function and what is valid (#33, item 4); nodes is
    never computed from an invalid mesh_resolution (#33, item 2: 1e-9 rad would be 4e17 nodes)."""
    from ctypes import POINTER, c_double, c_int32, c_uint32, c_uint64
    log: list = []
    fmu, vr = raw_slave(fmu3, "r", log)
    one = (c_uint32 * 1)(vr["cycles_completed"])
    ints = (c_int32 * 2)()
    calls = [
        ("fmi3GetInt32", lambda: fmu.fmi3GetInt32(fmu.component, one, 1, ints, 2), "nValues = 2 is invalid"),
        ("fmi3GetInt32", lambda: fmu.fmi3GetInt32(fmu.component, one, 1, POINTER(c_int32)(), 1), "value = NULL"),
        ("fmi3SetFloat64", lambda: fmu.fmi3SetFloat64(fmu.component, (c_uint32 * 1)(vr["load_x"]), 1,
                                                      (c_double * 2)(), 2), "nValues = 2 is invalid"),
        ("fmi3GetUInt64", lambda: fmu.fmi3GetUInt64(fmu.component, (c_uint32 * 1)(vr["nodes"]), 1,
                                                    (c_uint64 * 3)(), 3), "nValues = 3 is invalid"),
    ]
    from fmpy.fmi1 import FMICallException
    for fn, call, text in calls:
        del log[:]
        with pytest.raises(FMICallException):
            call()
        assert any(fn in m and text in m for m in log), (fn, log)
    fmu.setFloat64([vr["mesh_resolution"]], [1e-9])
    del log[:]
    with pytest.raises(FMICallException):
        fmu.getUInt64([vr["nodes"]])
    assert any("fmi3GetUInt64: nodes follows from mesh_resolution" in m and "mesh_resolution = 1e-09 rad is invalid"
               in m for m in log), log
    with pytest.raises(FMICallException):
        fmu.getFloat64([vr["wear_depth_map"]], nValues=1)
    fmu.freeInstance()


def test_fmi2_setreal_with_null_values_says_so(fmu_path):
    from ctypes import POINTER, c_double, c_uint32
    from fmu_driver import Driver
    from fmpy.fmi1 import FMICallException
    d = Driver(str(fmu_path))
    with pytest.raises(FMICallException):
        d.fmu.fmi2SetReal(d.fmu.component, (c_uint32 * 1)(d.vr["load_x"]), 1, POINTER(c_double)())
    assert any("fmi2SetReal: value = NULL with nvr = 1" in m for _, m in d.messages), d.messages[-3:]
    d.close()


def test_fmi3_modes_as_the_standard_has_them(fmu3, tmp_path):
    """eventModeUsed refused (no Event Mode declared), Configuration Mode tracked (entered from and left to
    Instantiated; only nodes may be set in it), fmi3EnterStepMode refused (Step Mode follows initialization
    without Event Mode), and the binary exports fmi3 functions only (#33, item 5)."""
    from ctypes import c_uint32, c_uint64
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave
    md = read_model_description(str(fmu3))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(fmu3))
    log: list = []

    def slave():
        s = FMU3Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="m")
        return s
    s = slave()
    with pytest.raises(Exception, match="Failed to instantiate"):   # fmpy's own exception class: Exception
        s.instantiate(eventModeUsed=True, logMessage=lambda e, st, c, m: log.append(m.decode()))
    assert any("eventModeUsed = true is invalid" in m for m in log), log
    s = slave()
    s.instantiate(logMessage=lambda e, st, c, m: log.append(m.decode()), loggingOn=True)
    del log[:]
    with pytest.raises(FMICallException):
        s.exitConfigurationMode()
    assert "fmi3ExitConfigurationMode is allowed only in Configuration Mode" in log[-1]
    s.enterConfigurationMode()
    with pytest.raises(FMICallException):
        s.enterConfigurationMode()
    with pytest.raises(FMICallException):
        s.setFloat64([vr["cup_inclination"]], [0.7])
    assert "fmi3SetFloat64 is not allowed in Configuration Mode" in log[-1]
    s.fmi3SetUInt64(s.component, (c_uint32 * 1)(vr["nodes"]), 1, (c_uint64 * 1)(5156), 1)
    with pytest.raises(FMICallException):
        s.enterInitializationMode(startTime=0.0)
    assert "call fmi3ExitConfigurationMode first" in log[-1]
    s.exitConfigurationMode()
    s.enterInitializationMode(startTime=0.0)
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.enterStepMode()
    assert "fmi3EnterStepMode is allowed only in Event Mode" in log[-1]
    s.doStep(0.0, 0.01)
    s.terminate()
    s.freeInstance()
    if shutil.which("nm"):
        so = next(__import__("pathlib").Path(unzip).glob("binaries/x86_64-linux/*.so"))
        names = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True).stdout.split()
        exported = [n for n in names if n.startswith("fmi")]
        assert exported and all(n.startswith("fmi3") for n in exported), [n for n in exported if "fmi2" in n][:3]


def test_fmi3_refusals_speak_fmi3(fmu3):
    """A wrong getter is told FMI 3.0's function (fmi3GetFloat64, not fmi3GetReal), and FMI 3.0's own
    variables (time, nodes, the maps) are named, not called 'not a variable' (#33, item 4; #32, item 6)."""
    from fmpy.fmi1 import FMICallException
    log: list = []
    s, vr = raw_slave(fmu3, "w", log)
    with pytest.raises(FMICallException):
        s.getInt32([vr["load_x"]])
    assert "is of type Float64, not Int32: use fmi3GetFloat64" in log[-1], log[-1]
    with pytest.raises(FMICallException):
        s.getInt32([vr["nodes"]])
    assert "nodes, of type UInt64: use fmi3GetUInt64" in log[-1], log[-1]
    with pytest.raises(FMICallException):
        s.getBoolean([vr["wear_depth_map"]])
    assert "a map output, an array of type Float64" in log[-1], log[-1]
    s.freeInstance()
