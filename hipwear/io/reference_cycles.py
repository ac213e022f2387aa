"""The shipped constructed cycles: the hip simulators' from published figures, and the in-vivo
walking cycle scaled to Bergmann's measured peak (none of them is a measured time course).

`python -m hipwear.io.reference_cycles` rewrites models/activities/iso14242-1.csv, prosim.csv and
invivo-walk-surrogate.csv; a test checks that the shipped files equal what this module builds.

Angles are turned into the head's angular velocity relative to the cup with
`kinematics.angular_velocity_from_angles`, for a LEFT hip in the pelvis frame (x anterior,
y left, z superior), as three body-fixed rotations in the order of the gait2392 hip joint:
flexion (+) about -y, then abduction (+) about the new x, then internal rotation (+) about the
new -z (the femur's long axis, pointing down the leg it is -z at zero angles).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..model.activity import Activity
from .activities import load_activity, save_activity
from ..errors import ParameterError
from ..model.kinematics import angular_velocity_from_angles

LEFT_HIP_AXES = ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0))

#: Twin-peak (Paul-type) axial load knots as (cycle fraction, kN): 0.3 kN at heel strike and
#: through swing (62 % to 100 %), 3.0 kN peaks at 13 % and 50 %, 1.5 kN mid-stance trough. Read
#: from the load curve of ISO 14242-1 (figure) and the Paul curve; approximate, not tabulated data.
TWIN_PEAK_KNOTS = ((0.0, 0.3), (0.13, 3.0), (0.32, 1.5), (0.50, 3.0), (0.62, 0.3), (1.0, 0.3))


def twin_peak_load(s: np.ndarray, knots=TWIN_PEAK_KNOTS) -> np.ndarray:
    """Axial load [N] at cycle fractions s in [0, 1): monotone cubic (PCHIP) through the knots,
    so the peaks are exactly the knot values."""
    x, y = np.array(knots).T
    return 1e3 * PchipInterpolator(x, y)(np.mod(s, 1.0))


def _activity(name, s, period, load_z, angles_deg, source, notes, references) -> Activity:
    t = s * period
    omega = angular_velocity_from_angles(t, np.radians(angles_deg), LEFT_HIP_AXES, periodic=True)
    load = np.column_stack([np.zeros_like(t), np.zeros_like(t), load_z])
    return Activity(name=name, time=t, load=load, omega=omega, period=period, side="left", source=source,
                    meta={"construction": notes}, references=references)


def iso14242_1(steps: int = 100, period: float = 1.0) -> Activity:
    """ISO 14242-1 walking cycle, constructed from the standard's published figures:
    flexion-extension +25/-18 deg, abduction-adduction +7/-4 deg, internal-external rotation
    +2/-10 deg (smooth sinusoids with the figure's approximate phases), twin-peak axial load of
    3 kN maximum and 0.3 kN in swing, 1 Hz."""
    s = np.arange(steps) / steps
    flex = 3.5 + 21.5 * np.cos(2 * math.pi * s)              # +25 at heel strike, -18 at 50 %
    abd = 1.5 + 5.5 * np.cos(2 * math.pi * (s - 0.62))        # +7 in early swing, -4 in mid-stance
    rot = -4.0 + 6.0 * np.cos(2 * math.pi * (s - 0.06))       # +2 near heel strike, -10 at 56 %
    return _activity(
        "iso14242-1", s, period, twin_peak_load(s), np.column_stack([flex, abd, rot]),
        "constructed by hipwear.io.reference_cycles from the published figures of ISO 14242-1 (walking: "
        "FE +25/-18 deg, AA +7/-4 deg, IE +2/-10 deg, twin-peak axial load 3 kN max, 0.3 kN swing, 1 Hz); "
        "waveform shapes and phases approximate the standard's figure, they are not its tabulated values",
        "FE = 3.5 + 21.5 cos(2 pi s); AA = 1.5 + 5.5 cos(2 pi (s - 0.62)); IE = -4 + 6 cos(2 pi (s - 0.06)) [deg]; "
        f"load_z = PCHIP through {TWIN_PEAK_KNOTS} (s, kN); left hip; axial load along +z", ("iso14242-1",))


def prosim(steps: int = 100, period: float = 1.0) -> Activity:
    """Leeds ProSim-like cycle: flexion-extension +30/-15 deg, internal-external rotation +/-10 deg
    (a quarter cycle behind flexion), no abduction-adduction, twin-peak vertical load 3 kN max."""
    s = np.arange(steps) / steps
    flex = 7.5 + 22.5 * np.cos(2 * math.pi * s)
    rot = 10.0 * np.sin(2 * math.pi * s)
    return _activity(
        "prosim", s, period, twin_peak_load(s), np.column_stack([flex, np.zeros_like(s), rot]),
        "constructed by hipwear.io.reference_cycles to resemble the Leeds ProSim hip simulator cycle as used by "
        "Kang et al. 2008 and Liu et al. 2011 (FE +30/-15 deg, IE +/-10 deg, twin-peak vertical load 3 kN max); "
        "waveforms are smooth approximations, not the simulator's recorded inputs",
        "FE = 7.5 + 22.5 cos(2 pi s); IE = 10 sin(2 pi s) [deg]; AA = 0; "
        f"load_z = PCHIP through {TWIN_PEAK_KNOTS} (s, kN); left hip", ("kang2008", "liu2011"))


#: Peak resultant hip contact force of the average patient walking at about 4 km/h, in body weights
#: (238 % BW; Bergmann et al. 2001, abstract).
BERGMANN2001_WALKING_PEAK_BW = 2.38

#: Default body weight of invivo-walk-surrogate [N]. The paper states none, and the average patient's
#: body weight of Bergmann 2001 could not be read here. 840 N puts the peak at 2.0 kN, the in-vivo
#: peak at which hipwear's contact gives about the paper's +33 % rise of peak pressure from in vivo
#: to the simulator (docs/validation.md): inferred from the paper, not measured.
INVIVO_WALK_SURROGATE_BODY_WEIGHT = 840.0


def invivo_walk_surrogate(body_weight: float = INVIVO_WALK_SURROGATE_BODY_WEIGHT) -> Activity:
    """A surrogate of in-vivo walking at about 4 km/h, constructed (not Bergmann's measured time course): the
    OpenSim gait2392 walk (its measured kinematics and its musculoskeletal-model force direction and
    time course, hipwear's opensim-gait2392-walk) with the contact force scaled by one constant so
    that its peak is 238 % of `body_weight` [N], the average patient's measured peak of Bergmann et
    al. 2001. Right hip and 1.235 s period as the OpenSim trial (right hips: docs/model.md, section
    3; why this construction: docs/model.md, section 12)."""
    # plausibility bounds, not literature: 100 N to 3000 N is a body mass of about 10 to 300 kg
    if not (isinstance(body_weight, (int, float)) and math.isfinite(body_weight) and 100.0 <= body_weight <= 3000.0):
        raise ParameterError("body_weight", body_weight, "a number of newtons in [100, 3000]")
    walk = load_activity("opensim-gait2392-walk")
    peak = float(np.linalg.norm(walk.load, axis=1).max())
    factor = BERGMANN2001_WALKING_PEAK_BW * body_weight / peak
    return Activity(
        name="invivo-walk-surrogate", time=walk.time, load=walk.load * factor, omega=walk.omega, period=walk.period,
        side=walk.side,
        source="constructed by hipwear.io.reference_cycles: the OpenSim gait2392 walk (opensim-gait2392-walk: "
               "measured kinematics of subject01, force direction and time course from the musculoskeletal model) "
               f"with its hip contact force scaled by {factor:.6f} so that its peak is 238 % of a body weight of "
               f"{body_weight:g} N, the average patient's in-vivo peak when walking at about 4 km/h (Bergmann et "
               "al. 2001); not Bergmann's measured time course, whose published files could not be read here",
        meta={"construction": f"load = {factor:.6f} x opensim-gait2392-walk load (peak {peak:.1f} N -> "
                              f"{BERGMANN2001_WALKING_PEAK_BW * body_weight:.1f} N); omega and time unchanged; "
                              f"body weight {body_weight:g} N",
              "license": walk.meta.get("license", "")},
        references=("bergmann2001", "delp2007"))


def write_all(folder: Path) -> list[Path]:
    out = []
    for act in (iso14242_1(), prosim(), invivo_walk_surrogate()):
        out.append(save_activity(act, folder / f"{act.name}.csv", comments=(
            "Generated by `python -m hipwear.io.reference_cycles`; do not edit by hand.",
            "Frame: pelvis, x anterior, y left, z superior; load pressing the head into the cup; "
            "omega of the head relative to the cup.")))
    return out


if __name__ == "__main__":
    from .data import models_dir
    for p in write_all(models_dir() / "activities"):
        print(p)
