"""Where the in-vivo load points: measured patients' walking peaks beside an activity's (issue 25).

The measured reference is models/reference/orthoload-walking-peaks.csv: 10 patients with
instrumented hips (OrthoLoad, Bergmann et al. 2016), the force at the walking peak as extracted by
RWTHmediTEC/HipJointForceModel (mean over +-2.5 % of the cycle around the first peak of the
resultant reaching 75 % of the cycle's maximum, prominence 10 %BW), in OrthoLoad's femur-fixed frame
of a right hip: x lateral, y anterior, z superior, the force acting on the femoral head.

An activity's load is in hipwear's pelvis frame (docs/model.md, section 3) and presses the head into
the cup. To compare it in the same frame, `hipwear.io.loads.load_to_femur` turns it into the force
on the head and rotates it into the femur with the hip angles of the same samples (the gait2392
femur frame, parallel to the pelvis at zero angles, with its lateral axis positive for either side,
so a left hip is mirrored to a right one as OrthoLoad does). The gait2392 femur frame and
OrthoLoad's are both femur-fixed with their vertical axis near the shaft; taking them as one is an
approximation, not a registration of the two.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import ActivityError
from ..io.loads import load_to_femur

#: the peak-window rule of RWTHmediTEC/HipJointForceModel's createOrthoLoadForceData.m (Walking)
PEAK_HEIGHT_OF_MAX = 0.75
PEAK_PROMINENCE_BW = 0.10
PEAK_HALF_WINDOW = 0.025


@dataclass(frozen=True)
class MeasuredPeaks:
    """The measured patients' peak forces: unit vectors (lateral, anterior, superior) of the force on
    the femoral head in OrthoLoad's right-femur frame, one row a patient."""
    patients: tuple[str, ...]
    body_weight: NDArray[np.float64]   # [N]
    force_bw: NDArray[np.float64]      # (n, 3) [fraction of body weight]
    references: tuple[str, ...]

    @property
    def shares(self) -> NDArray[np.float64]:
        return self.force_bw / np.linalg.norm(self.force_bw, axis=1, keepdims=True)


def reference_path() -> Path:
    from ..io.data import models_dir
    return models_dir() / "reference" / "orthoload-walking-peaks.csv"


def measured_peaks(path: Path | None = None) -> MeasuredPeaks:
    """Read the measured walking peaks (shipped reference, module docstring)."""
    from ..citations import parse_keys
    from ..io.tables import read_table
    p = path or reference_path()
    t = read_table(p, error=ActivityError)
    force = np.column_stack([t.column(c, "%BW", p) for c in ("F_lateral", "F_anterior", "F_superior")]) / 100.0
    patients = tuple(f"H{int(k)}{'R' if r else 'L'}" for k, r in zip(t.column("patient", "-", p),
                                                                      t.column("right_hip", "-", p)))
    return MeasuredPeaks(patients, t.column("body_weight", "N", p), force,
                         parse_keys(t.meta.get("references", ""), str(p)))


def peak_window(resultant: NDArray, body_weight: float) -> tuple[int, NDArray[np.intp]]:
    """The sample of the first peak of the resultant reaching 75 % of its maximum (prominence
    10 % of body weight) and the samples of the +-2.5 % window around it (periodic), as RWTH's rule."""
    from scipy.signal import find_peaks
    f = np.asarray(resultant, dtype=float)
    n = f.size
    peaks, _ = find_peaks(f, height=PEAK_HEIGHT_OF_MAX * f.max(), prominence=PEAK_PROMINENCE_BW * body_weight)
    if peaks.size == 0:
        raise ActivityError("the resultant load has no peak reaching 75 % of its maximum")
    r = int(round(PEAK_HALF_WINDOW * n))
    return int(peaks[0]), np.arange(peaks[0] - r + 1, peaks[0] + r + 1) % n


def main_peaks(resultant: NDArray, count: int = 2) -> NDArray[np.intp]:
    """The `count` most prominent local maxima of the resultant, in time order (a walk's two humps);
    prominence at least 5 % of the maximum, hipwear's choice to pass over ripples (not literature)."""
    from scipy.signal import find_peaks
    f = np.asarray(resultant, dtype=float)
    peaks, props = find_peaks(f, prominence=0.05 * f.max())
    return np.sort(peaks[np.argsort(props["prominences"])[::-1][:count]])


@dataclass(frozen=True)
class SurrogatePeaks:
    """An activity's force on the head in the femur frame: at its two peaks (percent of the cycle,
    |F| / body weight, unit vector) and at RWTH's peak window (percent, unit vector of the mean)."""
    body_weight: float
    peaks: list[tuple[float, float, NDArray[np.float64]]]
    window: tuple[float, NDArray[np.float64]]


def surrogate_peaks(body_weight: float | None = None) -> SurrogatePeaks:
    """invivo-walk-surrogate's force on the head at its two peaks and at RWTH's peak window, in the femur
    frame.
    The hip angles are those of the shipped OpenSim trial the surrogate is built from."""
    from ..io.activities import load_activity
    from ..io.data import models_dir
    from ..io.opensim import hip_angles, read_storage
    from ..io.reference_cycles import INVIVO_WALK_SURROGATE_BODY_WEIGHT, invivo_walk_surrogate
    bw = INVIVO_WALK_SURROGATE_BODY_WEIGHT if body_weight is None else float(body_weight)
    act = invivo_walk_surrogate(bw)
    t0, t1 = map(float, load_activity("opensim-gait2392-walk").meta["cycle_s"].split())  # the trial's cycle
    coo = read_storage(models_dir() / "opensim" / "gait2392-walk" / "subject01_walk1_Kinematics.sto")
    q = hip_angles(coo, act.side, (t0, t1), len(act.time))
    f = load_to_femur(act.load, q, act.side)
    res = np.linalg.norm(f, axis=1)
    unit = f / res[:, None]
    k, window = peak_window(res, bw)
    mean = f[window].mean(axis=0)
    return SurrogatePeaks(bw, [(100.0 * i / res.size, float(res[i] / bw), unit[i]) for i in main_peaks(res)],
                          (100.0 * k / res.size, mean / np.linalg.norm(mean)))


def direction_table() -> str:
    """The generated table of docs/validation.md: measured shares against the surrogate's."""
    m = measured_peaks()
    s = m.shares
    sur = surrogate_peaks()
    lines = ["| load direction (force on the head, femur frame) | lateral | anterior | superior | \\|F\\| / BW |",
             "|---|---|---|---|---|",
             f"| measured, {len(m.patients)} patients, RWTH peak window: range | "
             + " | ".join(f"{s[:, c].min():+.2f} to {s[:, c].max():+.2f}" for c in range(3))
             + f" | {np.linalg.norm(m.force_bw, axis=1).min():.2f} to {np.linalg.norm(m.force_bw, axis=1).max():.2f} |",
             "| measured: mean | " + " | ".join(f"{v:+.2f}" for v in s.mean(axis=0))
             + f" | {np.linalg.norm(m.force_bw, axis=1).mean():.2f} |"]
    for pct, level, u in sur.peaks:
        inside = all(s[:, c].min() <= u[c] <= s[:, c].max() for c in range(3))
        lines.append(f"| `invivo-walk-surrogate` peak at {pct:.0f} % of the cycle ({'inside' if inside else 'outside'} "
                     f"the measured range) | " + " | ".join(f"{v:+.2f}" for v in u) + f" | {level:.2f} |")
    pct, u = sur.window
    inside = all(s[:, c].min() <= u[c] <= s[:, c].max() for c in range(3))
    where = "inside" if inside else "outside"
    lines.append(f"| `invivo-walk-surrogate`, RWTH peak window (picks {pct:.0f} %; {where}) | "
                 + " | ".join(f"{v:+.2f}" for v in u) + " | |")
    return "\n".join(lines)
