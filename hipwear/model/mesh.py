"""The cup's bearing surface as a mesh of cells with exact areas and a fixed tangent basis (docs/model.md, section 4).

The surface is the spherical cap of radius r_c from the pole (polar angle 0) to the rim
(polar angle = coverage, pi/2 for a hemisphere). It is cut into bands of equal polar width,
each band into cells of equal azimuthal width chosen so that cells are about as wide as tall
(a near-equal-area layout). Each cell is represented by its centre node; its area is the exact
area of the spherical cell, r_c^2 (cos theta_a - cos theta_b) dphi, so the areas sum to the
cap area 2 pi r_c^2 (1 - cos coverage) to rounding.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from .frames import cup_frame
from .sums import in_frame


def mesh_size(resolution: float, coverage: float = math.pi / 2) -> int:
    """The nodes CupMesh.build will make, without making them (for work estimates)."""
    n_bands = max(1, math.ceil(coverage / resolution - 1e-9))
    dtheta = coverage / n_bands
    return sum(max(3, round(2 * math.pi * math.sin(0.5 * (j * dtheta + (j + 1) * dtheta)) / dtheta))
               for j in range(n_bands))


def _rotate(local: NDArray, frame: NDArray) -> NDArray:
    """local @ frame.T, each component summed in index order (as fmu_src/native/mesh.c: a BLAS
    product may reorder or fuse the sums, and the native runtime's mesh must be the same)."""
    out = np.empty_like(local)
    for r in range(3):
        out[:, r] = local[:, 0] * frame[r, 0] + local[:, 1] * frame[r, 1] + local[:, 2] * frame[r, 2]
    return out


@dataclass(frozen=True)
class CupMesh:
    """Nodes on the cup's bearing surface, global frame (SI units).

    Attributes:
        radius: cup bearing radius r_c [m].
        coverage: polar angle of the rim [rad].
        normal: (N, 3) outward unit vectors from the cup centre to each node.
        tangent1: (N, 3) unit vectors along increasing polar angle (e_theta).
        tangent2: (N, 3) unit vectors along increasing azimuth (e_phi); t1 x t2 = normal.
        area: (N,) cell areas [m^2].
        theta: (N,) polar angle from the cup pole [rad].
        phi: (N,) azimuth in the cup frame, from x_c towards y_c [rad].
        frame: (3, 3) columns x_c, y_c, z_c of the cup frame.
        basis: (N, 9) [normal, tangent1, tangent2] side by side, for one matrix product per step.
    """

    radius: float
    coverage: float
    normal: NDArray[np.float64]
    tangent1: NDArray[np.float64]
    tangent2: NDArray[np.float64]
    area: NDArray[np.float64]
    theta: NDArray[np.float64]
    phi: NDArray[np.float64]
    frame: NDArray[np.float64]
    basis: NDArray[np.float64]

    @property
    def size(self) -> int:
        return int(self.area.size)

    @property
    def positions(self) -> NDArray[np.float64]:
        """(N, 3) node positions [m]."""
        return self.radius * self.normal

    def projected(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Node coordinates on the cup's x_c - y_c plane [m] (for maps)."""
        local = in_frame(self.normal, self.frame)
        return self.radius * local[:, 0], self.radius * local[:, 1]

    @classmethod
    def build(cls, radius: float, resolution: float, anteversion: float = 0.0,
              inclination: float = 0.0, side: str = "left", coverage: float = math.pi / 2) -> "CupMesh":
        """Mesh the cap of `radius` [m] with cells about `resolution` [rad] wide."""
        theta, phi, area, n_loc, t1_loc, t2_loc = _cap(radius, resolution, coverage)
        frame = cup_frame(anteversion, inclination, side)
        normal, t1, t2 = (_rotate(a, frame) for a in (n_loc, t1_loc, t2_loc))
        basis = np.ascontiguousarray(np.hstack([normal, t1, t2]))
        return cls(radius, coverage, normal, t1, t2, area.copy(), theta.copy(), phi.copy(), frame, basis)

    @classmethod
    def for_parameters(cls, params) -> "CupMesh":  # params: hipwear.model.parameters.Parameters
        """The mesh of these parameters' geometry, built once for the last few geometries asked
        (runs and sweep cases that change no geometry share it; its arrays are read-only)."""
        geometry = (params.cup_radius, params.mesh_resolution, params.cup_anteversion, params.cup_inclination,
                    params.side, params.cup_coverage)
        return _shared_mesh(*geometry) if cls is CupMesh else cls.build(*geometry)


@lru_cache(maxsize=2)
def _cap(radius: float, resolution: float, coverage: float) -> tuple[NDArray[np.float64], ...]:
    """The cap's cells in the cup's own frame, before the cup's orientation turns them: theta, phi,
    area, and the normal and tangents as cup-frame components (read-only; kept for the last two
    caps asked, so that cases that turn the cup, a sweep over its inclination say, mesh it once)."""
    n_bands = max(1, math.ceil(coverage / resolution - 1e-9))
    dtheta = coverage / n_bands
    thetas, phis, areas = [], [], []
    for j in range(n_bands):
        ta, tb = j * dtheta, (j + 1) * dtheta
        tm = 0.5 * (ta + tb)
        n_phi = max(3, round(2 * math.pi * math.sin(tm) / dtheta))
        dphi = 2 * math.pi / n_phi
        thetas.append(np.full(n_phi, tm))
        phis.append((np.arange(n_phi) + 0.5) * dphi)
        areas.append(np.full(n_phi, radius**2 * (math.cos(ta) - math.cos(tb)) * dphi))
    theta = np.concatenate(thetas)
    phi = np.concatenate(phis)
    area = np.concatenate(areas)
    st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
    n_loc = np.column_stack([st * cp, st * sp, ct])
    t1_loc = np.column_stack([ct * cp, ct * sp, -st])
    t2_loc = np.column_stack([-sp, cp, np.zeros_like(sp)])
    out = (theta, phi, area, n_loc, t1_loc, t2_loc)
    for a in out:
        a.setflags(write=False)
    return out


@lru_cache(maxsize=4)
def _shared_mesh(radius: float, resolution: float, anteversion: float, inclination: float, side: str,
                 coverage: float) -> CupMesh:
    mesh = CupMesh.build(radius, resolution, anteversion, inclination, side, coverage)
    for a in (mesh.normal, mesh.tangent1, mesh.tangent2, mesh.area, mesh.theta, mesh.phi, mesh.frame, mesh.basis):
        a.setflags(write=False)
    return mesh
