"""Finishing the modelDescription.xml that pythonfmu writes.

pythonfmu 0.7 writes no units, no min/max and no ModelStructure/InitialUnknowns. This adds:
UnitDefinitions (SI base-unit exponents, display units mm, mm2, mm3, kN, MPa, deg, deg/s), a
unit (and display unit) on every Real, min/max where physics or validation bounds a value, and
InitialUnknowns listing every output (FMI 2.0, section 2.2.8: outputs with initial =
'calculated' must be listed; dependencies omitted = may depend on all inputs and parameters).
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

#: unit name -> (SI base-unit exponents, [(display unit, factor)]), value_display = factor * value
UNITS: dict[str, tuple[dict[str, int], list[tuple[str, float]]]] = {
    "1": ({}, []),
    "m": ({"m": 1}, [("mm", 1e3), ("um", 1e6)]),
    "m2": ({"m": 2}, [("mm2", 1e6)]),
    "m3": ({"m": 3}, [("mm3", 1e9)]),
    "s": ({"s": 1}, []),
    "N": ({"kg": 1, "m": 1, "s": -2}, [("kN", 1e-3)]),
    "Pa": ({"kg": 1, "m": -1, "s": -2}, [("MPa", 1e-6), ("GPa", 1e-9)]),
    "rad": ({"rad": 1}, [("deg", 180.0 / math.pi)]),
    "rad/s": ({"rad": 1, "s": -1}, [("deg/s", 180.0 / math.pi)]),
}

#: preferred display unit per unit (literature units)
DISPLAY = {"m": "mm", "m2": "mm2", "m3": "mm3", "Pa": "MPa", "rad": "deg", "rad/s": "deg/s"}


def unit_definitions() -> ET.Element:
    root = ET.Element("UnitDefinitions")
    for name, (base, displays) in UNITS.items():
        u = ET.SubElement(root, "Unit", name=name)
        ET.SubElement(u, "BaseUnit", {k: str(v) for k, v in base.items()})
        for dname, factor in displays:
            ET.SubElement(u, "DisplayUnit", name=dname, factor=repr(factor))
    return root


def _finish_variable(sv, units: dict[str, str], bounds: dict, display_overrides: dict[str, str]) -> None:
    """Bounds, start (repr, within bounds), unit and display unit of one ScalarVariable."""
    name = sv.get("name")
    real = sv.find("Real")
    typ = real if real is not None else next(iter(sv))
    lo, hi = bounds.get(name, (None, None))
    if lo is not None:
        typ.set("min", repr(float(lo)) if real is not None else str(int(lo)))
    if hi is not None:
        typ.set("max", repr(float(hi)) if real is not None else str(int(hi)))
    if real is None:
        return
    if real.get("start") is not None:
        # pythonfmu writes starts with 16 significant digits, which can round past a bound
        # (cup_coverage: 1.570796326794897 > max pi/2); repr round-trips the exact double
        start = float(real.get("start"))
        if lo is not None and start < lo:
            start = float(lo)
        if hi is not None and start > hi:
            start = float(hi)
        real.set("start", repr(start))
    if name not in units:
        raise KeyError(f"no unit for Real variable {name!r}")
    unit = units[name]
    if unit not in UNITS:
        raise KeyError(f"unit {unit!r} of {name!r} is not defined")
    real.set("unit", unit)
    disp = display_overrides.get(name, DISPLAY.get(unit))
    if disp:
        real.set("displayUnit", disp)
    if not sv.get("description"):
        raise KeyError(f"variable {name!r} has no description")


#: the DefaultExperiment of every HipWear FMU: one 1 s cycle (the default cycle_period) in 10 ms steps
DEFAULT_STOP = 1.0
DEFAULT_STEP = 0.01


def finish(xml_bytes: bytes, units: dict[str, str], bounds: dict[str, tuple[float | None, float | None]],
           display_overrides: dict[str, str] | None = None) -> bytes:
    """Return the finished modelDescription.xml.

    Args:
        units: variable name -> unit name (every Real must have one).
        bounds: variable name -> (min, max), None for no bound.
        display_overrides: variable name -> display unit (else DISPLAY of its unit).
    """
    root = ET.fromstring(xml_bytes)
    display_overrides = display_overrides or {}
    # UnitDefinitions right after CoSimulation (schema order)
    children = list(root)
    pos = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
    root.insert(pos, unit_definitions())
    outputs = []
    variables, structure = root.find("ModelVariables"), root.find("ModelStructure")
    if variables is None or structure is None:
        raise KeyError("modelDescription.xml has no ModelVariables or ModelStructure")
    for index, sv in enumerate(variables, start=1):
        if sv.get("causality") == "output":
            outputs.append(index)
        _finish_variable(sv, units, bounds, display_overrides)
    if root.find("DefaultExperiment") is None:    # as the native runtime's: one ISO cycle in 10 ms steps
        children = list(root)
        at = next(i for i, c in enumerate(children) if c.tag in ("VendorAnnotations", "ModelVariables"))
        root.insert(at, ET.Element("DefaultExperiment", startTime="0.0", stopTime=repr(DEFAULT_STOP),
                                   stepSize=repr(DEFAULT_STEP)))
    for old in structure.findall("InitialUnknowns"):
        structure.remove(old)
    if outputs:
        init = ET.SubElement(structure, "InitialUnknowns")
        for i in outputs:
            ET.SubElement(init, "Unknown", index=str(i))
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def _native_header(description: str, version: str) -> dict[str, str]:
    """The attributes of fmiModelDescription that the native FMI 2.0 and 3.0 descriptions share."""
    import datetime
    return {"description": description, "author": "hipwear developers", "version": version, "license": "MIT",
            "generationTool": f"hipwear {version} (native runtime)",
            "generationDateAndTime": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
            "variableNamingConvention": "flat"}


def _log_categories_and_experiment(root: ET.Element, default_stop: float, default_step: float) -> None:
    """The LogCategories and the DefaultExperiment of the native FMI 2.0 and 3.0 descriptions (in schema
    order, after the unit and type definitions)."""
    cats = ET.SubElement(root, "LogCategories")
    for name, text in (("logStatusWarning", "warnings: edge loading, extrapolation, worn through"),
                       ("logStatusError", "every refused call, with what is valid"), ("logAll", "everything")):
        ET.SubElement(cats, "Category", name=name, description=text)
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=repr(float(default_stop)),
                  stepSize=repr(float(default_step)))


def native_model_description(guid: str, sources: list[str], description: str, version: str,
                             default_step: float = DEFAULT_STEP, default_stop: float = DEFAULT_STOP, variables=None,
                             model: str = "HipWear") -> bytes:
    """modelDescription.xml of the native HipWear.fmu (FMI 2.0 co-simulation), written from
    hipwear.fmi.variables: the same names, order (value references), units, bounds, starts and
    descriptions as the Python runtime's; needsExecutionTool="false"; the C sources listed."""
    from hipwear.fmi.variables import all_variables
    variables = all_variables() if variables is None else variables
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": model, "guid": guid, **_native_header(description, version),
        "numberOfEventIndicators": "0"})
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": model, "needsExecutionTool": "false", "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true", "providesDirectionalDerivative": "false"})
    files = ET.SubElement(cs, "SourceFiles")
    for name in sources:
        ET.SubElement(files, "File", name=name)
    root.append(unit_definitions())
    _log_categories_and_experiment(root, default_stop, default_step)
    model_variables = ET.SubElement(root, "ModelVariables")
    outputs = []
    for vr, v in enumerate(variables):
        _native_variable(model_variables, vr, v)
        if v.causality == "output":
            outputs.append(vr + 1)
    structure = ET.SubElement(root, "ModelStructure")
    for tag in ("Outputs", "InitialUnknowns"):
        el = ET.SubElement(structure, tag)
        for i in outputs:
            ET.SubElement(el, "Unknown", index=str(i))
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def _native_variable(parent: ET.Element, vr: int, v) -> None:
    """One ScalarVariable of the native modelDescription from its hipwear.fmi.variables.Variable."""
    attrs = {"name": v.name, "valueReference": str(vr), "description": v.description, "causality": v.causality}
    if v.causality == "parameter":
        attrs.update(variability="fixed", initial="exact")
    elif v.causality == "input":
        attrs.update(variability="continuous" if v.type == "Real" else "discrete")
    else:
        attrs.update(variability="discrete" if v.discrete else "continuous")
    sv = ET.SubElement(parent, "ScalarVariable", attrs)
    typ: dict[str, str] = {}
    if v.type == "Real":
        if v.unit:
            typ["unit"] = v.unit
            if DISPLAY.get(v.unit):
                typ["displayUnit"] = DISPLAY[v.unit]
        if v.min is not None:
            typ["min"] = repr(float(v.min))
        if v.max is not None:
            typ["max"] = repr(float(v.max))
    elif v.type == "Integer" and v.min is not None:
        typ["min"] = str(int(v.min))
    if v.causality == "input":
        typ["start"] = "0.0" if v.type == "Real" else "0"
    elif v.causality == "parameter":
        typ["start"] = (repr(float(v.start)) if v.type == "Real" else ("true" if v.start else "false")
                        if v.type == "Boolean" else str(v.start))
    ET.SubElement(sv, v.type, typ)


FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String", "UInt64": "UInt64"}


def fmi3_model_description(guid: str, description: str, version: str, default_step: float = DEFAULT_STEP,
                           default_stop: float = DEFAULT_STOP) -> bytes:
    """modelDescription.xml of the FMI 3.0 HipWear FMU, from the same declarations as the FMI 2.0 one
    (hipwear.fmi.variables.all_variables, value references alike) plus fmi3_variables(): time, the
    structural parameter nodes and the map outputs, arrays of `nodes` values."""
    from hipwear.fmi.variables import all_variables, fmi3_variables
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": "HipWear", "instantiationToken": guid,
        **_native_header(description, version)})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": "HipWear", "needsExecutionTool": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
        "canGetAndSetFMUState": "true", "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false",
        "providesAdjointDerivatives": "false", "canHandleVariableCommunicationStepSize": "true",
        "maxOutputDerivativeOrder": "0", "hasEventMode": "false"})
    root.append(unit_definitions())
    types = ET.SubElement(root, "TypeDefinitions")   # schema order: after UnitDefinitions, before LogCategories
    _log_categories_and_experiment(root, default_stop, default_step)
    used_units: set[str] = set()
    mv = ET.SubElement(root, "ModelVariables")
    base = all_variables()
    extra = fmi3_variables()
    nodes_vr = len(base) + 1
    outputs = []
    for vr, v in enumerate([*base, *extra]):
        if _fmi3_variable(mv, vr, v, used_units, dimension=str(nodes_vr) if vr >= nodes_vr + 1 else None):
            outputs.append(vr)
    for unit in sorted(used_units):
        attrs = {"name": f"hipwear.{unit}", "unit": unit}
        if DISPLAY.get(unit):
            attrs["displayUnit"] = DISPLAY[unit]
        ET.SubElement(types, "Float64Type", attrs)
    structure = ET.SubElement(root, "ModelStructure")
    for vr in outputs:
        ET.SubElement(structure, "Output", valueReference=str(vr))
    for vr in outputs:
        ET.SubElement(structure, "InitialUnknown", valueReference=str(vr))
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def fmi3_build_description(sources: list[str]) -> bytes:
    """sources/buildDescription.xml of the FMI 3.0 FMU: the C99 sources that make its binary."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    conf = ET.SubElement(root, "BuildConfiguration", modelIdentifier="HipWear")
    files = ET.SubElement(conf, "SourceFileSet", language="C99")
    for name in sources:
        ET.SubElement(files, "SourceFile", name=name)
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def _fmi3_variable(parent: ET.Element, vr: int, v, used_units: set, dimension: str | None) -> bool:
    """One FMI 3.0 variable from its hipwear.fmi.variables.Variable (an array of `dimension`'s value
    where given); True for an output."""
    attrs = {"name": v.name, "valueReference": str(vr), "description": v.description, "causality": v.causality}
    typ = FMI3_TYPES[v.type]
    if v.causality in ("parameter", "structuralParameter"):
        attrs.update(variability="fixed", initial="exact")
    elif v.causality in ("input", "independent"):
        attrs.update(variability="continuous" if typ == "Float64" else "discrete")
    else:
        attrs.update(variability="discrete" if (v.discrete or v.type != "Real") else "continuous")
    if typ == "Float64" and v.unit:   # the unit through a declared type (every FMI 3.0 importer reads those)
        attrs["declaredType"] = f"hipwear.{v.unit}"
        used_units.add(v.unit)
    if v.min is not None and typ in ("Float64", "Int32", "UInt64"):
        attrs["min"] = repr(float(v.min)) if typ == "Float64" else str(int(v.min))
    if v.max is not None and typ == "Float64":
        attrs["max"] = repr(float(v.max))
    if v.causality == "input":
        attrs["start"] = "0.0" if typ == "Float64" else "0"
    elif v.causality in ("parameter", "structuralParameter") and typ != "String":
        attrs["start"] = (repr(float(v.start)) if typ == "Float64" else ("true" if v.start else "false")
                          if typ == "Boolean" else str(v.start))
    el = ET.SubElement(parent, typ, attrs)
    if typ == "String" and v.causality == "parameter":
        ET.SubElement(el, "Start", value=str(v.start))
    if dimension is not None:   # the map outputs: arrays of `nodes` values
        ET.SubElement(el, "Dimension", valueReference=dimension)
    return v.causality == "output"
