"""Issue 6: gait-driver FMU and SSP coupling, VTK/CSV/PNG results, and the examples."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.fmu_src.build import build_fmu, module_names
from hipwear.io.output import map_columns, read_maps, surface_triangles, write_vtk
from hipwear.fmi.ssp import SSPError, bindings, fmpy_parameter_set, write_ssp

from fmu_driver import Driver

ROOT = Path(__file__).resolve().parent.parent
LAWS = hw.BUILTIN_LAWS


@pytest.fixture(scope="module")
def driver_fmu(tmp_path_factory):
    return build_fmu(tmp_path_factory.mktemp("gait") / "GaitDriver.fmu", kind="GaitDriver")


@pytest.fixture(scope="module")
def ssp(tmp_path_factory, fmu_path, driver_fmu):
    return write_ssp(tmp_path_factory.mktemp("ssp") / "gait_hipwear.ssp", fmu_path, driver_fmu,
                     activity="iso14242-1", stop_time=2.0)


def test_gait_driver_fmu_validates_and_plays_the_activity(driver_fmu, iso, prosim):
    assert validate_fmu(str(driver_fmu)) == []
    assert module_names("GaitDriver")[0] != module_names("HipWear")[0]
    d = Driver(driver_fmu, instance="g", start_values={"activity": "prosim", "load_scale": 1.2})
    t = 0.0
    for _ in range(150):
        assert d.step(0.01) == 0
        t += 0.01
        load, omega = prosim.at(t)
        got = [d.get(n) for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")]
        np.testing.assert_allclose(got, [*(1.2 * load), *omega], rtol=1e-12, atol=1e-9)
    d.close()
    bad = Driver(driver_fmu, instance="gb", start_values={"activity": "nope"})
    assert bad.init_status == 3 and bad.step(0.01) == 3
    assert any("activity = 'nope' is invalid" in m for _, m in bad.messages), bad.messages
    bad.close()


def test_both_fmus_in_one_process_keep_their_own_code(fmu_path, driver_fmu, iso):
    a = Driver(driver_fmu, instance="g1")
    h = Driver(fmu_path, instance="h1")
    assert "wear_volume" in h.vr and "wear_volume" not in a.vr
    assert h.step(0.01) == 0 and a.step(0.01) == 0
    a.close()
    h.close()


def test_ssp_with_libcosim_equals_feeding_the_activity_directly(ssp, fmu_path, iso):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=10_000_000)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=2_000_000_000)
    idx = ex.slave_index_from_instance_name("hip")
    ref = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    direct = run_fmu(fmu_path, iso, cycles=2)
    for law in LAWS:
        got = obs.last_real_values(idx, [ref[f"wear_volume_{law}"]])[0]
        assert got == pytest.approx(direct[f"wear_volume_{law}"][-1], rel=1e-9)


def test_ssp_with_fmpy_equals_what_its_master_feeds(ssp, iso):
    from fmpy.ssp.simulation import simulate_ssp
    r = simulate_ssp(str(ssp), stop_time=2.0, step_size=0.01)
    # fmpy.ssp starts every connection at 0 and hands values over one step late: HipWear's first step
    # sees no load, every later step the activity at its start. The same sequence through the core:
    acc = hw.WearAccumulator()
    t, loads, omegas = iso.samples()
    acc.step(0.01, [0, 0, 0], [0, 0, 0])
    for k in range(1, 200):
        acc.step(0.01, loads[k % 100], omegas[k % 100])
    direct = hw.simulate(iso, cycles_simulated=2)
    for law in LAWS:
        got = r[f"hip.wear_volume_{law}"][-1]
        assert got == pytest.approx(acc.wear_volume(law), rel=1e-9)
        # and within the first step's share of the direct feed
        assert got == pytest.approx(direct.accumulated[law] @ direct.mesh.area, rel=5e-3)
    assert r["hip.cycles_completed"][-1] == 2
    # with a one-step pre-roll (HipWear books from cycle_start_time = 0 s on) fmpy.ssp delivers the
    # activity's samples to every booked step: the same wear as the direct feed
    r = simulate_ssp(str(ssp), start_time=-0.01, stop_time=2.0, step_size=0.01)
    for law in LAWS:
        assert r[f"hip.wear_volume_{law}"][-1] == pytest.approx(direct.accumulated[law] @ direct.mesh.area, rel=1e-9)


def _libcosim_last(ssp, names, stop_ns):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=10_000_000)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    assert ex.simulate_until(target_time=stop_ns)
    idx = ex.slave_index_from_instance_name("hip")
    ref = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    return {n: obs.last_real_values(idx, [ref[n]])[0] for n in names}


def test_ssp_parameter_bindings_reach_the_fmu_in_libcosim_and_in_fmpy_when_passed(tmp_path, fmu_path, driver_fmu, iso):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd
    ssp = write_ssp(tmp_path / "bound.ssp", fmu_path, driver_fmu, hipwear_parameters={"cycles_per_period": 1e6},
                    stop_time=1.0)
    read_ssd(str(ssp), validate=True)               # still valid SSP 1.0 with OpenModelica's annotation
    assert bindings(ssp)["hip"] == {"cycles_per_period": ("Real", repr(1e6))}
    names = [f"wear_volume_{law}" for law in LAWS]
    direct = hw.simulate(iso, cycles=1e6)            # one cycle booked as 1e6 real ones
    want = {f"wear_volume_{law}": direct.wear_volume(law) for law in LAWS}
    got = _libcosim_last(ssp, names, 1_000_000_000)
    for n in names:
        assert got[n] == pytest.approx(want[n], rel=1e-9)
    # fmpy.ssp drops the binding (the pitfall the README names): 1e6 times too little wear
    dropped = simulate_ssp(str(ssp), start_time=-0.01, stop_time=1.0, step_size=0.01)
    passed = simulate_ssp(str(ssp), start_time=-0.01, stop_time=1.0, step_size=0.01,
                          parameter_set=fmpy_parameter_set(ssp))
    for n in names:
        assert dropped[f"hip.{n}"][-1] == pytest.approx(want[n] / 1e6, rel=1e-9)
        assert passed[f"hip.{n}"][-1] == pytest.approx(want[n], rel=1e-9)


def test_fmpy_parameter_set_refuses_a_string_binding_fmpy_cannot_set(tmp_path, fmu_path, driver_fmu):
    ssp = write_ssp(tmp_path / "prosim.ssp", fmu_path, driver_fmu, activity="prosim", stop_time=1.0)
    with pytest.raises(SSPError, match=r"gait.activity = 'prosim' \(String\) cannot be applied by fmpy.ssp"):
        fmpy_parameter_set(ssp)
    assert fmpy_parameter_set(write_ssp(tmp_path / "iso.ssp", fmu_path, driver_fmu)).parameters == []
    (tmp_path / "not.ssp").write_bytes(b"plain text")
    with pytest.raises(SSPError, match="not an SSP archive"):
        bindings(tmp_path / "not.ssp")


def test_ssp_carries_omsimulators_master_annotation(ssp):
    import xml.etree.ElementTree as ET
    import zipfile
    root = ET.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    oms = "{https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd}"
    master = root.find(f".//{oms}FixedStepMaster")
    assert master is not None and float(master.get("stepSize")) == 0.01
    assert root.find(f"./{{http://ssp-standard.org/SSP1/SystemStructureDescription}}DefaultExperiment//"
                     f"{oms}SimulationInformation") is not None


def test_vtk_has_the_maps_as_point_data(tmp_path, iso):
    import meshio
    res = hw.simulate(iso, cycles=1e6)
    cols = map_columns(res.mesh, res.cycle, res.cycles, res.laws)
    p = write_vtk(cols, tmp_path / "cup.vtk")
    m = meshio.read(p)
    assert m.points.shape == (res.mesh.size, 3)
    np.testing.assert_allclose(m.points, res.mesh.positions)
    for law in LAWS:
        np.testing.assert_allclose(m.point_data[f"wear_depth_m_{law}"], res.wear_depth(law))
    for k in ("cross_shear", "pressure_mean_pa", "sliding_distance_m"):
        assert k in m.point_data
    # the triangulation covers the cap: triangle areas approach the cap area
    tri = surface_triangles(cols["xc_m"], cols["yc_m"])
    a, b, c = (res.mesh.positions[tri[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum()
    assert area / (2 * np.pi * res.mesh.radius ** 2) == pytest.approx(1.0, abs=0.03)


def test_export_from_the_fmu_result_file(fmu_path, iso, tmp_path):
    from hipwear.cli import main
    maps = tmp_path / "fmu_maps.csv"
    run_fmu(fmu_path, iso, cycles=1, cycles_per_period=1e6, result_file=str(maps))
    assert main(["export", "--maps", str(maps), "--vtk", str(tmp_path / "c.vtk"), "--figures", str(tmp_path / "f"),
                 "--cycles", "1e6"]) == 0
    for name in ("wear_own.png", "wear_common.png", "cs_pressure.png", "bars.png"):
        assert (tmp_path / "f" / name).stat().st_size > 5000
    cols = read_maps(maps)
    ref = hw.simulate(iso, cycles=1e6)
    np.testing.assert_allclose(cols["wear_depth_m_archard_constant"], ref.wear_depth("archard_constant"), rtol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("script", ["opensim_walk_fmu.py", "ssp_gait_driver.py", "paraview_export.py",
                                    "fmi3_wear_map.py", "own_data_daily_life.py"])
def test_examples_run(script, tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / script), str(tmp_path)], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert r.stdout.strip()


def test_gait_driver_state_restores(driver_fmu):
    d = Driver(driver_fmu, instance="gs")
    for _ in range(37):
        assert d.step(0.01) == 0
    st = d.fmu.getFMUstate()
    blob = d.fmu.serializeFMUstate(st)
    t_saved = d.t
    names = ("load_z", "omega_y")

    def run():
        out = []
        for _ in range(20):
            d.step(0.01)
            out.append(tuple(d.get(n) for n in names))
        return out
    first = run()
    d.fmu.setFMUstate(st)
    d.t = t_saved
    assert run() == first
    d.fmu.setFMUstate(d.fmu.deSerializeFMUstate(blob))
    d.t = t_saved
    assert run() == first
    d.close()


def test_an_activity_as_fmpys_input_file_runs_in_fmpy_simulate(fmu_path, tmp_path, capsys):
    """hipwear fmu-input writes what `fmpy simulate --input-file` reads; the wear equals run_fmu's."""
    import csv
    from hipwear.cli import main
    from hipwear.fmi.cosim import run_fmu
    walk = hw.load_activity("opensim-gait2392-walk")
    assert main(["fmu-input", "--activity", "opensim-gait2392-walk", "--output", str(tmp_path / "in.csv")]) == 0
    assert "fmpy simulate" in capsys.readouterr().out
    dt = walk.period / walk.size
    r = subprocess.run([sys.executable, "-m", "fmpy.cli", "simulate", str(fmu_path), "--input-file",
                        str(tmp_path / "in.csv"), "--stop-time", repr(walk.period), "--output-interval", repr(dt),
                        "--start-values", "side", "right", "cycle_period", repr(walk.period), "--output-file",
                        str(tmp_path / "out.csv")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    with open(tmp_path / "out.csv") as fh:
        last = list(csv.DictReader(fh))[-1]
    ref = run_fmu(fmu_path, walk, hw.Parameters(side="right"), cycles=1)
    assert float(last["wear_volume"]) == pytest.approx(ref["wear_volume"][-1], rel=1e-9)
