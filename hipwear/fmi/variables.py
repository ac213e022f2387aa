"""HipWear.fmu's variables, declared once: name, type, causality, unit, bounds, description.

The slave registers exactly these, the build writes their units and bounds into the
modelDescription, `cosim` records the outputs, `ssp` exposes them as connectors and the tests read
them from here. Adding an output is one `Variable(...)` line in `outputs()` and one value in the
slave's `_refresh`. The FMU parameters are the core parameters (from `hipwear.model.parameters`, with
their units and ranges) plus the four of the FMU boundary below.

Units are FMI unit names ("1" for dimensionless); every one is defined with its SI base-unit
exponents in the modelDescription's UnitDefinitions.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from ..model.laws import BUILTIN_LAWS
from ..model.accumulator import MAX_CYCLES
from ..model.parameters import BOOLEAN_PARAMETERS, DESCRIPTIONS, RANGES, STRING_PARAMETERS, Parameters, names

VarType = Literal["Real", "Integer", "Boolean", "String", "UInt64"]


@dataclass(frozen=True)
class Variable:
    """One FMU variable (in the spirit of FMPy's ModelVariable: unit and bounds in one object).

    Attributes:
        name: the variable's name in the modelDescription.
        type: FMI type.
        causality: "input", "output" or "parameter".
        unit: FMI unit name ("1": dimensionless; "" for Boolean, Integer counts and String).
        description: one line.
        min, max: bounds (None: unbounded).
        start: the parameters' default (inputs start at 0; outputs have none).
        discrete: an output that changes only at cycle ends (wear booked there) or a count or flag.
    """

    name: str
    type: VarType
    causality: Literal["input", "output", "parameter", "independent", "structuralParameter"]
    unit: str = ""
    description: str = ""
    min: float | None = None
    max: float | None = None
    start: float | str | bool | None = None
    discrete: bool = False


def gait_inputs() -> tuple[Variable, ...]:
    """The six inputs of the gait (Real, continuous, start 0, pelvis frame): GaitDriver.fmu's outputs."""
    out = []
    for c in "xyz":
        out.append(Variable(f"load_{c}", "Real", "input", "N",
                            f"load pressing the head into the cup, pelvis frame {c} [N]"))
    for c in "xyz":
        out.append(Variable(f"omega_{c}", "Real", "input", "rad/s",
                            f"angular velocity of the head relative to the cup, pelvis frame {c} [rad/s]"))
    return tuple(out)


def inputs() -> tuple[Variable, ...]:
    """Every input: the gait's six and the master's cycle count (Integer, discrete, start 0)."""
    return gait_inputs() + (cycle_input(),)


def cycle_input() -> Variable:
    """The master's cycle count: the cycle a step belongs to (cycle_mode 'master')."""
    return Variable("cycle_index", "Integer", "input", "", "with cycle_mode = 'master': the gait cycle the step "
                    "belongs to, 0 before the first heel strike; the master adds 1 at the step that begins a new cycle "
                    "(a heel strike), and the running cycle is booked then. Other modes ignore it (and say so once)",
                    discrete=True)


def outputs() -> tuple[Variable, ...]:
    """The outputs, in the modelDescription's order."""
    booked = " (booked at cycle ends: it changes only there)"
    out = [Variable("wear_depth_max", "Real", "output", "m", f"maximum wear depth of wear_law, accumulated [m]{booked}",
                    0.0, discrete=True),
           Variable("wear_volume", "Real", "output", "m3", f"wear volume of wear_law, accumulated [m3]{booked}", 0.0,
                    discrete=True)]
    for law in BUILTIN_LAWS:
        out.append(Variable(f"wear_depth_max_{law}", "Real", "output", "m",
                            f"maximum wear depth, law {law}, accumulated [m]{booked}", 0.0, discrete=True))
        out.append(Variable(f"wear_volume_{law}", "Real", "output", "m3",
                            f"wear volume, law {law}, accumulated [m3]{booked}", 0.0, discrete=True))
    out += [
        Variable("contact_pressure_max", "Real", "output", "Pa", "peak contact pressure at the current step [Pa]", 0.0),
        Variable("contact_semi_angle", "Real", "output", "rad", "contact semi-angle psi_max at the current step [rad]",
                 0.0, math.pi / 2),
        Variable("contact_area", "Real", "output", "m2", "contact area on the cup at the current step [m2]", 0.0),
        Variable("cross_shear_mean", "Real", "output", "1",
                 "area-weighted mean cross-shear over the nodes in contact, last cycle [-]", 0.0, 0.5, discrete=True),
        Variable("penetration_total", "Real", "output", "m",
                 f"linear penetration, wear of wear_law + creep, accumulated [m]{booked}", 0.0, discrete=True),
        Variable("penetration_creep", "Real", "output", "m",
                 "creep part of penetration_total (0 unless creep is on) [m]", 0.0, discrete=True),
        Variable("cycles_completed", "Integer", "output", "", "cycles booked so far (each stands for "
                 "cycles_per_period real ones)", 0, discrete=True),
        Variable("last_cycle_duration", "Real", "output", "s", "length of the last booked cycle [s] (cycle_period, or "
                 "the cycle's own with cycle_mode 'master' or 'load'; 0 before the first)", 0.0, discrete=True),
        Variable("time_in_cycle", "Real", "output", "s", "time since the running cycle began [s] (with cycle_mode "
                 "'master' or 'load', before the first cycle start: the partial cycle's)", 0.0),
        Variable("edge_loading", "Boolean", "output", "",
                 "the contact patch reaches the cup rim at the current step (with rim_pressure = 'rescale', the "
                 "default, the pressure on the cup is scaled to carry the whole load; with 'drop' the part beyond the "
                 "rim is lost)", discrete=True),
        Variable("worn_through", "Boolean", "output", "",
                 "the wear depth of wear_law has reached the cup thickness somewhere (the cup is worn through)",
                 discrete=True),
    ]
    return tuple(out)


def boundary_parameters() -> tuple[Variable, ...]:
    """The parameters the FMU adds to the core's."""
    return (
        Variable("wear_law", "String", "parameter", "", "wear law of the outputs wear_depth_max and wear_volume",
                 start="liu_cross_shear"),
        Variable("cycles_per_period", "Real", "parameter", "1",
                 "real gait cycles each booked cycle stands for [-]: every wear output is the sum of the booked "
                 "cycles' wear times this (1, the default: the wear of the cycles the master ran; 1e6: each booked "
                 "cycle stands for a million, e.g. one cycle run for wear per Mc)",
                 0.0, MAX_CYCLES, start=1.0),
        Variable("result_file", "String", "parameter", "", "if not empty, the wear maps CSV is written there at "
                                                            "terminate", start=""),
        Variable("cycle_start_time", "Real", "parameter", "s",
                 "time the first cycle starts; earlier steps are a pre-roll, checked but not booked [s]", start=0.0),
    )


def core_parameters() -> tuple[Variable, ...]:
    """The core parameters as FMU parameters, with the units and ranges of hipwear.model.parameters."""
    out = []
    defaults = Parameters()
    for n in names():
        typ: VarType = "String" if n in STRING_PARAMETERS else "Boolean" if n in BOOLEAN_PARAMETERS else "Real"
        r = RANGES.get(n)
        unit = "" if typ != "Real" else (r.unit if r is not None and r.unit not in ("", "cycles") else "1")
        out.append(Variable(n, typ, "parameter", unit, DESCRIPTIONS.get(n, n),
                            r.low if r is not None else None, r.high if r is not None else None,
                            getattr(defaults, n)))
    return tuple(out)


def parameters() -> tuple[Variable, ...]:
    """Every FMU parameter: the core's, then the boundary's."""
    return core_parameters() + boundary_parameters()


def all_variables() -> tuple[Variable, ...]:
    return parameters() + inputs() + outputs()


#: the six gait inputs (Real): what GaitDriver.fmu gives and fmpy's input signals carry
INPUT_NAMES: tuple[str, ...] = tuple(v.name for v in gait_inputs())
#: the master's cycle input (Integer)
CYCLE_INPUT = cycle_input().name
OUTPUT_NAMES: tuple[str, ...] = tuple(v.name for v in outputs())


def gait_driver_variables() -> tuple[Variable, ...]:
    """GaitDriver.fmu's variables, declared once (the Python slave, the native runtime and both
    modelDescriptions read them): three parameters and the six inputs of HipWear.fmu as outputs."""
    out = [Variable("activity", "String", "parameter", "", "shipped activity name, or the file name of an activity "
                    "CSV embedded at build time (the python runtime also reads a CSV path)", start="iso14242-1"),
           Variable("side", "String", "parameter", "", "'' keeps the activity's side; 'left' or 'right' mirrors it to "
                    "that hip", start=""),
           Variable("load_scale", "Real", "parameter", "1", "factor on the load (body-weight scaling) [-]", 0.0,
                    start=1.0)]
    for v in gait_inputs():
        out.append(Variable(v.name, "Real", "output", v.unit, f"activity {v.name}, pelvis frame [{v.unit}], linear "
                            "between samples and periodic"))
    return tuple(out)


#: the order of the nodes of every map output (FMI 3.0), as hipwear.model.mesh.CupMesh.build makes them
NODE_ORDER = ("nodes in bands of equal polar width from the cup pole to the rim, each band from azimuth 0 (the "
              "cup frame's x_c axis) towards y_c; node_x, node_y, node_z give each node's position")


def fmi3_variables() -> tuple[Variable, ...]:
    """What the FMI 3.0 FMU adds to all_variables() (value references after theirs, in this order): the
    independent variable time, the structural parameter nodes, and the map outputs, each an array
    of nodes values."""
    return (Variable("time", "Real", "independent", "s", "simulation time [s]"),
            Variable("nodes", "UInt64", "structuralParameter", "", "the cup mesh's node count, the length of every "
                     "map output: it follows from mesh_resolution and cup_coverage (5156 for the defaults); set it "
                     "with them", start=5156),
            Variable("wear_depth_map", "Real", "output", "m", f"accumulated wear depth of wear_law per node [m] "
                     f"({NODE_ORDER})", discrete=True),
            Variable("cross_shear_map", "Real", "output", "1", "cross-shear CS of the last cycle per node [-] (NaN "
                     "where the node never touched)", discrete=True),
            Variable("pressure_mean_map", "Real", "output", "Pa", "cycle-mean contact pressure of the last cycle per "
                     "node [Pa]", discrete=True),
            Variable("node_x", "Real", "output", "m", "node position, pelvis frame x [m]", discrete=True),
            Variable("node_y", "Real", "output", "m", "node position, pelvis frame y [m]", discrete=True),
            Variable("node_z", "Real", "output", "m", "node position, pelvis frame z [m]", discrete=True),
            Variable("node_xc", "Real", "output", "m", "node position projected on the cup frame's x_c (anterior) "
                     "[m], for maps", discrete=True),
            Variable("node_yc", "Real", "output", "m", "node position projected on the cup frame's y_c [m], for maps",
                     discrete=True),
            Variable("node_area", "Real", "output", "m2", "cell area of the node [m2]", discrete=True))
