"""Activities: load and angular velocity over one cycle, the boundary conditions of a run (docs/model.md, section 5).

An activity file (models/activities/*.csv, format of `hipwear.io.tables`) has the columns

    time [s], load_x [N], load_y [N], load_z [N], omega_x [rad/s], omega_y [rad/s], omega_z [rad/s]

in the pelvis frame of `hipwear.model.frames` (x anterior, y left, z superior): the load pressing the
head into the cup, and the head's angular velocity relative to the cup. Metadata lines give the
`source` (required, free text), the `side` the data are for (left or right; default left) and
optionally `period_s` and `references` (comma-separated keys of hipwear.citations).

The cycle period follows from the file as follows:
1. a `period_s` metadata line wins; samples must then span less than one period;
2. otherwise, if the last row equals the first (a closing sample, all six channels within 1e-9
   relative), the period is t_last - t_first and the closing row is dropped;
3. otherwise the samples must be uniform (to 1e-6 relative) and the period is n dt: the file is
   one period sampled without its closing sample.
Between samples the inputs are linearly interpolated, periodically.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ..citations import check_keys
from ..errors import ActivityError, ParameterError
from .frames import mirror_axial_vectors, mirror_vectors

LOAD_COLUMNS = ("load_x", "load_y", "load_z")
#: most equal steps a cycle may be cut into: a time step of 10 us for a 1 s cycle, far finer than the
#: step convergence needs (0.3 % at 10 ms), and a bounded run time (about 30 s a cycle at 2 deg)
MAX_STEPS_PER_CYCLE = 100_000
OMEGA_COLUMNS = ("omega_x", "omega_y", "omega_z")


@dataclass(frozen=True)
class Activity:
    """One cycle of boundary conditions (SI).

    Attributes:
        name: short name.
        time: (n,) sample times within one period, increasing [s].
        load: (n, 3) load on the head pressing it into the cup [N].
        omega: (n, 3) angular velocity of the head relative to the cup [rad/s].
        period: cycle period T [s].
        side: the hip the data are for ('left' or 'right').
        source: where the numbers come from, in words (measured, constructed, imported; from what).
        references: keys in hipwear.citations of the works the numbers come from.
        meta: further metadata of the file.
    """

    name: str
    time: NDArray[np.float64]
    load: NDArray[np.float64]
    omega: NDArray[np.float64]
    period: float
    side: str = "left"
    source: str = ""
    meta: dict = field(default_factory=dict)
    references: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "references", check_keys(self.references, f"activity {self.name!r}"))
        t = np.asarray(self.time, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ActivityError(f"activity {self.name!r}: needs at least 2 samples")
        for label, arr in (("load", self.load), ("omega", self.omega)):
            if np.shape(arr) != (t.size, 3):
                raise ActivityError(f"activity {self.name!r}: {label} has shape {np.shape(arr)}, "
                                    f"expected ({t.size}, 3)")
            if not np.all(np.isfinite(arr)):
                raise ActivityError(f"activity {self.name!r}: {label} has NaN or infinite values")
        if not np.all(np.diff(t) > 0):
            k = int(np.argmin(np.diff(t)))
            raise ActivityError(f"activity {self.name!r}: time is not increasing at sample {k + 1} "
                                f"({t[k]:g} s then {t[k + 1]:g} s)")
        if not (math.isfinite(self.period) and self.period > 0) or t[-1] - t[0] >= self.period * (1 - 1e-12):
            raise ActivityError(f"activity {self.name!r}: period = {self.period!r} s is invalid: valid is "
                                f"> the samples' span {t[-1] - t[0]:g} s")
        if self.side not in ("left", "right"):
            raise ActivityError(f"activity {self.name!r}: side = {self.side!r} is invalid: valid is 'left' or 'right'")

    def check_runnable(self) -> None:
        """Refuse (ActivityError, one line) what a run would refuse or what no hip does: a load or an
        angular velocity beyond the step bounds (hipwear.model.limits), a period outside
        [MIN_ACTIVITY_PERIOD, the cycle_period bound]. Every activity written goes through it, so that
        nothing is written that `run` later refuses."""
        from .limits import MAX_CYCLE_DURATION, MAX_LOAD, MAX_OMEGA, MIN_ACTIVITY_PERIOD
        for label, arr, bound, unit, why in (("load", self.load, MAX_LOAD, "N", "above any hip contact force "
                                              "measured in vivo: N given for kN, or a force not on the hip?"),
                                             ("omega", self.omega, MAX_OMEGA, "rad/s", "above any hip motion: deg/s "
                                              "given for rad/s, or degrees read as radians?")):
            size = np.linalg.norm(np.asarray(arr, float), axis=1)
            k = int(np.argmax(size))
            if size[k] > bound:
                raise ActivityError(f"activity {self.name!r}: |{label}| = {size[k]:.6g} {unit} at t = "
                                    f"{float(self.time[k]):g} s is invalid: valid is at most {bound:g} {unit} ({why})")
        if not MIN_ACTIVITY_PERIOD <= self.period <= MAX_CYCLE_DURATION:
            raise ActivityError(f"activity {self.name!r}: period = {self.period!r} s is invalid: valid is "
                                f"[{MIN_ACTIVITY_PERIOD:g}, {MAX_CYCLE_DURATION:g}] s (a cycle of a hip's motion; "
                                "ms given for s?)")

    @property
    def size(self) -> int:
        return int(np.asarray(self.time).size)

    def at(self, t: NDArray | float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Load [N] and omega [rad/s] at times t, linear between samples, periodic."""
        tt = np.asarray(self.time)
        ext_t = np.append(tt, tt[0] + self.period)
        ext_l = np.vstack([self.load, self.load[:1]])
        ext_w = np.vstack([self.omega, self.omega[:1]])
        x = tt[0] + np.mod(np.asarray(t, dtype=float) - tt[0], self.period)
        load = np.stack([np.interp(x, ext_t, ext_l[:, k]) for k in range(3)], axis=-1)
        omega = np.stack([np.interp(x, ext_t, ext_w[:, k]) for k in range(3)], axis=-1)
        return load, omega

    def samples(self, steps: int | None = None) -> tuple[NDArray, NDArray, NDArray]:
        """Inputs at the start of each of `steps` equal steps of one cycle (default: the file's
        own samples when they are uniform). Returns (times [s], loads [N], omegas [rad/s])."""
        if steps is None and self.is_uniform():
            return np.asarray(self.time, float), np.asarray(self.load, float), np.asarray(self.omega, float)
        if steps is not None and (isinstance(steps, bool) or not float(steps).is_integer()
                                  or not 2 <= steps <= MAX_STEPS_PER_CYCLE):
            raise ParameterError("steps_per_cycle", steps, f"an integer in [2, {MAX_STEPS_PER_CYCLE}] (100 steps "
                                 "converge to 0.3 %; more only costs time)")
        n = int(steps if steps is not None else max(self.size, 100))
        t = self.time[0] + self.period * np.arange(n) / n
        load, omega = self.at(t)
        return t, load, omega

    def is_uniform(self) -> bool:
        dt = np.diff(np.append(self.time, self.time[0] + self.period))
        return bool(np.allclose(dt, dt[0], rtol=1e-6, atol=0.0))

    # transformations used by the studies ------------------------------------------------
    def mirrored(self) -> "Activity":
        """The same activity for the other hip (mirror through the sagittal plane)."""
        other = "right" if self.side == "left" else "left"
        return replace(self, load=mirror_vectors(self.load), omega=mirror_axial_vectors(self.omega), side=other,
                       name=f"{self.name} (mirrored to {other})")

    def for_side(self, side: str) -> "Activity":
        return self if side == self.side else self.mirrored()

    def scaled_load(self, factor: float, label: str | None = None) -> "Activity":
        return replace(self, load=np.asarray(self.load) * factor, name=label or f"{self.name} x{factor:g} load")

    def with_components(self, load: tuple[bool, bool, bool] = (True, True, True),
                        omega: tuple[bool, bool, bool] = (True, True, True), label: str | None = None) -> "Activity":
        """Keep only the chosen global components of load and angular velocity."""
        return replace(self, load=np.asarray(self.load) * np.asarray(load, float),
                       omega=np.asarray(self.omega) * np.asarray(omega, float), name=label or self.name)
