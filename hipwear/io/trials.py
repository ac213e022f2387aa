"""Trial files: a whole walked gait as a CSV in hipwear's table format (hipwear.io.tables).

    time [s], load_x [N], load_y [N], load_z [N], omega_x [rad/s], omega_y [rad/s], omega_z [rad/s], cycle_index [1]

in the pelvis frame, one row per sample; row k is held over [t_k, t_k+1) and the last row only ends the
trial. cycle_index is the cycle each row's step belongs to (0 before the first heel strike, + 1 at each
heel strike): exactly the values a master gives HipWear.fmu's cycle_index input. Metadata: `source`
(required), `side`, `references`, `name`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..citations import parse_keys
from ..errors import ActivityError
from ..model.activity import LOAD_COLUMNS, OMEGA_COLUMNS
from ..model.trial import Trial
from .activities import read_gait_table
from .tables import write_table


def load_trial(path: str | Path) -> Trial:
    """Read a trial CSV (module docstring); ActivityError with one line for anything else."""
    tab, time, load, omega = read_gait_table(path, "trial")
    starts: tuple[float, ...] = ()
    if "cycle_index" in tab.columns:
        index = tab.column("cycle_index", "1", path)[:-1]
        if not np.all(index == np.round(index)) or np.any(index < 0):
            bad = index[(index != np.round(index)) | (index < 0)][0]
            raise ActivityError(f"{path}: column cycle_index holds {bad!r}: valid is whole numbers >= 0")
        step = np.diff(np.concatenate([[0.0], index]))
        if np.any((step != 0) & (step != 1)):
            k = int(np.flatnonzero((step != 0) & (step != 1))[0])
            raise ActivityError(f"{path}: cycle_index goes from {index[k - 1] if k else 0:g} to {index[k]:g} at data "
                                f"row {k + 1}: valid is the same value or one more (one new cycle per row at most)")
        starts = tuple(float(time[k]) for k in np.flatnonzero(step == 1))
    return Trial(tab.meta.get("name", Path(path).stem), time, load, omega, tab.meta.get("side", "left").strip(),
                 starts, tab.meta["source"], parse_keys(tab.meta.get("references", ""), f"{path}: references"),
                 dict(tab.meta))


def save_trial(trial: Trial, path: str | Path, comments: tuple[str, ...] = ()) -> Path:
    """Write a trial CSV (whole or not at all)."""
    meta = {"name": trial.name, "source": trial.source, "side": trial.side}
    if trial.references:
        meta["references"] = ", ".join(trial.references)
    meta.update({k: v for k, v in trial.meta.items() if k not in meta and k != "kind"})
    meta["kind"] = "hipwear trial: row k held over [t_k, t_k+1), the last row ends the trial; cycle_index as the FMU's"
    index = np.append(trial.cycle_index(), trial.cycle_index()[-1])
    cols = {"time": ("s", trial.time)}
    for k, c in enumerate(LOAD_COLUMNS):
        cols[c] = ("N", trial.load[:, k])
    for k, c in enumerate(OMEGA_COLUMNS):
        cols[c] = ("rad/s", trial.omega[:, k])
    cols["cycle_index"] = ("1", index.astype(float))
    write_table(path, cols, meta, comments=comments)
    return Path(path)
