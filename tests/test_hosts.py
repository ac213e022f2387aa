"""Independent masters run HipWear.fmu and agree with fmpy and the batch simulation: libcosim
(through libcosimpy), FMI4j (Java) and fmi-sim (Rust), the last two in a plain shell environment."""
import csv
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import hipwear as hw
from hipwear.fmi.cosim import run_fmu

LAWS = hw.BUILTIN_LAWS
JAVA_HOST = Path(__file__).parent / "java_host"


def test_libcosim_runs_the_fmu_like_fmpy(fmu_path, iso):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_step_size(step_size=10_000_000)  # 0.01 s in ns
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="hip"))
    ref = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    man = CosimManipulator.create_override()
    obs = CosimObserver.create_last_value()
    ex.add_manipulator(man)
    ex.add_observer(obs)
    ins = [ref[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")]
    t, loads, omegas = iso.samples()
    for _ in range(2):
        for k in range(len(t)):
            man.slave_real_values(idx, ins, [*map(float, loads[k]), *map(float, omegas[k])])
            assert ex.step()
    names = [f"wear_volume_{x}" for x in LAWS] + [f"wear_depth_max_{x}" for x in LAWS]
    got = dict(zip(names, obs.last_real_values(idx, [ref[n] for n in names])))
    assert obs.last_integer_values(idx, [ref["cycles_completed"]])[0] == 2
    fm = run_fmu(fmu_path, iso, cycles=2)
    batch = hw.simulate(iso, cycles_simulated=2)
    for law in LAWS:
        assert got[f"wear_volume_{law}"] == pytest.approx(fm[f"wear_volume_{law}"][-1], rel=1e-12)
        assert got[f"wear_volume_{law}"] == pytest.approx(batch.accumulated[law] @ batch.mesh.area, rel=1e-9)
        assert got[f"wear_depth_max_{law}"] == pytest.approx(batch.accumulated[law].max(), rel=1e-9)


def plain_environment() -> dict:
    """The environment of a plain shell: no LD_PRELOAD, no PYTHON* variables (the FMU finds the
    Python recorded at its build by itself)."""
    return {k: v for k, v in os.environ.items() if k != "LD_PRELOAD" and not k.startswith(("PYTHON", "VIRTUAL_ENV"))}


@pytest.mark.slow
@pytest.mark.java
def test_java_fmi4j_host_runs_the_fmu_like_fmpy(fmu_path, iso, tmp_path):
    missing = [tool for tool in ("mvn", "javac", "java") if shutil.which(tool) is None]
    if missing:
        pytest.skip(f"the Java host test needs {', '.join(missing)} on the PATH (not found)")
    cp_file = tmp_path / "cp.txt"
    subprocess.run(["mvn", "-q", "-B", "dependency:build-classpath", f"-Dmdep.outputFile={cp_file}"],
                   cwd=JAVA_HOST, check=True, timeout=600)
    cp = cp_file.read_text().strip()
    classes = tmp_path / "classes"
    subprocess.run(["javac", "-d", str(classes), "-cp", cp, str(JAVA_HOST / "src/main/java/HipWearHost.java")],
                   check=True, timeout=300)
    t, loads, omegas = iso.samples()
    inputs = tmp_path / "in.csv"
    with inputs.open("w") as fh:
        fh.write("dt,load_x,load_y,load_z,omega_x,omega_y,omega_z\n")
        for _ in range(2):
            for k in range(len(t)):
                fh.write(",".join(repr(float(x)) for x in (0.01, *loads[k], *omegas[k])) + "\n")
    outputs = tmp_path / "out.csv"
    for attempt in range(30):  # every run ends with a normal System.exit(0) after fmu.close()
        r = subprocess.run(["java", "-cp", f"{classes}:{cp}", "HipWearHost", str(fmu_path), str(inputs), str(outputs),
                            "cup_inclination=0.6108652381980153"],
                           env=plain_environment(), capture_output=True, text=True, timeout=180)
        assert r.returncode == 0, (attempt, r.stderr[-3000:])
    rows = list(csv.DictReader(outputs.open()))
    assert len(rows) == 200 and rows[-1]["cycles_completed"] == "2"
    fm = run_fmu(fmu_path, iso, cycles=2)
    for law in LAWS:
        for name in (f"wear_volume_{law}", f"wear_depth_max_{law}"):
            assert float(rows[-1][name]) == pytest.approx(fm[name][-1], rel=1e-12)
            assert float(rows[99][name]) == pytest.approx(fm[name][100], rel=1e-12)


@pytest.mark.cargo
def test_fmi_sim_rust_master_runs_the_fmu_like_fmpy(fmu_path, iso, tmp_path):
    """fmi-sim (a pure-Rust FMI simulator from crates.io, `cargo install fmi-sim`) in a plain
    environment: the twelve wear outputs equal fmpy's to 1e-9 over one ISO cycle, and ten runs in
    a row all exit normally."""
    exe = shutil.which("fmi-sim") or (str(Path.home() / ".cargo/bin/fmi-sim")
                                      if (Path.home() / ".cargo/bin/fmi-sim").exists() else None)
    if exe is None:
        pytest.skip("fmi-sim is not installed (cargo install fmi-sim; .ci/run installs it where cargo is)")
    t, loads, omegas = iso.samples()
    inputs = tmp_path / "in.csv"
    with inputs.open("w") as fh:
        fh.write("time,load_x,load_y,load_z,omega_x,omega_y,omega_z\n")
        for k in range(len(t) + 1):
            j = k % len(t)
            fh.write(",".join(repr(float(x)) for x in (k * 0.01, *loads[j], *omegas[j])) + "\n")
    fm = run_fmu(fmu_path, iso, cycles=1)
    for attempt in range(10):
        out = tmp_path / f"out{attempt}.csv"
        r = subprocess.run([exe, "-q", "--model", str(fmu_path), "-i", str(inputs), "-o", str(out), "co-simulation",
                            "--output-interval", "0.01", "-s", "0", "-f", "1.0"],
                           env=plain_environment(), capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, (attempt, r.stderr[-3000:])
        rows = list(csv.DictReader(out.open()))
        assert float(rows[-1]["time"]) == pytest.approx(1.0)
        for law in LAWS:
            for name in (f"wear_volume_{law}", f"wear_depth_max_{law}"):
                assert float(rows[-1][name]) == pytest.approx(fm[name][-1], rel=1e-9), (attempt, name)
