"""HipWear.fmu on the platforms tool chains run (#33, item 1): Linux binaries that need glibc 2.17 at
most (manylinux2014's floor: RHEL 7 and after, Ubuntu 20.04, Debian 11), read from the binaries'
own symbol versions; the FMI 3.0 aarch64-linux binary run under qemu-user by an aarch64 C master and
equal to x86_64-linux to 1e-12; `build-fmu` says which platforms it built and why any is missing.
The tool chain (zig cc from PyPI's ziglang, the extra 'targets'; qemu-user and Debian's arm64 libc for
the emulated run) is installed by .ci/run; without it the tests skip and say what is missing."""
from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from conftest import unpack_for_c_host
from hipwear.fmu_src.native_build import GLIBC_FLOOR, find_zig, targets

pytestmark = pytest.mark.fmu
HOST = Path(__file__).parent / "c_host" / "fmi3_host.c"
ARM_SYSROOT = Path("/usr/aarch64-linux-gnu")


def _need_zig():
    if find_zig() is None:
        pytest.skip("needs zig cc (pip install 'hipwear[targets]'; the test extra has it)")


@pytest.fixture(scope="module")
def fmu3(fmu3_path):
    _need_zig()
    return fmu3_path


def glibc_versions(binary: Path) -> list[tuple[int, ...]]:
    out = subprocess.run(["objdump", "-T", str(binary)], capture_output=True, text=True, check=True).stdout
    return sorted({tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", out)})


def test_linux_binaries_need_glibc_2_17_at_most(fmu_path, fmu3, tmp_path):
    if shutil.which("objdump") is None:
        pytest.skip("needs objdump (Debian: binutils)")
    floor = tuple(int(x) for x in GLIBC_FLOOR.split("."))
    seen = 0
    for fmu in (fmu_path, fmu3):
        with zipfile.ZipFile(fmu) as z:
            for name in z.namelist():
                if name.startswith("binaries/") and name.endswith(".so") and "linux" in name:
                    z.extract(name, tmp_path / Path(fmu).stem)
                    versions = glibc_versions(tmp_path / Path(fmu).stem / name)
                    assert versions and max(versions) <= floor, (name, versions[-3:])
                    seen += 1
    assert seen == 3   # linux64 (FMI 2.0), x86_64-linux and aarch64-linux (FMI 3.0)


#: the core's transcendental functions: the Python core's numbers are glibc's, so the binaries must call
#: the C library's, never a copy a compiler's run-time library brings (zig's compiler-rt has its own sin
#: and cos, linked in whole when any of its symbols is needed: a last-bit change of every node normal)
LIBM = ("sin", "cos", "acos", "exp", "log", "pow", "hypot")


def test_linux_binaries_take_their_math_functions_from_the_c_library(fmu_path, fmu3, tmp_path):
    if shutil.which("objdump") is None:
        pytest.skip("needs objdump (Debian: binutils)")
    for fmu in (fmu_path, fmu3):
        with zipfile.ZipFile(fmu) as z:
            for name in z.namelist():
                if name.startswith("binaries/") and name.endswith(".so") and "linux" in name:
                    z.extract(name, tmp_path / Path(fmu).stem)
                    out = subprocess.run(["objdump", "-T", str(tmp_path / Path(fmu).stem / name)],
                                         capture_output=True, text=True, check=True).stdout
                    imported = set(re.findall(r"\*UND\*\s+\S+\s+\(?GLIBC_[0-9.]+\)?\s+(\w+)", out))
                    assert set(LIBM) <= imported, (name, sorted(set(LIBM) - imported))


def _host(tmp_path: Path, target: str) -> Path:
    zig = find_zig()
    assert zig is not None
    exe = tmp_path / f"fmi3_host-{target.split('-')[0]}"
    subprocess.run([*zig, "-target", target, "-O1", "-o", str(exe), str(HOST), "-ldl"], check=True,
                   capture_output=True)
    return exe


def test_the_aarch64_binary_runs_the_iso_cycle_under_qemu_as_x86_64_does(fmu3, iso, tmp_path):
    if shutil.which("qemu-aarch64") is None or not (ARM_SYSROOT / "lib").is_dir():
        pytest.skip("needs qemu-user (qemu-aarch64) and Debian's libc6-arm64-cross (/usr/aarch64-linux-gnu)")
    vr, root, inputs = unpack_for_c_host(fmu3, tmp_path, iso, 1)
    ins = ",".join(vr[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z"))
    scalars = [n for n in vr if n.startswith(("wear_volume", "wear_depth_max", "cross_shear_mean"))]
    args = [root.get("instantiationToken"), str(inputs), ins, vr["nodes"],
            ",".join(vr[n] for n in scalars), ",".join(vr[n] for n in ("wear_depth_map",))]
    results = {}
    for arch, prefix in (("x86_64", []), ("aarch64", ["qemu-aarch64", "-L", str(ARM_SYSROOT)])):
        exe = _host(tmp_path, f"{arch}-linux-gnu.{GLIBC_FLOOR}")
        so = tmp_path / "u" / "binaries" / f"{arch}-linux" / "HipWear.so"
        r = subprocess.run(["env", "-i", *prefix, str(exe), str(so), *args], capture_output=True, text=True,
                           timeout=600)
        assert r.returncode == 0 and r.stdout.rstrip().endswith("END"), (arch, r.stdout[-1500:], r.stderr[-500:])
        assert "LOG 3" not in r.stdout, r.stdout[-1500:]
        results[arch] = dict(line.split("=", 1) for line in r.stdout.splitlines() if "=" in line)
    for n in scalars:
        a, b = float(results["x86_64"][f"S{vr[n]}"]), float(results["aarch64"][f"S{vr[n]}"])
        assert b == pytest.approx(a, rel=1e-12, abs=0), n
        assert n == "cross_shear_mean" or a > 0
    ma = [float(x) for x in results["x86_64"][f"A{vr['wear_depth_map']}"].split(",")]
    mb = [float(x) for x in results["aarch64"][f"A{vr['wear_depth_map']}"].split(",")]
    assert mb == pytest.approx(ma, rel=1e-12, abs=1e-300)


def test_build_fmu_says_which_platforms_it_built_and_why_not(tmp_path, capsys, monkeypatch):
    """The report, on a machine without mingw-w64; and a link at the output is replaced, never written
    through (#32: the target stays byte-identical)."""
    from hipwear.cli import main
    import hipwear.fmu_src.native_compile as nc
    monkeypatch.setattr(nc, "find_mingw", lambda: None)        # as on a machine without mingw-w64
    outside = tmp_path / "precious.txt"
    outside.write_bytes(b"not hipwear's\n")
    (tmp_path / "H.fmu").symlink_to(outside)
    assert main(["build-fmu", "--output", str(tmp_path / "H.fmu")]) == 0
    assert outside.read_bytes() == b"not hipwear's\n" and not (tmp_path / "H.fmu").is_symlink()
    assert "modelDescription.xml" in zipfile.ZipFile(tmp_path / "H.fmu").namelist()
    out, err = capsys.readouterr()
    assert "binaries for linux64 (" in out and "C sources for any other platform" in out
    assert "not built: win64: no mingw-w64" in err
    found, missing = targets(3)
    assert {t.platform for t in found} | {m.split(":")[0] for m in missing} == {"x86_64-linux", "aarch64-linux",
                                                                              "x86_64-windows"}
