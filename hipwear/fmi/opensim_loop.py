"""OpenSim in the loop: at every communication step OpenSim computes the hip reaction from its own model
and state (hipwear.io.opensim_model.OpenSimHip.inputs) and hands it, with the hip's angular velocity
and the heel strikes as the master's cycle_index, to HipWear.fmu through fmpy.

    hip = OpenSimHip.open(model, external_loads, actuators, side="right")
    states = hip.states(motion, 0.5, 2.0)
    run = couple_opensim("HipWear.fmu", hip, states, read_forces(forces_sto))
    run.outputs["wear_volume_liu_cross_shear"]          # m^3, the booked cycles

The FMU is stepped from state k to state k + 1 with the inputs OpenSim gives at state k (held over the
step, as every master does), and cycle_index rises by one at the step where the side's vertical ground
reaction has risen through HEEL_STRIKE_GRF: exactly the samples and the cycle starts of the offline
path (opensim_trial, then hipwear.simulate_trial), which it equals to 1e-9 (tested)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FMURunError
from ..io.opensim_model import HEEL_STRIKE_GRF, OpenSimHip
from ..io.opensim import Storage
from ..model.parameters import Parameters
from .cosim import start_values
from .variables import CYCLE_INPUT, INPUT_NAMES, OUTPUT_NAMES


@dataclass
class CoupledRun:
    """What a coupled run gave: the FMU's outputs at the end, the communication points [s], the inputs
    sent (hipwear's pelvis frame: N, rad/s), the cycle_index sent per step, and the FMU's log."""

    outputs: dict[str, Any]
    times: np.ndarray
    load: np.ndarray
    omega: np.ndarray
    cycle_index: np.ndarray
    messages: list = field(default_factory=list)


def couple_opensim(fmu: str | Path, hip: OpenSimHip, states: list, forces: Storage,
                   params: Parameters | None = None, **fmu_parameters: Any) -> CoupledRun:
    """Step HipWear.fmu through the states with OpenSim computing each step's inputs (module docstring).
    params: the model's parameters (default: the paper's implant, cycle_mode 'master' and the hip's
    side); fmu_parameters: the FMU's own (wear_law, cycles_per_period, result_file)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave
    prm = params or Parameters(cycle_mode="master", side=hip.side)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    log: list[tuple[int, str]] = []
    unzip = extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="hipwear-opensim")

    def logger(env, name, status, category, message):
        log.append((int(status), message.decode("utf-8", "replace")))
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, defaultCallbacks
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory, cb.freeMemory = defaultCallbacks.allocateMemory, defaultCallbacks.freeMemory
    from ctypes import byref
    from fmpy.logging import addLoggerProxy
    addLoggerProxy(byref(cb))   # the FMU's printf-style message, formatted
    times = np.array([s.getTime() for s in states])
    n = len(states) - 1
    loads, omegas, index = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros(n, dtype=int)
    try:
        slave.instantiate(callbacks=cb, loggingOn=True)
        slave.setupExperiment(startTime=float(times[0]))
        slave.enterInitializationMode()
        for name, value in start_values(prm, **fmu_parameters).items():
            _set(slave, vr[name], types[name], value)
        slave.exitInitializationMode()
        cycle, before = 0, None
        for k in range(n):
            load, omega = hip.inputs(states[k], forces)   # OpenSim, at this communication point
            grf = hip.vertical_grf(times[k])
            if before is not None and before < HEEL_STRIKE_GRF <= grf:
                cycle += 1
            before = grf
            loads[k], omegas[k], index[k] = load, omega, cycle
            slave.setReal([vr[c] for c in INPUT_NAMES], [*map(float, load), *map(float, omega)])
            slave.setInteger([vr[CYCLE_INPUT]], [cycle])
            slave.doStep(currentCommunicationPoint=float(times[k]),
                         communicationStepSize=float(times[k + 1] - times[k]))
        outputs = {name: _get(slave, vr[name], types[name]) for name in OUTPUT_NAMES}
        slave.terminate()
    except FMICallException as exc:
        raise FMURunError(f"{Path(fmu).name}: {exc}: " + "; ".join(m for st, m in log if st >= 3)) from None
    finally:
        try:
            slave.freeInstance()
        except Exception:  # noqa: BLE001 - a failed instantiate leaves nothing to free
            pass
    return CoupledRun(outputs, times, loads, omegas, index, log)


def _set(slave, vr: int, typ: str, value: Any) -> None:
    if typ == "Real":
        slave.setReal([vr], [float(value)])
    elif typ == "Integer":
        slave.setInteger([vr], [int(value)])
    elif typ == "Boolean":
        slave.setBoolean([vr], [bool(value)])
    else:
        slave.setString([vr], [str(value)])


def _get(slave, vr: int, typ: str) -> Any:
    if typ == "Real":
        return slave.getReal([vr])[0]
    if typ == "Integer":
        return slave.getInteger([vr])[0]
    return bool(slave.getBoolean([vr])[0])
