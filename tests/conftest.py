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
def python_fmu_path(tmp_path_factory):
    """HipWear.fmu with the Python runtime (hipwear build-fmu --runtime python)."""
    from hipwear.fmu_src.build import build_fmu
    return build_fmu(tmp_path_factory.mktemp("pyfmu") / "HipWear.fmu", runtime="python")


def pytest_collection_modifyitems(config, items):
    """Mark every test that builds or runs an FMU `fmu` (pytest -m "not fmu" skips them)."""
    for item in items:
        if {"fmu_path", "python_fmu_path", "driver_fmu", "fmu", "host"} & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.fmu)
