"""Kinematics: sliding velocity on the cup, and angular velocity from joint-angle histories.

Sliding velocity (docs/model.md, section 8). The cup is fixed; the head centre O_h sits at e u from
the cup centre (u = L/|L|, e the contact model's eccentricity) and moves with velocity v_Oh; the
head turns with angular velocity omega relative to the cup. The cup point P = r_c n and the head
point Q in contact with it coincide, so O_hQ = r_c n - e u and

    v_P = -(v_Oh + omega x (r_c n - e u)),

of which the sliding velocity is the part tangent to the cup at P (the normal part is approach,
not sliding). In the node's tangent basis (t1, t2, n = t1 x t2), with g = v_Oh - e omega x u,

    v . t1 = -(r_c omega . t2 + g . t1),   v . t2 = r_c omega . t1 - g . t2,

so one (N x 9) @ (9 x 3) product per step gives cos(psi) = n . u and both components.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation


def step_matrix(u: NDArray, omega: NDArray, g: NDArray, cup_radius: float) -> NDArray[np.float64]:
    """(9, 3) matrix Y such that basis (N, 9) @ Y = [cos psi, v . t1, v . t2]."""
    y = np.zeros((9, 3))
    y[0:3, 0] = u
    y[3:6, 1] = -g
    y[6:9, 1] = -cup_radius * omega
    y[3:6, 2] = cup_radius * omega
    y[6:9, 2] = -g
    return y


def sliding_velocity(normal: NDArray, omega: NDArray, cup_radius: float, u: NDArray, eccentricity: float,
                     head_centre_velocity: NDArray) -> NDArray[np.float64]:
    """Reference (unoptimised) sliding velocity vectors [m/s] of cup points with unit radius `normal`."""
    rel = normal * cup_radius - eccentricity * np.asarray(u)
    v = -(np.asarray(head_centre_velocity) + np.cross(omega, rel))
    return v - np.sum(v * normal, axis=1, keepdims=True) * normal


def angular_velocity_from_angles(time: NDArray, angles: NDArray, axes: Sequence[Sequence[float]],
                                 periodic: bool = False) -> NDArray[np.float64]:
    """Angular velocity [rad/s] of a body turned by three successive body-fixed rotations.

    The orientation is R(t) = R(a1, q1) R(a2, q2) R(a3, q3): first about axis a1 of the parent,
    then about a2 of the once-turned body, then a3 of the twice-turned body (a1, a2, a3 given in
    the parent frame at zero angles; e.g. gait2392's hip: flexion about z, adduction about the
    new x, rotation about the new y). Its angular velocity in the parent frame is

        omega = q1' a1 + q2' R(a1, q1) a2 + q3' R(a1, q1) R(a2, q2) a3.

    Args:
        time: (n,) increasing times [s].
        angles: (n, 3) angles q1, q2, q3 [rad].
        axes: three unit axes (parent frame).
        periodic: angles are one period sampled without the closing sample (time[n] would be
            time[0] + period, period = n * dt for uniform sampling); derivatives use a periodic spline.
    Returns:
        (n, 3) angular velocity in the parent frame [rad/s].
    """
    from scipy.interpolate import CubicSpline
    from scipy.spatial.transform import Rotation
    t = np.asarray(time, dtype=float)
    q = np.asarray(angles, dtype=float)
    a = np.asarray(axes, dtype=float)
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    if periodic:
        dt = t[-1] - t[-2]
        tt = np.append(t, t[-1] + dt)
        qq = np.vstack([q, q[:1]])
        dq = CubicSpline(tt, qq, bc_type="periodic", axis=0)(t, 1)
    else:
        dq = CubicSpline(t, q, bc_type="not-a-knot", axis=0)(t, 1)
    r1 = Rotation.from_rotvec(q[:, :1] * a[0])
    r2 = Rotation.from_rotvec(q[:, 1:2] * a[1])
    w = dq[:, :1] * a[0] + dq[:, 1:2] * r1.apply(a[1]) + dq[:, 2:3] * (r1 * r2).apply(a[2])
    return w


def rotation_from_angles(angles: NDArray, axes: Sequence[Sequence[float]]) -> Rotation:
    """R(a1, q1) R(a2, q2) R(a3, q3) for (n, 3) angles [rad] (for checks and plots)."""
    from scipy.spatial.transform import Rotation
    q = np.asarray(angles, dtype=float)
    a = np.asarray(axes, dtype=float)
    a = a / np.linalg.norm(a, axis=1, keepdims=True)
    r = Rotation.from_rotvec(q[:, :1] * a[0])
    for k in (1, 2):
        r = r * Rotation.from_rotvec(q[:, k:k + 1] * a[k])
    return r
