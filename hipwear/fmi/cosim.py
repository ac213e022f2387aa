"""Running HipWear.fmu from Python with fmpy: the activity as an input signal, parameters by
their core names, and the outputs at every communication point.

fmpy interpolates inputs linearly between the signal's samples and sets them at each
communication point; the FMU holds them over the step (zero-order hold). With the step equal to
the activity's sample spacing, the inputs at the communication points are the samples
themselves, which is what `simulate` feeds the accumulator.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ..model.activity import Activity
from ..errors import FMURunError
from .variables import CYCLE_INPUT, INPUT_NAMES, OUTPUT_NAMES
from ..model.parameters import Parameters
from ..model.sums import weighted_sum


#: the most rows an input signal may have (fmpy's input, `hipwear fmu-input`'s file): about 300 MB of
#: CSV, far past any co-simulation worth playing row by row (book real cycles with cycles_per_period)
MAX_SIGNAL_ROWS = 2_000_000


def input_signal(activity: Activity, cycles: int, steps_per_cycle: int | None = None,
                 cycle_marks: bool = False) -> np.ndarray:
    """fmpy input: structured array with 'time', the six inputs and cycle_index over `cycles` periods,
    with a closing sample at the end so interpolation is defined up to the stop time. cycle_index is 0
    throughout (the clock of cycle_mode 'period' cuts the cycles), or with cycle_marks the number of
    the cycle each sample belongs to, 1, 2, ... (for cycle_mode 'master'). Bounded before any work: at
    most MAX_SIGNAL_ROWS rows."""
    from ..errors import ParameterError
    n_steps = activity.size if steps_per_cycle is None else steps_per_cycle
    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) or cycles < 1:
        raise ParameterError("cycles", cycles, "an integer >= 1")
    if cycles * n_steps + 1 > MAX_SIGNAL_ROWS:
        raise ParameterError("cycles", cycles, f"at most {(MAX_SIGNAL_ROWS - 1) // n_steps} cycles of {n_steps} steps "
                             f"(at most {MAX_SIGNAL_ROWS:g} rows); book real cycles with cycles_per_period instead of "
                             "playing them")
    t, load, omega = activity.samples(steps_per_cycle)
    t = t - t[0]
    n = len(t)
    times = np.concatenate([t + k * activity.period for k in range(cycles)] + [[cycles * activity.period]])
    values = np.hstack([load, omega])
    values = np.vstack([values] * cycles + [values[:1]])
    sig = np.zeros(n * cycles + 1, dtype=[("time", float)] + [(c, float) for c in INPUT_NAMES] + [(CYCLE_INPUT, int)])
    sig["time"] = times
    for k, c in enumerate(INPUT_NAMES):
        sig[c] = values[:, k]
    if cycle_marks:
        sig[CYCLE_INPUT] = np.minimum(np.arange(n * cycles + 1) // n + 1, cycles)
    return sig


def write_input_csv(activity: Activity, path: str | Path, cycles: int = 1, steps_per_cycle: int | None = None) -> Path:
    """The activity as fmpy's input file (`fmpy simulate HipWear.fmu --input-file F`): a header
    `time,load_x,...,omega_z,cycle_index` and one row per sample over `cycles` periods, with a closing row, SI
    (cycle_index 0: the clock of cycle_mode "period" cuts the cycles).
    Mirror the activity to the FMU's side first (activity.for_side) if it is for the other hip."""
    from ..io.files import atomic_write
    sig = input_signal(activity, cycles, steps_per_cycle)
    p = Path(path)
    with atomic_write(p) as tmp:
        with tmp.open("w", encoding="utf-8", newline="") as fh:
            fh.write(",".join(sig.dtype.names or ()) + "\n")
            for row in sig:
                fh.write(",".join(repr(float(x)) for x in tuple(row)[:-1]) + f",{int(row[-1])}\n")
    return p


def start_values(params: Parameters | None = None, **extra) -> dict:
    """FMU start values for every core parameter (names are the FMU's), plus extra FMU parameters."""
    out = dict((params or Parameters()).to_dict())
    out.update(extra)
    return out


def run_fmu(fmu: str | Path, activity: Activity, params: Parameters | None = None, *, cycles: int = 1,
            steps_per_cycle: int | None = None, cycles_per_period: float = 1.0, wear_law: str = "liu_cross_shear",
            result_file: str = "", outputs: Sequence[str] | None = None, messages: list | None = None,
            cycle_mode: str = "period"):
    """simulate_fmu over `cycles` periods of the activity; returns fmpy's structured result.

    cycle_mode "period": the FMU's clock cuts the cycles (cycle_index 0). "master": the master marks
    them, as a gait model does at heel strikes: cycle_index 1, 2, ... from t = 0, and one step into
    the cycle after the last, so that the last is closed and booked (that step is not booked).

    The FMU's log is captured with logging on; a failed FMI call, any message with status
    fmi2Error or worse, or a run that stops before its end raises FMURunError with those messages.
    `messages`, if given, receives every (status, text)."""
    from fmpy import simulate_fmu
    log: list = [] if messages is None else messages

    def logger(component, instance, status, category, message):
        log.append((int(status), message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)))
    from ..errors import ParameterError
    if cycle_mode not in ("period", "master"):
        raise ParameterError("cycle_mode", cycle_mode, "'period' (the FMU's clock) or 'master' (cycle_index)")
    params = (params or Parameters()).replace(cycle_period=activity.period, cycle_mode=cycle_mode)
    act = activity.for_side(params.side)
    if cycle_mode == "master":
        n = act.size if steps_per_cycle is None else steps_per_cycle
        sig = input_signal(act, cycles + 1, steps_per_cycle, cycle_marks=True)[:cycles * n + 2]
        stop = float(sig["time"][-1])
    else:
        sig = input_signal(act, cycles, steps_per_cycle)
        stop = cycles * act.period
    dt = float(sig["time"][1] - sig["time"][0])
    names = list(outputs) if outputs is not None else list(OUTPUT_NAMES)
    from fmpy.fmi1 import FMICallException
    try:
        res = simulate_fmu(str(fmu), start_time=0.0, stop_time=stop, step_size=dt, output_interval=dt,
                           input=sig, output=names, debug_logging=True, logger=logger,
                           start_values=start_values(params, cycles_per_period=cycles_per_period, wear_law=wear_law,
                                                     result_file=result_file))
    except FMICallException as exc:
        raise FMURunError(f"{Path(fmu).name}: {exc} " + "; ".join(m for st, m in log if st >= 3)) from None
    errors = [m for st, m in log if st >= 3]
    if errors or res["time"][-1] < stop - 1e-9 * stop:
        raise FMURunError(f"{Path(fmu).name} stopped at t = {res['time'][-1]:g} s of {stop:g} s: "
                          + ("; ".join(errors) if errors else "no message"))
    return res


def run_fmu_mix(fmu: str | Path, mix, params: Parameters | None = None, *, years: float = 1.0,
                cycle_mode: str = "period") -> dict:
    """A year's (`years`') wear of a mix through HipWear.fmu with its existing variables: one run per
    activity, one played cycle standing for that activity's count (cycles_per_period), its maps
    written to a result_file, and the maps summed. Returns {law: {"wear_volume_m3", "wear_depth_max_m"}}
    and the per-activity volumes; equals hipwear.studies.mix.simulate_mix (tested). cycle_mode "master":
    the cycle is marked by the master's cycle_index, as a gait model in the loop marks its heel strikes
    (run_fmu). A master that plays the activities itself does the same: set cycles_per_period to the
    count, add the wear outputs."""
    import tempfile

    from ..io.activities import load_activity
    from ..io.output import read_maps_table
    params = params or Parameters()
    total: dict[str, np.ndarray] = {}
    area = None
    per_activity = {}
    with tempfile.TemporaryDirectory(prefix="hipwear_mix_") as tmp:
        for k, (name, events) in enumerate(mix.events.items()):
            act = load_activity(name)
            maps = Path(tmp) / f"maps{k}.csv"
            res = run_fmu(fmu, act, params, cycles=1, cycles_per_period=float(events) * years, result_file=str(maps),
                          cycle_mode=cycle_mode)
            tab = read_maps_table(maps)
            area = tab.columns["area_m2"]
            per_activity[name] = {law: float(res[f"wear_volume_{law}"][-1]) for law in _map_laws(tab)}
            for law in _map_laws(tab):
                total[law] = total.get(law, 0.0) + tab.columns[f"wear_depth_m_{law}"]
    assert area is not None
    return {"laws": {law: {"wear_volume_m3": weighted_sum(d, area), "wear_depth_max_m": float(d.max())}
                     for law, d in total.items()}, "per_activity_volume_m3": per_activity}


def _map_laws(tab) -> list[str]:
    """The laws of a maps table (its wear_depth_m_<law> columns)."""
    return [k[len("wear_depth_m_"):] for k in tab.columns if k.startswith("wear_depth_m_")]
