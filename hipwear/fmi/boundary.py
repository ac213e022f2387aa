"""The FMI 2.0 boundary of hipwear's FMUs: what the FMU's C runtime (fmu_src/runtime)
calls, one method per FMI function.

The runtime packs arguments (value references as uint32, Reals as float64, Integers and Booleans as
int32, Strings as raw bytes) and every method answers `(status, payload, logs)`: an FMI status
(0 OK ... 4 Fatal), the values asked for, and the slave's log messages `(status, category, text)`.
Nothing here raises: every refusal is an fmi2Error with a message naming the function, the
variable or value reference, the value and what is valid. fmi2Fatal is never returned.

What this layer checks for every FMU (the slave checks its own physics):
  - value references exist and have the type of the function (fmi2GetReal on a String is refused);
  - what may be set when (FMI 2.0, section 4.2.4): outputs never; fixed parameters only before
    fmi2ExitInitializationMode; nothing after fmi2Terminate;
  - the life cycle: fmi2DoStep only after initialization and before fmi2Terminate, at the
    communication point the previous step ended at (or a restored state's);
  - strings are UTF-8;
  - states are data (hipwear.io.state_codec, no pickle) and belong to this FMU, this hipwear version
    and, once the instance is initialised, its parameters (the slave compares them).

The slave is a pythonfmu Fmi2Slave (so pythonfmu writes the modelDescription); it provides
do_step, the FMI callbacks and `_get_fmu_state` / `_set_fmu_state` giving and taking plain data.
"""
from __future__ import annotations

import importlib
import math
from array import array
from typing import Any

from ..errors import StateFormatError, StateMismatchError
from ..io.state_codec import decode, encode

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4

INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED = "instantiated", "initialization mode", "step mode", "terminated"


class Refused(Exception):
    """A call the boundary refuses (an fmi2Error with this message)."""


def instantiate(module: str, instance_name: str, resources: str, visible: int, logging_on: int):
    """fmi2Instantiate: import the slave module from the FMU's resources and make its instance."""
    try:
        mod = importlib.import_module(module)  # the runtime put `resources` on sys.path
        cls = _slave_class(mod)
        adapter = Boundary(cls, dict(instance_name=instance_name, resources=resources, visible=bool(visible)))
    except Exception as exc:  # noqa: BLE001 - every failure becomes one fmi2Error line
        return ERROR, None, ((ERROR, "logStatusError", f"HipWear: instantiating {module} failed: "
                                                       f"{type(exc).__name__}: {exc}"),)
    return OK, adapter, adapter.take_logs()


def _slave_class(mod) -> type:
    from pythonfmu import Fmi2Slave
    found = [v for v in vars(mod).values()
             if isinstance(v, type) and issubclass(v,
                                                   Fmi2Slave) and v is not Fmi2Slave and v.__module__ == mod.__name__]
    if len(found) != 1:
        raise Refused(f"module {mod.__name__} defines {len(found)} Fmi2Slave classes, expected one")
    return found[0]


class Boundary:
    """One FMU instance: its slave, its life-cycle state and its saved states."""

    def __init__(self, cls: type, kwargs: dict) -> None:
        self._cls = cls
        self._kwargs = kwargs
        self._logs: list[tuple[int, str, str]] = []
        self._states: dict[int, bytes] = {}
        self._next_state = 0
        self._new_slave()

    def _new_slave(self) -> None:
        from pythonfmu import Boolean, Integer, Real, String
        from pythonfmu.enums import Fmi2Causality, Fmi2Variability
        self.slave = self._cls(**self._kwargs)
        self.life = INSTANTIATED
        self.time: float | None = None  # the communication point the next step must start at
        self.start_time = 0.0
        kinds = {Real: "Real", Integer: "Integer", Boolean: "Boolean", String: "String"}
        #: value reference -> (type name, variable name, causality, variability)
        self.vars: dict[int, tuple[str, str, str, str]] = {}
        for vr, v in self.slave.vars.items():
            kind = next(k for cls, k in kinds.items() if isinstance(v, cls))
            self.vars[vr] = (kind, v.name, v.causality.name, v.variability.name)
        self._output, self._fixed = Fmi2Causality.output.name, Fmi2Variability.fixed.name
        self._param = Fmi2Causality.parameter.name
        self.drain()

    # ------------------------------------------------------------------ plumbing
    def drain(self) -> None:
        """Move the slave's queued log messages to this call's answer."""
        queue = getattr(self.slave, "log_queue", None)
        if queue:
            for m in queue:
                st = int(getattr(m.status, "value", m.status))
                self._logs.append((st, str(m.category), str(m.msg)))
            queue.clear()

    def take_logs(self) -> tuple | None:
        self.drain()
        if not self._logs:
            return None
        out = tuple(self._logs)
        self._logs.clear()
        return out

    def _answer(self, fn) -> tuple[int, Any, tuple | None]:
        """Run fn; Refused and any exception become fmi2Error with one line; an error the slave
        logged makes the call fmi2Error too."""
        self.drain()
        seen = len(self._logs)
        try:
            payload = fn()
            self.drain()
            status = ERROR if any(st >= ERROR for st, _, _ in self._logs[seen:]) else OK
        except Refused as exc:
            status, payload = ERROR, None
            self._logs.append((ERROR, "logStatusError", str(exc)))
        except Exception as exc:  # noqa: BLE001 - a slave bug still must not take the host down
            status, payload = ERROR, None
            self._logs.append((ERROR, "logStatusError", f"HipWear: {fn.__qualname__.split('.')[1]} failed: "
                                                    f"{type(exc).__name__}: {exc}"))
        return status, payload, self.take_logs()

    def _var(self, vr: int, kind: str, fn: str) -> tuple[str, str, str, str]:
        v = self.vars.get(vr)
        if v is None:
            raise Refused(f"HipWear: {fn}: valueReference {vr} is not a variable of this FMU "
                          f"(valid: 0 to {len(self.vars) - 1}, see modelDescription.xml)")
        if v[0] != kind:
            raise Refused(f"HipWear: {fn}: valueReference {vr} ({v[1]}) is of type {v[0]}, not {kind}: "
                          f"use fmi2{'Set' if fn.startswith('fmi2Set') else 'Get'}{v[0]}")
        return v

    def _check_settable(self, vrs, kind: str, fn: str) -> None:
        if self.life == TERMINATED:
            raise Refused(f"HipWear: {fn} after fmi2Terminate: nothing can be set (call fmi2Reset to start again)")
        for vr in vrs:
            _, name, causality, variability = self._var(vr, kind, fn)
            if causality == self._output:
                raise Refused(f"HipWear: {fn}: {name} (valueReference {vr}) is an output and cannot be set")
            if causality == self._param and variability == self._fixed and self.life not in (INSTANTIATED,
                                                                                               INITIALIZATION):
                raise Refused(f"HipWear: {fn}: {name} is a fixed parameter: it can be set only before "
                              f"fmi2ExitInitializationMode (it is {self.life} now)")

    # ------------------------------------------------------------------ life cycle
    def setup_experiment(self, tol_defined: int, tol: float, start: float, stop_defined: int, stop: float):
        def run():
            if self.life != INSTANTIATED:
                raise Refused(f"HipWear: fmi2SetupExperiment is allowed only after fmi2Instantiate (it is {self.life})")
            if not math.isfinite(start):
                raise Refused(f"HipWear: fmi2SetupExperiment: startTime = {start!r} s is invalid: "
                              "valid is a finite number")
            if stop_defined and not (math.isfinite(stop) and stop >= start):
                raise Refused(f"HipWear: fmi2SetupExperiment: stopTime = {stop!r} s is invalid: valid is a finite "
                              f"number >= startTime = {start!r} s")
            self.start_time = float(start)
            self.slave.setup_experiment(float(start), float(stop) if stop_defined else None,
                                        float(tol) if tol_defined else None)
        return self._answer(run)

    def enter_initialization_mode(self):
        def run():
            if self.life != INSTANTIATED:
                raise Refused(f"HipWear: fmi2EnterInitializationMode is allowed only after fmi2Instantiate "
                              f"(it is {self.life})")
            self.life = INITIALIZATION
            self.slave.enter_initialization_mode()
        return self._answer(run)

    def exit_initialization_mode(self):
        def run():
            if self.life != INITIALIZATION:
                raise Refused(f"HipWear: fmi2ExitInitializationMode is allowed only in initialization mode "
                              f"(it is {self.life})")
            self.life = STEPPING
            self.time = self.start_time
            self.slave.exit_initialization_mode()
        return self._answer(run)

    def do_step(self, t: float, h: float, no_set_prior: int):
        def run():
            if self.life != STEPPING:
                raise Refused(f"HipWear: fmi2DoStep is allowed only between fmi2ExitInitializationMode and "
                              f"fmi2Terminate (it is {self.life})")
            if not math.isfinite(t):
                raise Refused(f"HipWear: fmi2DoStep: currentCommunicationPoint = {t!r} s is invalid: valid is a "
                              "finite number")
            if not (math.isfinite(h) and h > 0.0):
                raise Refused(f"HipWear: fmi2DoStep: communicationStepSize = {h!r} s is invalid: valid is a finite "
                              "number > 0")
            expected = self.time if self.time is not None else t
            if abs(t - expected) > 1e-9 * max(1.0, abs(expected)) + 1e-6 * h:
                raise Refused(f"HipWear: fmi2DoStep: currentCommunicationPoint = {t!r} s is invalid: valid is "
                              f"{expected!r} s, where the previous step ended (restore a saved FMU state to go back)")
            if self.slave.do_step(float(t), float(h)) is False:
                self.drain()
                if not any(st >= ERROR for st, _, _ in self._logs):
                    raise Refused(f"HipWear: the step at t = {t!r} s was refused")
                return None  # refused with an error logged: fmi2Error, the time stays where it was
            self.time = float(t) + float(h)
        return self._answer(run)

    def terminate(self):
        def run():
            if self.life != STEPPING:
                raise Refused(f"HipWear: fmi2Terminate is allowed only after fmi2ExitInitializationMode "
                              f"(it is {self.life})")
            self.life = TERMINATED
            self.slave.terminate()
        return self._answer(run)

    def reset(self):
        def run():
            self._new_slave()
        return self._answer(run)

    def free_instance(self):
        return OK, None, self.take_logs()

    # ------------------------------------------------------------------ values
    def _get(self, vrb: bytes, kind: str, pack):
        """fmi2Get<kind>: check every reference, read them from the slave, pack the values."""
        def run():
            vrs = array("I", vrb).tolist()
            for vr in vrs:
                self._var(vr, kind, f"fmi2Get{kind}")
            return pack(getattr(self.slave, f"get_{kind.lower()}")(vrs))
        return self._answer(run)

    def _set(self, vrb: bytes, kind: str, values: list):
        """fmi2Set<kind>: check every reference and what may be set now, then set them."""
        def run():
            vrs = array("I", vrb).tolist()
            self._check_settable(vrs, kind, f"fmi2Set{kind}")
            getattr(self.slave, f"set_{kind.lower()}")(vrs, values)
        return self._answer(run)

    def get_real(self, vrb: bytes):
        return self._get(vrb, "Real", lambda v: array("d", v).tobytes())

    def get_integer(self, vrb: bytes):
        return self._get(vrb, "Integer", lambda v: array("i", (int(x) for x in v)).tobytes())

    def get_boolean(self, vrb: bytes):
        return self._get(vrb, "Boolean", lambda v: array("i", (1 if x else 0 for x in v)).tobytes())

    def get_string(self, vrb: bytes):
        return self._get(vrb, "String", lambda v: tuple(str(x).encode("utf-8") for x in v))

    def set_real(self, vrb: bytes, values: bytes):
        return self._set(vrb, "Real", array("d", values).tolist())

    def set_integer(self, vrb: bytes, values: bytes):
        return self._set(vrb, "Integer", array("i", values).tolist())

    def set_boolean(self, vrb: bytes, values: bytes):
        return self._set(vrb, "Boolean", [v != 0 for v in array("i", values)])

    def set_string(self, vrb: bytes, values: tuple):
        def run():
            vrs = array("I", vrb).tolist()
            self._check_settable(vrs, "String", "fmi2SetString")
            texts = []
            for vr, raw in zip(vrs, values):
                name = self.vars[vr][1]
                if raw is None:
                    raise Refused(f"HipWear: fmi2SetString: {name} = NULL is invalid: valid is a UTF-8 string")
                try:
                    texts.append(raw.decode("utf-8"))
                except UnicodeDecodeError as exc:
                    raise Refused(f"HipWear: fmi2SetString: {name} = {raw!r} is invalid: valid is a UTF-8 string "
                                  f"({exc.reason} at byte {exc.start})") from None
            self.slave.set_string(vrs, texts)
        return self._answer(run)

    # ------------------------------------------------------------------ states
    def _header(self) -> dict:
        slave = self.slave
        return {"model": type(slave).__name__, "model_version": str(getattr(slave, "version", "")),
                "module": type(slave).__module__}

    def _snapshot(self) -> bytes:
        tree = {"life": self.life, "time": self.time, "start_time": self.start_time,
                "slave": self.slave._get_fmu_state()}
        return encode(tree, self._header())

    def get_state(self, sid: int):
        def run():
            blob = self._snapshot()
            key = sid if sid in self._states else self._new_id()
            self._states[key] = blob
            return key
        return self._answer(run)

    def _new_id(self) -> int:
        self._next_state += 1
        return self._next_state

    def set_state(self, sid: int):
        def run():
            blob = self._states.get(sid)
            if blob is None:
                raise Refused(f"HipWear: fmi2SetFMUstate: state {sid} is not a state of this instance")
            self._restore(blob)
        return self._answer(run)

    def _restore(self, blob: bytes) -> None:
        try:
            header, tree = decode(blob, getattr(self.slave, "STATE_CLASSES", {}))
            mine = self._header()
            for key in ("model", "model_version"):
                if header.get(key) != mine[key]:
                    raise StateMismatchError(f"the state is of {key} {header.get(key)!r}, this FMU is {mine[key]!r}")
            if tree.get("life") not in (INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED):
                raise StateFormatError(f"bad life-cycle state {tree.get('life')!r}")
            self.slave._set_fmu_state(tree["slave"])  # checks the parameters; raises before any change
        except (StateFormatError, StateMismatchError) as exc:
            raise Refused(f"HipWear: the FMU state is refused: {exc}") from None
        self.life = tree["life"]
        self.time = tree["time"]
        self.start_time = tree["start_time"]

    def free_state(self, sid: int):
        self._states.pop(sid, None)
        return OK, None, self.take_logs()

    def serialize_state(self, sid: int):
        def run():
            blob = self._states.get(sid)
            if blob is None:
                raise Refused(f"HipWear: fmi2SerializeFMUstate: state {sid} is not a state of this instance")
            return blob
        return self._answer(run)

    def deserialize_state(self, data: bytes):
        def run():
            try:
                header, _ = decode(data, getattr(self.slave, "STATE_CLASSES", {}))
            except StateFormatError as exc:
                raise Refused(f"HipWear: fmi2DeSerializeFMUstate: {exc}") from None
            mine = self._header()
            for field in ("model", "model_version"):
                if header.get(field) != mine[field]:
                    raise Refused(f"HipWear: fmi2DeSerializeFMUstate: the state is of {field} "
                                  f"{header.get(field)!r}, this FMU is {mine[field]!r}")
            key = self._new_id()
            self._states[key] = bytes(data)
            return key
        return self._answer(run)
