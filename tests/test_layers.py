"""The plan of the house, read from the code (README, Layout): every import of every module of
hipwear, lazy and TYPE_CHECKING ones included, runs down the layers

    errors, citations, extras, version, wiring  <  model  <  io  <  studies, fmi  <  cli  <  hipwear/__init__

with no circle at any level; the model imports no plotting or file module; no module is over 500
lines, and the WearAccumulator class is under 250."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parent.parent / "hipwear"
BOTTOM = {"hipwear.errors", "hipwear.citations", "hipwear.extras", "hipwear.version", "hipwear.wiring"}
RANK = {"model": 1, "io": 2, "studies": 3, "fmi": 3, "cli": 4}
#: third-party modules the model may not import: presentation and files
FORBIDDEN_IN_MODEL = ("matplotlib", "tqdm", "meshio", "fmpy", "pythonfmu", "dask", "pathlib", "tomllib", "csv")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def imports(name: str) -> list[tuple[str, int]]:
    """(imported module, line) of every import statement anywhere in the module."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:   # `from pkg import submodule` is an import of the submodule
                sub = f"{target}.{a.name}"
                out.append((sub if sub in MODULES else target, node.lineno))
    return out


def layer(name: str) -> int:
    if name in BOTTOM:
        return 0
    parts = name.split(".")
    if len(parts) >= 2 and parts[1] in RANK:
        return RANK[parts[1]]
    return 5   # hipwear/__init__ and __main__: the facade over everything


def internal_graph() -> dict[str, set[str]]:
    return {n: {m for m, _ in imports(n) if m in MODULES and m != n} for n in MODULES}


def test_every_module_has_a_layer():
    loose = [n for n in MODULES if layer(n) == 5 and n not in ("hipwear", "hipwear.__main__")]
    assert loose == []


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_run_down_the_layers(name):
    bad = [(m, line) for m, line in imports(name) if m in MODULES and layer(m) > layer(name)]
    if layer(name) == 3:   # studies and fmi are side by side: neither imports the other
        side = name.split(".")[1]
        bad += [(m, line) for m, line in imports(name) if m in MODULES and layer(m) == 3 and m.split(".")[1] != side]
    assert bad == [], f"{name} imports upward: {bad}"


@pytest.mark.parametrize("name", sorted(n for n in MODULES if layer(n) <= 1))
def test_the_model_imports_no_files_and_no_plotting(name):
    bad = [(m, line) for m, line in imports(name) if m.split(".")[0] in FORBIDDEN_IN_MODEL]
    assert bad == [], f"{name}: {bad}"


def test_no_import_circle_at_any_level():
    graph = internal_graph()
    state: dict[str, int] = {}
    circles = []

    def visit(n: str, path: list[str]) -> None:
        state[n] = 1
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                circles.append(path[path.index(m):] + [m] if m in path else [n, m])
            elif m not in state:
                visit(m, path + [m])
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n, [n])
    assert circles == []


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_module_is_over_500_lines(name):
    assert len(MODULES[name].read_text(encoding="utf-8").splitlines()) <= 500


def test_the_accumulator_class_is_under_250_lines():
    tree = ast.parse(MODULES["hipwear.model.accumulator"].read_text(encoding="utf-8"))
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "WearAccumulator")
    assert cls.end_lineno - cls.lineno + 1 < 250


FMU_SRC = PKG.parent / "fmu_src"


@pytest.mark.parametrize("path", sorted(FMU_SRC.glob("*.py")), ids=lambda p: p.name)
def test_the_fmu_build_imports_modules_that_exist(path):
    """fmu_src is installed as hipwear.fmu_src (the fmi layer): its imports of hipwear resolve."""
    missing = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level >= 2:
                target = "hipwear" + (f".{node.module}" if node.module else "")
            elif node.level == 0 and (node.module or "").startswith("hipwear"):
                target = node.module or ""
            else:
                continue
            if target not in MODULES and not any(f"{target}.{a.name}" in MODULES for a in node.names):
                missing.append((target, node.lineno))
            elif target in MODULES and layer(target) > RANK["fmi"]:
                missing.append((target, node.lineno))
    assert missing == []


def test_a_plain_install_carries_every_package_and_the_c_sources():
    """pip install . (not -e) installs what pyproject.toml lists: every package of hipwear/ and the
    C sources the FMU build compiles must be there."""
    import tomllib
    cfg = tomllib.loads((PKG.parent / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    listed = set(cfg["packages"])
    packages = {module_name(p) for p in PKG.rglob("__init__.py")}
    assert packages <= listed, sorted(packages - listed)
    data = cfg["package-data"]["hipwear.fmu_src"]
    for folder in ("native", "runtime"):
        for ext in ("c", "h"):
            if list((FMU_SRC / folder).glob(f"*.{ext}")):
                assert f"{folder}/*.{ext}" in data, (folder, ext)


def test_the_c_core_lies_below_its_fmi_glue():
    """The native core (the files mirroring hipwear/model) includes no FMI header and calls no function
    the FMI glue defines; logging reaches the glue through the accumulator's notice callback, as in the
    Reference FMUs' model/glue split (#33, item 6)."""
    import re
    from hipwear.fmu_src.native_build import CORE_HEADERS, CORE_SOURCES, FMI2_SOURCES
    native = FMU_SRC / "native"
    glue = [*FMI2_SOURCES, "fmi3.c"]
    defined = set()
    for name in glue:
        text = (native / name).read_text(encoding="utf-8")
        defined |= set(re.findall(r"^[A-Za-z_][\w \*]*?\b(\w+)\([^;]*\)\s*\{", text, re.M))
    assert {"log_notice", "logf_", "do_step", "fmi2DoStep"} <= defined
    for name in (*CORE_SOURCES, *CORE_HEADERS):
        text = re.sub(r"/\*.*?\*/|//[^\n]*|\"(?:\\.|[^\"\\])*\"", "", (native / name).read_text(encoding="utf-8"),
                      flags=re.S)
        includes = set(re.findall(r'#include "([^"]+)"', (native / name).read_text(encoding="utf-8")))
        assert includes <= {*CORE_HEADERS, "hw_generated.h"}, (name, includes)   # no FMI header
        calls = set(re.findall(r"\b(\w+)\s*\(", text))
        assert not (calls & defined), (name, sorted(calls & defined))
