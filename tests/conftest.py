from pathlib import Path

import numpy as np
import pytest

import hipwear as hw

ROOT = Path(__file__).resolve().parent.parent
#: the OpenSim trial shipped with the project (CC BY 3.0, attribution in its README)
OPENSIM_DATA = ROOT / "models" / "opensim" / "gait2392-walk"


HOST_SOURCE = Path(__file__).parent / "c_host" / "fmi2_script_host.c"


@pytest.fixture(scope="session")
def c_host(tmp_path_factory):
    """tests/c_host/fmi2_script_host.c compiled once: the non-Python FMI 2.0 master of the C-host tests."""
    import shutil
    import subprocess
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("the C host tests need a C compiler (cc or gcc) on the PATH")
    exe = tmp_path_factory.mktemp("chost") / "fmi2_script_host"
    subprocess.run([cc, "-O1", "-o", str(exe), str(HOST_SOURCE), "-ldl"], check=True)
    return exe


def unpack_for_c_host(fmu, folder, activity, cycles: int):
    """Unzip an FMU into folder/u and write the input CSV the C hosts play (tests/c_host: time,
    load_x..omega_z, one row per step, a closing row) for `cycles` cycles of an activity; returns the
    value references by name (from the modelDescription), the model root element and the CSV path."""
    import xml.etree.ElementTree as ET
    import zipfile
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder / "u")
    root = ET.parse(folder / "u" / "modelDescription.xml").getroot()
    vr = {v.get("name"): v.get("valueReference") for v in root.find("ModelVariables")}
    rows = ["time,load_x,load_y,load_z,omega_x,omega_y,omega_z"]
    t, loads, omegas = activity.samples()
    for cyc in range(cycles):
        for k in range(len(t)):
            rows.append(",".join(repr(float(x)) for x in (cyc * activity.period + t[k], *loads[k], *omegas[k])))
    rows.append(",".join(repr(float(x)) for x in (cycles * activity.period, *loads[0], *omegas[0])))
    (folder / "in.csv").write_text("\n".join(rows) + "\n")
    return vr, root, folder / "in.csv"


@pytest.fixture(scope="session")
def iso():
    return hw.load_activity("iso14242-1")


@pytest.fixture(scope="session")
def prosim():
    return hw.load_activity("prosim")


def constant_activity(load, omega, steps=40, period=1.0, name="constant"):
    """A cycle with constant load [N] and angular velocity [rad/s]."""
    t = np.arange(steps) * period / steps
    return hw.Activity(name=name, time=t, load=np.tile(np.asarray(load, float), (steps, 1)),
                       omega=np.tile(np.asarray(omega, float), (steps, 1)), period=period,
                       source="synthetic test case")


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory):
    """HipWear.fmu as `hipwear build-fmu` builds it by default (the native runtime where a C
    compiler exists), built once per test session."""
    from hipwear.fmu_src.build import build_fmu
    return build_fmu(tmp_path_factory.mktemp("fmu") / "HipWear.fmu")


@pytest.fixture(scope="session")
def fmu3_path(tmp_path_factory):
    """HipWear.fmu for FMI 3.0 (hipwear build-fmu --fmi 3), built once per test session."""
    from hipwear.fmu_src.build import build_fmu
    from hipwear.fmu_src.native_build import find_cc, find_zig
    if find_cc() is None and find_zig() is None:
        pytest.skip("the FMI 3.0 FMU is native: it needs a C compiler")
    return build_fmu(tmp_path_factory.mktemp("fmi3") / "HipWear-fmi3.fmu", fmi=3)


@pytest.fixture(scope="session")
def python_fmu_path(tmp_path_factory):
    """HipWear.fmu with the Python runtime (hipwear build-fmu --runtime python)."""
    from hipwear.fmu_src.build import build_fmu
    return build_fmu(tmp_path_factory.mktemp("pyfmu") / "HipWear.fmu", runtime="python")


def pytest_collection_modifyitems(config, items):
    """Mark every test that builds or runs an FMU `fmu` (pytest -m "not fmu" skips them)."""
    for item in items:
        if {"fmu_path", "fmu3_path", "python_fmu_path", "driver_fmu", "fmu", "host"} & set(getattr(item, "fixturenames",
                                                                                                   ())):
            item.add_marker(pytest.mark.fmu)
