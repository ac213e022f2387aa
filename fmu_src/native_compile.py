"""Compiling the native runtime for every platform this machine can reach: the compilers (zig cc for
Linux at glibc GLIBC_FLOOR and aarch64, this machine's cc, mingw-w64 for Windows), the flags every build
uses, one compiler process per platform side by side, and a content-keyed cache of the binaries
(cache_root). fmu_src/native_build.py writes the sources and the FMU; this module turns sources into
binaries."""
from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path


class NotNative(Exception):
    """The model as registered now has parts the native runtime cannot compute (or nothing compiles here)."""

#: flags every native build uses: no fused multiply-add (the same numbers on every platform), no
#: symbol but the FMI functions exported, and a call of an undeclared function or a pointer made
#: from an integer is an error, never a binary that crashes the host
CFLAGS = ("-O2", "-ffp-contract=off", "-fvisibility=hidden", "-std=c99", "-Wall", "-Wextra", "-Wno-unused-parameter",
          "-Werror=implicit-function-declaration", "-Werror=int-conversion", "-Werror=incompatible-pointer-types")


#: the newest glibc the Linux binaries may need: manylinux2014's floor (RHEL/CentOS 7 and everything
#: after it: RHEL 8 and 9, Ubuntu 20.04, Debian 11). zig cc links against exactly this version.
GLIBC_FLOOR = "2.17"
#: FMI platform names: FMI 2.0's, and FMI 3.0's tuples
PLATFORM_NAMES = {2: {"x86_64-linux": "linux64", "x86_64-windows": "win64"},
                  3: {"x86_64-linux": "x86_64-linux", "aarch64-linux": "aarch64-linux",
                      "x86_64-windows": "x86_64-windows"}}


@dataclass(frozen=True)
class Target:
    """One binary of an FMU: its FMI platform folder, the compiler command, and how it was made (said)."""

    platform: str
    command: tuple[str, ...]
    windows: bool
    how: str


def find_zig() -> tuple[str, ...] | None:
    """zig's C compiler from the ziglang package (PyPI; the extra 'targets'), else None."""
    import importlib.util
    import sys
    if importlib.util.find_spec("ziglang") is None:
        return None
    return (sys.executable, "-m", "ziglang", "cc")


def targets(fmi: int) -> tuple[list[Target], list[str]]:
    """The binaries this machine can build for an FMU of FMI version `fmi`, and a line for each
    platform it cannot, saying why. Linux: zig cc for glibc GLIBC_FLOOR (x86_64, and aarch64 in FMI
    3.0, whose platform tuples name it; FMI 2.0 names no ARM platform), else this machine's cc for
    x86_64 (its own, newer glibc: said); Windows: mingw-w64."""
    names = PLATFORM_NAMES[fmi]
    zig, cc, mingw = find_zig(), find_cc(), find_mingw()
    out: list[Target] = []
    missing: list[str] = []
    for arch in ("x86_64", "aarch64"):
        plat = names.get(f"{arch}-linux")
        if plat is None:
            continue
        if zig is not None:
            out.append(Target(plat, (*zig, "-target", f"{arch}-linux-gnu.{GLIBC_FLOOR}", "-mcpu=baseline"), False,
                              f"zig cc, glibc >= {GLIBC_FLOOR}"))
        elif arch == "x86_64" and cc is not None:
            out.append(Target(plat, (cc,), False, f"{Path(cc).name}, this machine's glibc or newer (install "
                              "hipwear[targets] for glibc " + GLIBC_FLOOR + ")"))
        else:
            missing.append(f"{plat}: no zig cc (pip install 'hipwear[targets]' brings it from PyPI)")
    win = names["x86_64-windows"]
    if mingw is not None:
        out.append(Target(win, (mingw,), True, "mingw-w64"))
    else:
        missing.append(f"{win}: no mingw-w64 (x86_64-w64-mingw32-gcc; Debian: gcc-mingw-w64-x86-64)")
    return out, missing


def cache_root() -> Path | None:
    """Where built binaries are kept, keyed by content (HIPWEAR_CACHE, else $XDG_CACHE_HOME/hipwear or
    ~/.cache/hipwear); None where HIPWEAR_CACHE is 'off' or no home folder is known (then every build
    compiles)."""
    where = os.environ.get("HIPWEAR_CACHE", "")
    if where.lower() in ("off", "0", "no"):
        return None
    if where:
        return Path(where)
    base = os.environ.get("XDG_CACHE_HOME") or (str(Path.home() / ".cache") if os.environ.get("HOME") else "")
    return Path(base) / "hipwear" if base else None


def _cache_key(cmd: list[str], sources: list[Path]) -> str:
    """The content a binary follows from: the compiler command with its flags (the output path aside) and
    every source's name and bytes, and the headers beside them."""
    import hashlib
    h = hashlib.sha256("\0".join(a for a in cmd if not a.startswith(str(sources[0].parent.parent))).encode())
    for p in sorted({*sources, *sources[0].parent.glob("*.h")}):
        h.update(b"\0" + p.name.encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def compile_shared(sources: list[Path], out: Path, cc: str | tuple[str, ...], windows: bool = False,
                   libs: tuple[str, ...] = ()) -> Path:
    """Compile the shared library `out` (linked with libm and `libs`). A binary of the same content
    (compiler, flags, sources) built before is taken from the cache (cache_root) instead, after its own
    checksum is verified; a new one is stored there, written whole (or the cache is left as it was)."""
    import hashlib
    command = (cc,) if isinstance(cc, str) else tuple(cc)
    cmd = [*command, "-shared", *CFLAGS, "-o", str(out), *map(str, sources), "-lm", *libs]
    if not windows:
        cmd.insert(len(command) + 1, "-fPIC")
    else:
        cmd += ["-static-libgcc", "-Wl,--no-insert-timestamp"]
    root = cache_root()
    key = _cache_key([a for a in cmd if a != str(out)], sources) if root is not None else ""
    cached = root / "native" / key / out.name if root is not None else None
    if cached is not None and cached.is_file() and not cached.is_symlink():
        data = cached.read_bytes()
        sidecar = cached.with_name(cached.name + ".sha256")
        if sidecar.is_file() and sidecar.read_text().strip() == hashlib.sha256(data).hexdigest():
            out.write_bytes(data)
            return out
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        from hipwear.errors import compiler_failure
        raise compiler_failure(f"compiling the native runtime ({out.name})", r.stderr)
    if cached is not None:
        try:
            from hipwear.io.files import atomic_write
            data = out.read_bytes()
            with atomic_write(cached) as tmp:
                tmp.write_bytes(data)
            with atomic_write(cached.with_name(cached.name + ".sha256")) as tmp:
                tmp.write_text(hashlib.sha256(data).hexdigest() + "\n")
        except OSError:
            pass   # a cache that cannot be written is no cache: the build stands
    return out


def find_cc() -> str | None:
    return shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def find_mingw() -> str | None:
    return shutil.which("x86_64-w64-mingw32-gcc")


def _binaries(sources: list[Path], tmp: Path, name: str, fmi: int, windows: bool | None,
              report: list | None, progress=None) -> dict[str, Path]:
    """Every binary this machine can build (targets), compiled; the report says which and why not;
    progress(done, total) is called as each binary is ready (hipwear.io.progress.Progress: a bar on a
    terminal, a line in a log, nothing for a short build)."""
    found, missing = targets(fmi)
    if windows and not any(t.windows for t in found):
        raise NotNative("no mingw-w64 cross compiler (x86_64-w64-mingw32-gcc; Debian: gcc-mingw-w64-x86-64)")
    from concurrent.futures import ThreadPoolExecutor
    chosen = [t for t in found if not (t.windows and windows is False)]
    jobs = {}
    with ThreadPoolExecutor(max_workers=max(1, min(len(chosen), os.cpu_count() or 1))) as pool:
        for t in chosen:   # one compiler process per platform, side by side
            folder = tmp / t.platform
            folder.mkdir(exist_ok=True)
            ext = ".dll" if t.windows else ".so"
            jobs[f"binaries/{t.platform}/{name}{ext}"] = pool.submit(compile_shared, sources, folder / f"{name}{ext}",
                                                                     t.command, t.windows)
        from concurrent.futures import as_completed
        for done, job in enumerate(as_completed(jobs.values()), 1):
            job.result()   # a compiler's failure is said as it comes, never after a progress line counting it
            if progress is not None:
                progress(done, len(jobs))
        out: dict[str, Path] = {key: job.result() for key, job in jobs.items()}
    if report is not None:
        report += [f"{t.platform} ({t.how})" for t in chosen]
    if not any(not t.windows for t in found):
        raise NotNative("no C compiler (cc, gcc or clang on the PATH, or zig cc from pip install 'hipwear[targets]')")
    if report is not None:
        report += [f"not built: {m}" for m in missing]
    return out
