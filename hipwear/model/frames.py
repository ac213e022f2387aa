"""Frames and orientation of the cup (docs/model.md, section 3).

Global frame (the pelvis frame of every input): right-handed, origin at the cup centre,
x anterior, y to the subject's LEFT, z superior. Loads and angular velocities are given in it.

Cup orientation uses the radiographic definitions (Murray, J Bone Joint Surg Br 75 (1993)
228-232): with anteversion a and inclination b, the unit vector from the cup centre to the
cup pole is

    left hip:  (-sin a, -cos a sin b, cos a cos b)
    right hip: (-sin a, +cos a sin b, cos a cos b)

so the pole leans medially (towards the body's midline) by the inclination; a = b = 0 puts the
pole on +z. The cup frame C_c = {x_c, y_c, z_c} has z_c on the pole, x_c the projection of the
global anterior axis x onto the plane normal to the pole, and y_c = z_c x x_c. Maps are drawn
on the x_c - y_c plane (looking down the pole into the cup).

Computed in plain floating point in a fixed order (as fmu_src/native/mesh.c does), so that the
native runtime's frame is the same to the last bit.

A right hip is the mirror image of a left hip in the sagittal plane (y -> -y): vectors map as
(x, -y, z) and axial vectors (angular velocities) as (-x, y, -z).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

MIRROR = np.diag([1.0, -1.0, 1.0])


def cup_pole(anteversion: float, inclination: float, side: str = "left") -> NDArray[np.float64]:
    """Unit vector from the cup centre to the cup pole, global frame (angles in rad)."""
    sign = -1.0 if side == "left" else 1.0
    ca = math.cos(anteversion)
    return np.array([-math.sin(anteversion), sign * ca * math.sin(inclination), ca * math.cos(inclination)])


def cup_frame(anteversion: float, inclination: float, side: str = "left") -> NDArray[np.float64]:
    """Rotation matrix whose columns are x_c, y_c, z_c of the cup frame in the global frame."""
    z = [float(c) for c in cup_pole(anteversion, inclination, side)]
    d = 1.0 * z[0] + 0.0 * z[1] + 0.0 * z[2]          # x . z_c, x the anterior axis
    x = [1.0 - d * z[0], 0.0 - d * z[1], 0.0 - d * z[2]]
    nx = math.sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2])
    x = [c / nx for c in x]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
    return np.column_stack([x, y, z])


def mirror_vectors(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Mirror polar vectors (positions, forces) through the sagittal plane: (x, -y, z)."""
    return np.asarray(v, dtype=float) @ MIRROR


def mirror_axial_vectors(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """Mirror axial vectors (angular velocities) through the sagittal plane: (-x, y, -z)."""
    return -(np.asarray(w, dtype=float) @ MIRROR)
