"""HipWear.fmu: the FMI 2.0 co-simulation slave around hipwear's streaming WearAccumulator.

Only the FMI boundary lives here; every piece of the model is the core's. The build copies this
file to a module named `hipwear_fmu_HipWear_v<version>` and the core package to
`hipwear_fmu_core_v<version>` (names no other FMU uses), and puts the core's models/ data in it.

Cycles start at `cycle_start_time` (default 0 s) or at the first step, whichever is later: steps
that end before it are a pre-roll (inputs checked, nothing booked), a step across it is booked from
it on. A one-step pre-roll lets masters that hand values over one step late (fmpy.ssp) deliver the
activity's first sample to the first booked step.

Error handling: nothing here raises. An invalid parameter (found at exit_initialization_mode), a
NaN, infinite or out-of-bound input, a step over the work bound (hipwear.model.limits) or an unknown
name is logged with status fmi2Error (variable, value, valid range) and the step is refused;
nothing already accumulated changes, and the instance goes on once the input is valid again.
hipwear's FMI runtime (runtime/*.c with hipwear.fmi.boundary) turns every call that
logged an error into an fmi2Error return and checks value references, types, what may be set when
and the life cycle before anything reaches this class. Built without a C compiler, the FMU keeps
pythonfmu's binary: refused steps are then fmi2Discard and other failures fmi2Fatal.

State: `_get_fmu_state` gives plain data (parameters, outputs, the accumulator's state; no code,
no pickle: hipwear.io.state_codec writes it); `_set_fmu_state` restores it into an instance with the
same parameters, or into one not yet initialised (which then takes the saved parameters), and
refuses a state of other parameters, naming the first that differs.
"""
from __future__ import annotations

import importlib
import json
import math
import traceback
from pathlib import Path
from typing import Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

CORE = "hipwear"  # replaced by the build with the bundled core's module name
core = importlib.import_module(CORE)
output = importlib.import_module(CORE + ".io.output")
tables = importlib.import_module(CORE + ".io.tables")
citations = importlib.import_module(CORE + ".citations")
parameters = importlib.import_module(CORE + ".model.parameters")
accumulator = importlib.import_module(CORE + ".model.accumulator")
state_codec = importlib.import_module(CORE + ".io.state_codec")
errors = importlib.import_module(CORE + ".errors")
fmu_variables = importlib.import_module(CORE + ".fmi.variables")
limits = importlib.import_module(CORE + ".model.limits")


INPUTS = fmu_variables.INPUT_NAMES
CYCLE = fmu_variables.CYCLE_INPUT
TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}


def check_result_file(path: str) -> None:
    """Only a regular file or a new name in an existing folder is ever written (as the native runtime)."""
    if not path:
        return
    p = Path(path)
    if p.exists() and not p.is_file():
        kind = "a folder" if p.is_dir() else "not a regular file (a device, a pipe or a socket)"
        raise errors.ParameterError("result_file", path, f"a regular file or a new file name (it is {kind})")
    if not p.exists() and not p.parent.is_dir():
        raise errors.ParameterError("result_file", path, f"a file in an existing folder ({p.parent} is "
                                    f"{'not a folder' if p.parent.exists() else 'missing'})")


class HipWear(Fmi2Slave):
    author = "hipwear developers"
    description = ("Polyethylene wear of a soft-on-hard hip replacement (Mattei, Di Puccio & Ciulli, "
                   "Tribol Int 2012): accumulated wear depth and volume from load and angular velocity")
    license = "MIT"
    version = getattr(core, "__version__", "0")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.version = type(self).version   # pythonfmu's __init__ sets None: every state would say 'None'
        self.modelName = "HipWear"
        self._initialized = False
        self._error: str | None = None
        self._acc: Any = None   # the core's WearAccumulator (imported by name at run time)
        self._outputs: dict[str, float] = {}
        for v in fmu_variables.parameters():           # one table: hipwear.fmi.variables
            setattr(self, v.name, v.start)
            self._register(TYPES[v.type](v.name, causality=Fmi2Causality.parameter,
                                         variability=Fmi2Variability.fixed, description=v.description), v.name)
        for v in fmu_variables.gait_inputs():
            setattr(self, v.name, 0.0)
            self.register_variable(Real(v.name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                        start=0.0, description=v.description))
        cyc = fmu_variables.cycle_input()
        self.cycle_index = 0
        self._prev_cycle_index = 0      # cycle_index at the last step (0: before the first cycle)
        self._said_index_ignored = False
        self.register_variable(Integer(cyc.name, causality=Fmi2Causality.input, variability=Fmi2Variability.discrete,
                                       start=0, description=cyc.description))
        for v in fmu_variables.outputs():
            kind, zero = TYPES[v.type], {"Real": 0.0, "Integer": 0, "Boolean": False}[v.type]
            variability = Fmi2Variability.continuous if v.type == "Real" else Fmi2Variability.discrete
            self.register_variable(kind(v.name, causality=Fmi2Causality.output, variability=variability,
                                        description=v.description,
                                        getter=lambda _n=v.name, _z=zero: type(_z)(self._outputs.get(_n, _z))))
        self._fast_inputs = {v.value_reference: v.name for v in self.vars.values()
                             if v.causality == Fmi2Causality.input and isinstance(v, Real)}
        self._fast_outputs = {v.value_reference: v.name for v in self.vars.values()
                              if v.causality == Fmi2Causality.output and isinstance(v, Real)}
        self._said_worn_through = False

    # -------------------------------------------------------------------- registration helpers
    def _register(self, var, name: str) -> None:
        def setter(value, _name=name):
            if self._initialized:
                self._log_error(f"{_name} is a fixed parameter and cannot change after initialization "
                                f"(ignored value {value!r})")
                return
            setattr(self, _name, value)
        var.getter = lambda _name=name: getattr(self, _name)
        var.setter = setter
        self.register_variable(var)

    # fast paths for the per-step calls: pythonfmu's generic set_real/get_real look each variable
    # up and type-check it; these map value references straight to attributes and outputs
    def set_real(self, vrs, values):
        fast = self._fast_inputs
        for vr, value in zip(vrs, values):
            name = fast.get(vr)
            if name is not None:
                setattr(self, name, value)
            else:
                super().set_real([vr], [value])

    def get_real(self, vrs):
        outs, fast = self._outputs, self._fast_outputs
        return [outs.get(fast[vr], 0.0) if vr in fast else super(HipWear, self).get_real([vr])[0] for vr in vrs]

    def _log_error(self, msg: str) -> None:
        self.log(msg, Fmi2Status.error)

    # -------------------------------------------------------------------- FMI life cycle
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        pass   # cycles start at cycle_start_time or at the first step (module docstring)

    def exit_initialization_mode(self):
        self._initialized = True
        try:
            values = {n: getattr(self, n) for n in parameters.names()}
            prm = core.Parameters(**values)
            start = self.cycle_start_time
            if isinstance(start, bool) or not isinstance(start, (int, float)) or not math.isfinite(start):
                raise errors.ParameterError("cycle_start_time", start, "a finite number", "s")
            check_result_file(str(self.result_file or ""))
            # data from THIS instance's resources: a module cached by an earlier instance may
            # point at an extraction folder that its importer has deleted since
            models = Path(self.resources or "") / CORE / "models"
            if not models.is_dir():
                raise FileNotFoundError(f"the FMU's data folder {models} is missing")
            contact = core.make_contact_model(prm, models=models)
            self._acc = core.WearAccumulator(prm, laws=list(core.BUILTIN_LAWS), contact=contact,
                                             cycles_per_period=float(self.cycles_per_period),
                                             geometry_law=str(self.wear_law))
            self._error = None
            self._refresh(self._acc.probe([self.load_x, self.load_y, self.load_z]))
        except Exception as exc:  # every failure is reported, none escapes (see module docstring)
            self._error = f"HipWear initialization failed: {exc}"
            self._acc = None
            self._log_error(self._error)

    def do_step(self, current_time, step_size):
        try:
            if self._acc is None:
                self._log_error(self._error or "HipWear is not initialized")
                return False
            if not (math.isfinite(step_size) and step_size > 0.0):
                self._log_error(f"communicationStepSize = {step_size!r} s is invalid: valid is a finite number > 0")
                return False
            acc = self._acc
            n, period = acc.mesh.size, acc.params.cycle_period
            if limits.step_node_steps(n, step_size, period, acc.field) > limits.MAX_STEP_NODE_STEPS:
                self._log_error(f"communicationStepSize = {step_size!r} s is invalid: valid is "
                                f"(0, {limits.longest_step(n, period, acc.field):.10g}) s (a step may cost at most "
                                f"{limits.MAX_STEP_NODE_STEPS:g} node-steps: {n} nodes times the cycles it spans; "
                                "book more real cycles per simulated cycle with cycles_per_period)")
                return False
            load = [self.load_x, self.load_y, self.load_z]
            omega = [self.omega_x, self.omega_y, self.omega_z]
            t0, t1 = float(current_time), float(current_time) + float(step_size)
            start = float(self.cycle_start_time)
            tol = 1e-9 * self._acc.params.cycle_period
            if t1 <= start + tol:  # pre-roll: checked, not booked
                self._acc.validate_step(float(step_size), load, omega)
                return True
            step = t1 - max(t0, start) if t0 < start - tol else float(step_size)
            new_cycle = self._cycle_mark(current_time)
            if new_cycle is None:
                return False
            seen = len(self._acc.notices)
            self._acc.step(step, load, omega, new_cycle=new_cycle)  # validates; on error nothing changes
            self._said_ignored(current_time)
            self._prev_cycle_index = int(self.cycle_index)
            for notice in self._acc.notices[seen:]:
                self.log(notice, Fmi2Status.warning)
            self._refresh(self._acc.current)
            if self._outputs["worn_through"] and not self._said_worn_through:
                self._said_worn_through = True
                self.log(f"worn through: the wear depth of {self.wear_law} ({self._outputs['wear_depth_max']:.6g} m) "
                         f"has reached the cup thickness ({self._acc.params.cup_thickness:g} m) after "
                         f"{self._acc.cycles_completed} cycles x cycles_per_period {self._acc.cycles_per_period:g}; "
                         "wear beyond it has no physical meaning", Fmi2Status.warning)
            return True
        except Exception as exc:
            msg = str(exc) if isinstance(exc, ValueError) else f"{exc!r}\n{traceback.format_exc()}"
            self._log_error(f"HipWear step at t = {current_time!r} s refused: {msg}")
            return False

    def _cycle_mark(self, t: float) -> bool | None:
        """cycle_mode 'master': True where cycle_index rose by one (a new cycle begins at this step),
        False where it is unchanged, None (refused, logged) otherwise."""
        index, prev = int(self.cycle_index), self._prev_cycle_index
        if self._acc.params.cycle_mode != "master" or index == prev:
            return False
        if index != prev + 1:
            self._log_error(f"HipWear step at t = {t!r} s refused: cycle_index = {index} is invalid: valid is {prev} "
                            f"(the cycle goes on) or {prev + 1} (a new cycle begins at this step; one at most per "
                            "step)")
            return None
        return True

    def _said_ignored(self, t: float) -> None:
        mode = self._acc.params.cycle_mode
        if mode != "master" and int(self.cycle_index) != self._prev_cycle_index and not self._said_index_ignored:
            self._said_index_ignored = True
            how = "at the heel strikes of the load" if mode == "load" else "every cycle_period"
            self.log(f"cycle_index changed to {int(self.cycle_index)} at t = {t:g} s, but cycle_mode = '{mode}' cuts "
                     f"the cycles {how}: the master's cycle starts are ignored; set cycle_mode = 'master' to cut "
                     "cycles at them", Fmi2Status.warning)

    def terminate(self):
        try:
            if self.result_file and self._acc is not None:
                check_result_file(str(self.result_file))   # it may have become a device since
                self.write_result(self.result_file)
        except Exception as exc:
            self._log_error(f"result_file = {self.result_file!r} could not be written: {exc}")

    # -------------------------------------------------------------------- outputs
    def _refresh(self, state) -> None:
        acc = self._acc
        out = self._outputs
        if out.get("cycles_completed", -1) != acc.cycles_completed:  # wear changes only at cycle ends
            for k, law in enumerate(acc.law_names):
                out[f"wear_depth_max_{law}"] = float(acc.wear_depth[k].max())
                out[f"wear_volume_{law}"] = float(acc.wear_depth[k] @ acc.mesh.area)
            out["wear_depth_max"] = out[f"wear_depth_max_{self.wear_law}"]
            out["wear_volume"] = out[f"wear_volume_{self.wear_law}"]
            out["cross_shear_mean"] = acc.cross_shear_mean()
            out["penetration_total"], out["penetration_creep"] = acc.penetration()
        out["contact_pressure_max"] = float(state.p_max)
        out["contact_semi_angle"] = float(state.psi_max)
        out["contact_area"] = float(state.contact_area)
        out["cycles_completed"] = int(acc.cycles_completed)
        out["last_cycle_duration"] = float(acc.last_cycle_duration)
        out["time_in_cycle"] = float(acc.time_in_cycle)
        out["edge_loading"] = bool(state.edge_loading)
        out["worn_through"] = self.wear_law in acc.worn_through()

    def write_result(self, path: str) -> None:
        """Maps CSV (format of hipwear.io.output): accumulated wear depth per law over the booked
        cycles times cycles_per_period; CS, mean pressure and sliding distance of the last cycle."""
        acc = self._acc
        if acc.last_cycle is None:
            self.log(f"result_file: no cycle completed, nothing written to {path}", Fmi2Status.warning)
            return
        cols = output.map_columns(acc.mesh, acc.last_cycle, 1.0, acc.law_names)
        for k, law in enumerate(acc.law_names):
            cols[f"wear_depth_m_{law}"] = acc.wear_depth[k]
        meta = {"kind": "hipwear wear maps written by HipWear.fmu, one row per cup node, SI units",
                "cycles_completed": acc.cycles_completed, "cycles_per_period": acc.cycles_per_period,
                "wear_depth": "accumulated over cycles_completed x cycles_per_period cycles",
                "cross_shear, pressure_mean_pa, sliding_distance_m": "of the last completed cycle",
                "nodes": acc.mesh.size, "parameters": json.dumps(acc.params.to_dict()),
                **citations.header_lines(acc.references())}
        tables.write_table(path, {k: ("", v) for k, v in cols.items()}, meta, units_in_header=False)

    # -------------------------------------------------------------------- FMU state
    #: the dataclasses a saved state may hold (hipwear.io.state_codec rebuilds only these)
    STATE_CLASSES = accumulator.STATE_CLASSES
    _STATE_VARS = tuple(v.name for v in fmu_variables.parameters())   # every parameter, from the one table

    def _get_fmu_state(self):
        return {"vars": {n: getattr(self, n) for n in (*self._STATE_VARS, *INPUTS, CYCLE)},
                "cycle_marks": [self._prev_cycle_index, self._said_index_ignored],
                "initialized": self._initialized, "error": self._error, "outputs": dict(self._outputs),
                "acc": self._acc.get_state() if self._acc is not None else None}

    def _set_fmu_state(self, state):
        """Restore a state of this instance (or, into an instance not yet initialised, of any
        instance of this FMU, whose parameters it then takes). Raises StateMismatchError, before
        changing anything, for a state saved with other parameters, and StateFormatError for a
        state that lacks what this FMU saves."""
        try:
            saved = state["vars"]
            keys = set(saved)
            acc_state = state["acc"]
            initialized, error, outs = state["initialized"], state["error"], state["outputs"]
            prev_index, said_ignored = state["cycle_marks"]
        except (KeyError, TypeError, ValueError) as exc:
            raise errors.StateFormatError(f"the state lacks {exc}") from None
        if isinstance(prev_index, bool) or not isinstance(prev_index, int) or not isinstance(said_ignored, bool):
            raise errors.StateFormatError("the state's cycle marks are not an integer and a flag")
        if keys != {*self._STATE_VARS, *INPUTS, CYCLE}:
            odd = sorted(keys ^ {*self._STATE_VARS, *INPUTS, CYCLE})
            raise errors.StateFormatError(f"the state's variables are not HipWear's: {odd}")
        if self._initialized or self._acc is not None:
            self._check_same_parameters(saved)
        fresh = None
        if acc_state is not None:
            if self._acc is None:
                # not initialised: become the saved instance (its parameters, its model)
                trial = type(self)(instance_name=self.instance_name, resources=self.resources, visible=self.visible)
                for k, v in saved.items():
                    if k != "result_file":
                        setattr(trial, k, v)
                trial._initialized = False
                trial.exit_initialization_mode()
                if trial._acc is None:
                    raise errors.StateMismatchError(f"its parameters do not make a model here: {trial._error}")
                fresh = trial._acc
            target = fresh or self._acc
            target.set_state(acc_state)  # checks names, shapes and types; raises before changing anything
        for k, v in saved.items():
            if k != "result_file":   # a state never chooses a file to write: the instance keeps its own
                setattr(self, k, v)
        if fresh is not None:
            self._acc = fresh
        elif acc_state is None:
            self._acc = None  # saved before initialization: exit_initialization_mode builds the model again
        self._initialized, self._error = bool(initialized), error
        self._outputs = dict(outs)
        self._prev_cycle_index, self._said_index_ignored = prev_index, said_ignored
        if self._acc is not None:   # the outputs follow from the restored model, never from the state's copy
            self._outputs["cycles_completed"] = -1
            self._refresh(self._acc.current)

    def _check_same_parameters(self, saved: dict) -> None:
        """Raise StateMismatchError naming the first parameter (result_file aside) that differs."""
        for name in self._STATE_VARS:
            if name == "result_file":
                continue
            mine, theirs = getattr(self, name), saved[name]
            if mine != theirs and not (isinstance(mine, float) and isinstance(theirs, float)
                                       and math.isnan(mine) and math.isnan(theirs)):
                raise errors.StateMismatchError(
                    f"it was saved with {name} = {theirs!r}, this instance has {name} = {mine!r}; restore it "
                    "into an instance with the same parameters, or into a new one before initialization")

    @classmethod
    def _fmu_state_to_bytes(cls, state) -> bytes:
        return state_codec.encode(state, {"model": cls.__name__, "model_version": str(cls.version)})

    @classmethod
    def _fmu_state_from_bytes(cls, data: bytes):
        header, tree = state_codec.decode(data, cls.STATE_CLASSES)
        if header.get("model") != cls.__name__ or header.get("model_version") != str(cls.version):
            raise errors.StateMismatchError(f"the state is of {header.get('model')} {header.get('model_version')}, "
                                            f"this FMU is {cls.__name__} {cls.version}")
        return tree
