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

A right hip is the mirror image of a left hip in the sagittal plane (y -> -y): vectors map as
(x, -y, z) and axial vectors (angular velocities) as (-x, y, -z).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

MIRROR = np.diag([1.0, -1.0, 1.0])


def cup_pole(anteversion: float, inclination: float, side: str = "left") -> NDArray[np.float64]:
    """Unit vector from the cup centre to the cup pole, global frame (angles in rad)."""
    sign = -1.0 if side == "left" else 1.0
    ca = np.cos(anteversion)
    return np.array([-np.sin(anteversion), sign * ca * np.sin(inclination), ca * np.cos(inclination)])


def cup_frame(anteversion: float, inclination: float, side: str = "left") -> NDArray[np.float64]:
    """Rotation matrix whose columns are x_c, y_c, z_c of the cup frame in the global frame."""
    z_c = cup_pole(anteversion, inclination, side)
    x = np.array([1.0, 0.0, 0.0])
    x_c = x - np.dot(x, z_c) * z_c
    x_c /= np.linalg.norm(x_c)
    y_c = np.cross(z_c, x_c)
    return np.column_stack([x_c, y_c, z_c])


def mirror_vectors(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Mirror polar vectors (positions, forces) through the sagittal plane: (x, -y, z)."""
    return np.asarray(v, dtype=float) @ MIRROR


def mirror_axial_vectors(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """Mirror axial vectors (angular velocities) through the sagittal plane: (-x, y, -z)."""
    return -(np.asarray(w, dtype=float) @ MIRROR)
