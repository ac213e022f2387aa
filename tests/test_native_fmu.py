"""HipWear.fmu's native runtime as a colleague receives it (#21): a file that needs nothing on the
target. Its linux64 binary links no Python; a copy in a fresh folder runs under `env -i` in a C host;
its win64 DLL runs under Wine in the same host cross-compiled with mingw-w64 and gives linux64's
numbers to 1e-12; its C sources compile into a working binary with `fmpy compile`; and on every
shipped activity it equals the Python core (hipwear.simulate) on all twelve wear outputs, the
contact outputs and the maps, to 1e-12 relative."""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import warnings
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.io.output import map_columns
from hipwear.io.tables import read_table
from hipwear.model.cross_shear import ROUNDING_FLOOR

from conftest import HOST_SOURCE  # the mingw build of the same host
ACTIVITIES = ["iso14242-1", "prosim", "opensim-gait2392-walk", "invivo-walk-surrogate"]


def is_native(fmu: Path) -> bool:
    with zipfile.ZipFile(fmu) as z:
        return b'needsExecutionTool="false"' in z.read("modelDescription.xml")


@pytest.fixture(scope="module")
def native_fmu(fmu_path):
    if not is_native(fmu_path):
        pytest.skip("the default FMU is the Python runtime here: no C compiler on the PATH")
    return fmu_path


def unpack(fmu: Path, where: Path) -> tuple[str, dict[str, int]]:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(where)
    md = ET.parse(where / "modelDescription.xml").getroot()
    return md.get("guid", ""), {v.get("name"): int(v.get("valueReference")) for v in md.find("ModelVariables")}


def script(guid: str, vr: dict[str, int], activity: hw.Activity, cycles: int = 2) -> tuple[str, list[str]]:
    """An FMI call script that plays `cycles` cycles of the activity and reads every wear output."""
    t, loads, omegas = activity.samples()
    dt = activity.period / len(t)
    lines = [f"instantiate {guid} file:///nowhere", "setup 0", "enter",
             f"setr {vr['cycle_period']} {activity.period!r}", "exit"]
    k = 0
    for _ in range(cycles):
        for load, omega in zip(loads, omegas):
            for c, comp in enumerate("xyz"):
                lines.append(f"setr {vr[f'load_{comp}']} {float(load[c])!r}")
                lines.append(f"setr {vr[f'omega_{comp}']} {float(omega[c])!r}")
            lines.append(f"step {k * dt!r} {dt!r}")
            k += 1
    from hipwear.fmi.variables import outputs
    names = [v.name for v in outputs() if v.type == "Real"]
    lines += [f"getr {vr[n]}" for n in names] + ["term", "free"]
    return "\n".join(lines) + "\n", names


def run_host(exe: list[str], binary: str, text: str, env: dict | None = None) -> dict[str, float]:
    r = subprocess.run([*exe, binary], input=text, capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, (r.stdout[-2000:], r.stderr[-2000:])
    assert r.stdout.rstrip().endswith("END"), r.stdout[-2000:]
    statuses = [ln[2:] for ln in r.stdout.splitlines() if ln.startswith("= ")]
    assert set(statuses[1:]) == {"0"}, [ln for ln in r.stdout.splitlines() if ln.startswith("LOG")][:5]
    return [float(ln[6:]) for ln in r.stdout.splitlines() if ln.startswith("VALUE ")]


@pytest.fixture(scope="module")
def host(c_host):
    return c_host


def test_the_binary_needs_no_python_and_no_execution_tool(native_fmu, tmp_path):
    guid, _ = unpack(native_fmu, tmp_path)
    md = (tmp_path / "modelDescription.xml").read_text()
    assert 'needsExecutionTool="false"' in md
    so = tmp_path / "binaries" / "linux64" / "HipWear.so"
    readelf = shutil.which("readelf")
    if readelf is None:
        pytest.skip("readelf is not installed (binutils)")
    needed = [ln for ln in subprocess.run([readelf, "-d", str(so)], capture_output=True, text=True,
                                          check=True).stdout.splitlines() if "(NEEDED)" in ln]
    assert needed and not any("python" in ln.lower() for ln in needed), needed
    libs = {ln.split("[")[1].split("]")[0] for ln in needed}
    assert libs <= {"libm.so.6", "libc.so.6", "libpthread.so.0"}, libs
    exported = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True).stdout
    for name in ("fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2DeSerializeFMUstate"):
        assert f" {name}" in exported
    assert " hw_" not in exported   # the core's symbols stay inside (-fvisibility=hidden)
    with zipfile.ZipFile(native_fmu) as z:
        names = z.namelist()
    sources = [n for n in names if n.startswith("sources/")]
    root = ET.fromstring((tmp_path / "modelDescription.xml").read_bytes())
    listed = {f.get("name") for f in root.iter("File")}
    assert listed and {f"sources/{n}" for n in listed} <= set(sources)


@pytest.mark.parametrize("name", ACTIVITIES)
def test_equals_the_python_core_on_every_shipped_activity(native_fmu, name, tmp_path):
    """Against hipwear.simulate through fmpy, and against WearAccumulator fed the very same steps
    (the same dt to the bit: the maps' cross-shear of a node that slid nearly one way is sensitive to
    the last bit of the head-centre velocity, and fmpy's communication points are not simulate's)."""
    from fmu_driver import Driver
    act = hw.load_activity(name)
    for prm in (hw.Parameters(), hw.Parameters(contact_model="elastic_foundation", cross_shear_definition="relative",
                                               cross_shear_weighting="pressure", side="right", creep=True)):
        prm = prm.replace(cycle_period=act.period)
        res = run_fmu(native_fmu, act, prm, cycles=2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = hw.simulate(act, prm, cycles=2, cycles_simulated=2)
        for law in ref.laws:
            d = ref.accumulated[law]
            assert res[f"wear_volume_{law}"][-1] == pytest.approx(float(d @ ref.mesh.area), rel=1e-12, abs=0)
            assert res[f"wear_depth_max_{law}"][-1] == pytest.approx(float(d.max()), rel=1e-12, abs=0)
        maps = tmp_path / f"maps_{prm.side}.csv"
        drv = Driver(native_fmu, instance="maps", start_values={**prm.to_dict(), "result_file": str(maps)})
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            acc = hw.WearAccumulator(prm, backend="numpy")
        side = act.for_side(prm.side)
        t, loads, omegas = side.samples()
        dt = side.period / len(t)
        for _ in range(2):
            for load, omega in zip(loads, omegas):
                drv.inputs(load, omega)
                assert drv.step(dt) == 0
                acc.step(dt, load, omega)
                assert drv.get("contact_pressure_max") == pytest.approx(acc.current.p_max, rel=1e-12, abs=0)
                assert drv.get("contact_area") == pytest.approx(acc.current.contact_area, rel=1e-12, abs=0)
                assert drv.get("contact_semi_angle") == pytest.approx(acc.current.psi_max, rel=1e-12, abs=0)
        drv.close()
        tab = read_table(maps, allow_nan=True)
        cols = map_columns(acc.mesh, acc.last_cycle, 1.0, acc.law_names)
        for k, law in enumerate(acc.law_names):
            cols[f"wear_depth_m_{law}"] = acc.wear_depth[k]
        for col, want in cols.items():
            atol = 1e-12 * prm.cup_radius if col[0] in "xyz" and col.endswith("_m") else 0.0
            atol = ROUNDING_FLOOR if col == "cross_shear" else atol   # CS: known to its rounding floor
            got = tab.columns[col]
            same = np.isclose(got, want, rtol=1e-12, atol=atol) | (np.isnan(got) & np.isnan(want))
            assert same.all(), (col, int((~same).sum()))


def test_a_copy_runs_under_env_i_in_a_c_host(native_fmu, host, tmp_path, iso):
    """As a colleague receives it: the FMU copied to an empty folder, unpacked, and run by a C
    host whose environment is empty (no PATH, no PYTHON*, no HOME, no LD_LIBRARY_PATH)."""
    fresh = tmp_path / "colleague"
    fresh.mkdir()
    shutil.copy(native_fmu, fresh / "HipWear.fmu")
    guid, vr = unpack(fresh / "HipWear.fmu", fresh / "unpacked")
    text, names = script(guid, vr, iso)
    env_i = shutil.which("env")
    assert env_i is not None
    values = run_host([env_i, "-i", str(host)], str(fresh / "unpacked" / "binaries" / "linux64" / "HipWear.so"),
                      text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hw.simulate(iso, cycles=2, cycles_simulated=2)
    for name, got in zip(names, values):
        if name.startswith("wear_volume_"):
            law = name[len("wear_volume_"):]
            assert got == pytest.approx(float(ref.accumulated[law] @ ref.mesh.area), rel=1e-12, abs=0)


def test_the_win64_dll_under_wine_equals_linux64(native_fmu, host, tmp_path, iso):
    mingw, wine = shutil.which("x86_64-w64-mingw32-gcc"), shutil.which("wine") or shutil.which("wine64")
    if mingw is None or wine is None:
        pytest.skip("needs mingw-w64 (gcc-mingw-w64-x86-64) and Wine (wine64) from Debian's packages")
    guid, vr = unpack(native_fmu, tmp_path)
    dll = tmp_path / "binaries" / "win64" / "HipWear.dll"
    assert dll.is_file(), "the FMU has no win64 binary although mingw-w64 is installed"
    exe = tmp_path / "host.exe"
    subprocess.run([mingw, "-O1", "-o", str(exe), str(HOST_SOURCE)], check=True)
    text, names = script(guid, vr, iso)
    linux = run_host([str(host)], str(tmp_path / "binaries" / "linux64" / "HipWear.so"), text)
    env = {**os.environ, "WINEDEBUG": "-all", "WINEPREFIX": str(tmp_path / "wineprefix")}
    windows = run_host([wine, str(exe)], str(dll), text, env=env)
    assert len(windows) == len(linux) == len(names)
    for name, a, b in zip(names, windows, linux):
        assert a == pytest.approx(b, rel=1e-12, abs=1e-300), name


def test_the_sources_compile_into_a_working_binary_with_fmpy(native_fmu, tmp_path, iso):
    """The route for a platform hipwear ships no binary for (darwin64, linux on arm): fmpy compile."""
    import sys
    if shutil.which("cmake") is None:
        pytest.skip("fmpy compile needs cmake on the PATH")
    fmu = tmp_path / "SourceOnly.fmu"
    with zipfile.ZipFile(native_fmu) as zin, zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            if not item.filename.startswith("binaries/"):
                zout.writestr(item, zin.read(item.filename))
    r = subprocess.run([sys.executable, "-m", "fmpy.cli", "compile", str(fmu)], capture_output=True, text=True)
    assert r.returncode == 0, f"fmpy could not compile the FMU's sources:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    with zipfile.ZipFile(fmu) as z:
        assert any(n.startswith("binaries/linux64/") for n in z.namelist())
    a = run_fmu(fmu, iso, cycles=1)
    b = run_fmu(native_fmu, iso, cycles=1)
    for law in hw.BUILTIN_LAWS:
        assert a[f"wear_volume_{law}"][-1] == pytest.approx(b[f"wear_volume_{law}"][-1], rel=1e-12)
    assert math.isfinite(a["wear_volume"][-1])
