"""Activity files: read and write the CSV of an activity (format and period rules in
hipwear.model.activity's docstring; columns in hipwear.io.tables' format)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..citations import parse_keys
from ..errors import ActivityError
from ..model.activity import LOAD_COLUMNS, OMEGA_COLUMNS, Activity
from .data import activity_path, shipped_activities
from .tables import read_table, write_table


#: shipped activities renamed, to their new names (an old name is refused with the reason, never run)
RENAMED = {"bergmann-walking": "invivo-walk-surrogate"}
RENAMED_WHY = {"bergmann-walking": "it is a surrogate built from the OpenSim gait2392 walk at Bergmann 2001's "
                                   "in-vivo peak level, not Bergmann's measured time course"}


def load_activity(name_or_path: str | Path) -> Activity:
    """Read a shipped activity by name (e.g. 'iso14242-1') or any activity CSV by path."""
    s = str(name_or_path)
    path = Path(s)
    if not path.suffix and not path.exists():
        path = activity_path(s)
        if s in RENAMED:
            raise ActivityError(f"activity = {s!r} was renamed {RENAMED[s]!r}: {RENAMED_WHY[s]}")
        if not path.exists():
            raise ActivityError(f"activity = {s!r} is invalid: valid is a CSV path or one of "
                                + ", ".join(shipped_activities()))
    tab, time, load, omega = read_gait_table(path, "activity")
    if time.size < 2:
        raise ActivityError(f"{path}: needs at least 2 samples")
    if not np.all(np.diff(time) > 0):
        k = int(np.argmin(np.diff(time)))
        raise ActivityError(f"{path}: time is not increasing at data row {k + 2} "
                            f"({time[k]:g} s then {time[k + 1]:g} s)")
    if "period_s" in tab.meta:
        try:
            period = float(tab.meta["period_s"])
        except ValueError:
            raise ActivityError(f"{path}: period_s = {tab.meta['period_s']!r} is not a number") from None
    else:
        first = np.concatenate([load[0], omega[0]])
        last = np.concatenate([load[-1], omega[-1]])
        scale = max(np.max(np.abs(load)), 1.0), max(np.max(np.abs(omega)), 1e-12)
        closing = np.all(np.abs(first[:3] - last[:3]) <= 1e-9 * scale[0]) and \
            np.all(np.abs(first[3:] - last[3:]) <= 1e-9 * scale[1])
        if closing and time.size > 2:
            period = float(time[-1] - time[0])
            time, load, omega = time[:-1], load[:-1], omega[:-1]
        else:
            dt = np.diff(time)
            if not np.allclose(dt, dt[0], rtol=1e-6, atol=0.0):
                raise ActivityError(f"{path}: samples are not uniform and the file has neither a closing sample "
                                    "equal to the first nor a '# period_s: ...' line, so its period is unknown")
            period = float(time.size * dt[0])
    return Activity(name=tab.meta.get("name", path.stem), time=time, load=load, omega=omega, period=period,
                    side=tab.meta.get("side", "left").strip(), source=tab.meta["source"], meta=tab.meta,
                    references=parse_keys(tab.meta.get("references", ""), f"{path}: references"))


def read_gait_table(path: str | Path, what: str) -> tuple:
    """(table, time [s], load [N], omega [rad/s]) of a gait CSV (an activity or a trial), its columns
    checked for their SI units and its source required."""
    tab = read_table(path, ActivityError)
    time = tab.column("time", "s", path)
    load = np.column_stack([tab.column(c, "N", path) for c in LOAD_COLUMNS])
    omega = np.column_stack([tab.column(c, "rad/s", path) for c in OMEGA_COLUMNS])
    if "source" not in tab.meta:
        raise ActivityError(f"{path}: no '# source: ...' line; every {what} must say where its numbers come from")
    return tab, time, load, omega


def save_activity(activity: Activity, path: str | Path, comments: tuple[str, ...] = ()) -> Path:
    """Write an activity CSV (without closing sample, with period_s, source and side), whole or not at
    all, after the checks a run makes (Activity.check_runnable): nothing is written that `run` refuses."""
    activity.check_runnable()
    meta = {"name": activity.name, "source": activity.source, "side": activity.side,
            "period_s": repr(float(activity.period))}
    if activity.references:
        meta["references"] = ", ".join(activity.references)
    meta.update({k: v for k, v in activity.meta.items() if k not in meta})
    cols = {"time": ("s", activity.time)}
    for k, c in enumerate(LOAD_COLUMNS):
        cols[c] = ("N", activity.load[:, k])
    for k, c in enumerate(OMEGA_COLUMNS):
        cols[c] = ("rad/s", activity.omega[:, k])
    return write_table(path, cols, meta, comments)
