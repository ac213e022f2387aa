"""GaitDriver.fmu: plays a hipwear activity back as load and angular velocity outputs.

Outputs at time t are the activity's inputs at t (linear between samples, periodic), in the
pelvis frame, so connecting them to HipWear.fmu's inputs feeds it the activity. Parameters:
`activity` (a shipped activity name, bundled in the FMU, or an activity CSV path), `side` ('' keeps
the file's side; 'left' or 'right' mirrors it to that hip) and `load_scale`. The build names the
module `hipwear_fmu_GaitDriver_v<version>`, its own name beside HipWear's. Errors are logged with
status fmi2Error and refuse the step (fmi2Error through hipwear's shim, see hipwear_slave.py).
"""
from __future__ import annotations

import importlib
import math
from pathlib import Path
from typing import Any

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real, String
from pythonfmu.enums import Fmi2Status

CORE = "hipwear"  # replaced by the build with the bundled core's module name
core = importlib.import_module(CORE)
activity_mod = importlib.import_module(CORE + ".io.activities")
fmu_variables = importlib.import_module(CORE + ".fmi.variables")

OUTPUTS = ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")


class GaitDriver(Fmi2Slave):
    author = "hipwear developers"
    description = "Plays a hipwear activity (load and head angular velocity over a cycle) back as outputs"
    license = "MIT"
    version = getattr(core, "__version__", "0")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.modelName = "GaitDriver"
        self.activity = "iso14242-1"
        self.side = ""
        self.load_scale = 1.0
        self._act: Any = None   # the core's Activity (imported by name at run time)
        self._error: str | None = None
        self._initialized = False
        self._time = 0.0
        self._values = [0.0] * 6
        for v in fmu_variables.gait_driver_variables():   # one declaration: hipwear.fmi.variables
            if v.causality == "parameter":
                kind = String if v.type == "String" else Real
                self.register_variable(kind(v.name, causality=Fmi2Causality.parameter,
                                            variability=Fmi2Variability.fixed, description=v.description,
                                            getter=lambda n=v.name: getattr(self, n),
                                            setter=lambda val, n=v.name: self._set(n, val)))
            else:
                k = OUTPUTS.index(v.name)
                self.register_variable(Real(v.name, causality=Fmi2Causality.output,
                                            variability=Fmi2Variability.continuous, description=v.description,
                                            getter=lambda k=k: self._values[k]))

    def _set(self, name, value):
        if self._initialized:
            self.log(f"{name} is a fixed parameter and cannot change after initialization", Fmi2Status.error)
            return
        setattr(self, name, value)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = float(start_time)

    def exit_initialization_mode(self):
        self._initialized = True
        try:
            name = str(self.activity)
            # data from THIS instance's resources (a cached core module may point at a deleted folder)
            folder = Path(self.resources or "") / CORE / "models" / "activities"
            bundled = folder / f"{name}.csv"
            if not bundled.is_file() and not Path(name).suffix:
                names = ", ".join(sorted(p.stem for p in folder.glob("*.csv")))
                raise ValueError(f"activity = {name!r} is invalid: valid is a CSV path or one of {names}")
            act = activity_mod.load_activity(bundled if bundled.is_file() else name)
            if self.side:
                if self.side not in ("left", "right"):
                    raise ValueError(f"side = {self.side!r} is invalid: valid is '', 'left' or 'right'")
                act = act.for_side(self.side)
            scale = float(self.load_scale)
            if not (math.isfinite(scale) and scale > 0):
                raise ValueError(f"load_scale = {scale!r} is invalid: valid is a finite number > 0")
            self._act = act.scaled_load(scale) if scale != 1.0 else act
            self._update(self._time)
        except Exception as exc:
            self._act = None
            self._error = f"GaitDriver initialization failed: {exc}"
            self.log(self._error, Fmi2Status.error)

    def _update(self, t: float) -> None:
        load, omega = self._act.at(t)
        self._values = [float(x) for x in (*load, *omega)]

    def do_step(self, current_time, step_size):
        try:
            if self._act is None:
                self.log(self._error or "GaitDriver is not initialized", Fmi2Status.error)
                return False
            if not (math.isfinite(step_size) and step_size > 0.0):
                self.log(f"communicationStepSize = {step_size!r} s is invalid: valid is a finite number > 0",
                         Fmi2Status.error)
                return False
            self._time = float(current_time) + float(step_size)
            self._update(self._time)
            return True
        except Exception as exc:
            self.log(f"GaitDriver step at t = {current_time!r} s refused: {exc!r}", Fmi2Status.error)
            return False

    def _get_fmu_state(self):
        return {"activity": self.activity, "side": self.side, "load_scale": self.load_scale, "time": self._time,
                "values": list(self._values), "initialized": self._initialized, "error": self._error}

    def _set_fmu_state(self, state):
        self.activity, self.side, self.load_scale = state["activity"], state["side"], state["load_scale"]
        self._initialized, self._error = False, state["error"]
        if state["initialized"]:
            self.exit_initialization_mode()
        self._time, self._values = state["time"], list(state["values"])
