"""An SSP 1.0 system (System Structure and Parameterization) connecting GaitDriver.fmu's six
outputs to HipWear.fmu's six inputs, with inline parameter bindings, packed as a .ssp archive.

    write_ssp("gait_hip.ssp", "dist/HipWear.fmu", "dist/GaitDriver.fmu", activity="iso14242-1")

Runs with fmpy.ssp (`simulate_ssp`) and with libcosim (`CosimExecution.from_ssp_file`), and carries
OpenModelica's annotation (a fixed-step master and its step) that OMSimulator reads on import.

Parameter bindings: libcosim applies the SSP's ParameterBindings; fmpy.ssp (0.3.x) reads them and
then drops them without a word, so a bound `cycles_per_period = 1e6` is lost and the wear comes out
1e6 times too small. Pass them yourself with `fmpy_parameter_set(ssp)`:

    simulate_ssp(ssp, ..., parameter_set=fmpy_parameter_set(ssp))

fmpy.ssp cannot set String variables at all: `fmpy_parameter_set` refuses a String binding that
differs from the FMU's own start value (SSPError naming it) rather than run the wrong activity.

Masters differ in the first step: libcosim exchanges the initial outputs before stepping, while
fmpy.ssp starts every connection at 0 and passes values one step late (so HipWear sees zero load
over its first step unless the run starts one step early, a pre-roll that HipWear does not book
before its cycle_start_time), see README.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import io
from dataclasses import dataclass, field

from .variables import INPUT_NAMES, outputs
from ..errors import SSPError

#: HipWear outputs exposed as connectors (so that SSP masters record them), with their FMI types.
HIPWEAR_OUTPUTS = tuple((v.name, v.type) for v in outputs())

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}

#: communication step written into OMSimulator's annotation [s] (the shipped cycles' sampling)
OMS_STEP_SIZE = 0.01

for _k, _v in NS.items():
    ET.register_namespace(_k, _v)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _component(parent, name: str, source: str, connectors: list[tuple[str, str, str]], parameters: dict) -> None:
    comp = ET.SubElement(parent, _q("ssd", "Component"), name=name, source=source,
                         type="application/x-fmu-sharedlibrary")
    conns = ET.SubElement(comp, _q("ssd", "Connectors"))
    for cname, kind, typ in connectors:
        c = ET.SubElement(conns, _q("ssd", "Connector"), name=cname, kind=kind)
        ET.SubElement(c, _q("ssc", typ))
    if parameters:
        binds = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
        bind = ET.SubElement(binds, _q("ssd", "ParameterBinding"))
        values = ET.SubElement(bind, _q("ssd", "ParameterValues"))
        pset = ET.SubElement(values, _q("ssv", "ParameterSet"), version="1.0", name=f"{name}_parameters")
        plist = ET.SubElement(pset, _q("ssv", "Parameters"))
        for pname, value in parameters.items():
            p = ET.SubElement(plist, _q("ssv", "Parameter"), name=pname)
            if isinstance(value, str):
                ET.SubElement(p, _q("ssv", "String"), value=value)
            else:
                ET.SubElement(p, _q("ssv", "Real"), value=repr(float(value)))


def system_structure(activity: str = "iso14242-1", hipwear_parameters: dict | None = None,
                     driver_parameters: dict | None = None, stop_time: float | None = None) -> bytes:
    """The SystemStructure.ssd of the gait-driver -> HipWear system."""
    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name="GaitHipWear")
    system = ET.SubElement(root, _q("ssd", "System"), name="GaitHipWear")
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    _component(elements, "gait", "resources/GaitDriver.fmu", [(n, "output", "Real") for n in INPUT_NAMES],
               {"activity": activity, **(driver_parameters or {})})
    connectors = [(n, "output", t) for n, t in HIPWEAR_OUTPUTS]
    _component(elements, "hip", "resources/HipWear.fmu", [(n, "input", "Real") for n in INPUT_NAMES] + connectors,
               dict(hipwear_parameters or {}))
    connections = ET.SubElement(system, _q("ssd", "Connections"))
    for n in INPUT_NAMES:
        ET.SubElement(connections, _q("ssd", "Connection"), startElement="gait", startConnector=n,
                      endElement="hip", endConnector=n)
    _oms_annotation(system, [(_q("oms", "SimulationInformation"), {})],
                    (_q("oms", "FixedStepMaster"), {"description": "oms-ma", "stepSize": repr(OMS_STEP_SIZE),
                                                    "absoluteTolerance": "1e-4", "relativeTolerance": "1e-4"}))
    if stop_time is not None:
        exp = ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0", stopTime=repr(float(stop_time)))
        _oms_annotation(exp, [], (_q("oms", "SimulationInformation"),
                                  {"resultFile": "GaitHipWear_res.csv", "loggingInterval": "0.0"}))
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def _oms_annotation(parent, path: list[tuple[str, dict]], leaf: tuple[str, dict]) -> None:
    """OpenModelica's <ssd:Annotations> block (OMSimulator's master settings); other masters skip it."""
    node = ET.SubElement(ET.SubElement(ET.SubElement(parent, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                                       type="org.openmodelica"), _q("oms", "Annotations"))
    for tag, attrib in path:
        node = ET.SubElement(node, tag, attrib)
    ET.SubElement(node, leaf[0], leaf[1])


@dataclass
class _Parameter:
    """One binding in the shape fmpy.ssp's `set_parameters` reads (name 'component.variable', value)."""
    name: str
    value: float | int | bool
    type: str = "Real"


@dataclass
class _ParameterSet:
    """What fmpy.ssp's `simulate_ssp(parameter_set=...)` reads: a list of `.parameters`."""
    parameters: list[_Parameter] = field(default_factory=list)


def bindings(ssp: str | Path) -> dict[str, dict[str, tuple[str, str]]]:
    """The inline parameter bindings of an SSP archive: {component: {name: (type, value text)}}."""
    try:
        with zipfile.ZipFile(ssp) as z:
            root = ET.fromstring(z.read("SystemStructure.ssd"))
    except (OSError, zipfile.BadZipFile, KeyError, ET.ParseError) as e:
        raise SSPError(f"SSP file {str(ssp)!r} is not an SSP archive with a SystemStructure.ssd: {e}") from None
    out: dict[str, dict[str, tuple[str, str]]] = {}
    for comp in root.iter(_q("ssd", "Component")):
        values = out.setdefault(comp.get("name", ""), {})
        for par in comp.iter(_q("ssv", "Parameter")):
            for child in par:
                values[par.get("name", "")] = (child.tag.split("}")[-1], child.get("value", ""))
    return out


def _fmu_starts(ssp: str | Path) -> dict[str, dict[str, str | None]]:
    """{component: {variable: start text}} read from the FMUs inside the archive."""
    starts: dict[str, dict[str, str | None]] = {}
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        for comp in root.iter(_q("ssd", "Component")):
            with zipfile.ZipFile(io.BytesIO(z.read(comp.get("source", "")))) as fmu:
                md = ET.fromstring(fmu.read("modelDescription.xml"))
            starts[comp.get("name", "")] = {
                v.get("name", ""): next((t.get("start") for t in v), None) for v in md.iter("ScalarVariable")}
    return starts


def fmpy_parameter_set(ssp: str | Path) -> _ParameterSet:
    """The SSP's Real, Integer and Boolean bindings as the `parameter_set` fmpy.ssp's `simulate_ssp`
    accepts (it applies them after fmi2SetupExperiment, before initialization). A String binding is
    refused when it differs from the FMU's start value, since fmpy.ssp cannot set strings."""
    starts = _fmu_starts(ssp)
    pset = _ParameterSet()
    for comp, values in bindings(ssp).items():
        for name, (typ, text) in values.items():
            if typ == "String":
                if starts.get(comp, {}).get(name) != text:
                    raise SSPError(f"SSP binding {comp}.{name} = {text!r} (String) cannot be applied by fmpy.ssp, "
                                   f"which sets no String variables, and differs from the FMU's start value "
                                   f"{starts.get(comp, {}).get(name)!r}: run this SSP with libcosim, or bind only "
                                   f"Real, Integer and Boolean parameters")
                continue
            value: float | int | bool = (float(text) if typ == "Real" else int(text) if typ == "Integer"
                                         else text.strip().lower() in ("true", "1"))
            pset.parameters.append(_Parameter(f"{comp}.{name}", value, typ))
    return pset


def write_ssp(path: str | Path, hipwear_fmu: str | Path, driver_fmu: str | Path, activity: str = "iso14242-1",
              hipwear_parameters: dict | None = None, driver_parameters: dict | None = None,
              stop_time: float | None = None) -> Path:
    """Pack the system and both FMUs into an .ssp archive."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", system_structure(activity, hipwear_parameters, driver_parameters, stop_time))
        z.write(hipwear_fmu, "resources/HipWear.fmu")
        z.write(driver_fmu, "resources/GaitDriver.fmu")
    return p
