from pathlib import Path

import numpy as np
import pytest

import hipwear as hw

ROOT = Path(__file__).resolve().parent.parent
#: the OpenSim trial shipped with the project (CC BY 3.0, attribution in its README)
OPENSIM_DATA = ROOT / "models" / "opensim" / "gait2392-walk"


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
