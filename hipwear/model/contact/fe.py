"""Axisymmetric finite-element contact of the head pressed along the cup axis (docs/model.md, section 6),
to calibrate the paper's fitted law p(psi) = p_max [1 - (sin psi / sin psi_max)^2]^c.

Model (linear elasticity, small displacements, assembled with scikit-fem):
- the cup: the meridian section of a hemispherical shell, inner radius r_c, thickness t_c, linear
  triangles (P1) on a structured (radius, polar angle) grid, axisymmetric weak form
  integral sigma : eps 2 pi r dr dz with eps = (du_r/dr, du_z/dz, u_r/r, du_r/dz + du_z/dr);
  back (outer surface) fixed, rim face free, u_r = 0 on the axis;
- the head: rigid, or elastic (a solid hemisphere of radius r_h on the same polar-angle grid, its
  flat base displaced rigidly along the axis, u_r = 0 on the axis);
- frictionless, unilateral contact between cup and head nodes on the same rays (conformal
  surfaces, initial gap cl), gap_i = cl + u_n,cup - u_n,head >= 0, contact force lambda_i >= 0,
  lambda_i gap_i = 0: a linear complementarity problem in the contact forces alone. With the
  stiffness factorised once (sparse LU) and its response to unit contact forces precomputed, the
  LCP is min 1/2 l^T G l + q^T l, l >= 0, solved exactly by non-negative least squares;
- the load is the axial resultant of the contact forces; the head displacement delta that carries
  a given load is found by root bracketing (brentq);
- contact pressure: nodal contact force over the node's share of the surface (the row sums of the
  P1 surface mass matrix with the axisymmetric weight 2 pi r; the consistent L2 projection
  oscillates at the contact edge).
Fit per load: p_max and psi_max by least squares of the law against the FE profile, c from
equilibrium (1) of `contact.base` with the FE load.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.optimize import brentq, nnls
from scipy.sparse.linalg import splu

from ...errors import ParameterError
from .base import equilibrium_exponent


@dataclass(frozen=True)
class FEMeshSpec:
    """Mesh resolution: elements along the 90 deg arc, through the cup thickness, along the head
    radius. The default (0.5 deg contact elements, 16 through 8 mm) is converged: p_max changes by
    about 0.1 % on doubling it (tested < 0.5 %)."""

    n_theta: int = 180
    n_thickness: int = 16
    n_head: int = 24

    def refined(self, factor: float) -> "FEMeshSpec":
        return FEMeshSpec(max(4, round(self.n_theta * factor)), max(2, round(self.n_thickness * factor)),
                          max(2, round(self.n_head * factor)))


def lame(e: float, nu: float) -> tuple[float, float]:
    """Lame parameters (lambda, mu) [Pa]."""
    return e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))


def shell_mesh(r_in: float, r_out: float, n_theta: int, n_rad: int, solid: bool = False):
    """Structured triangles on the meridian section (r, z) = (rho sin theta, rho cos theta),
    theta in [0, pi/2], rho in [r_in, r_out] (solid: rho from 0 with a centre node).

    Returns (points (2, n), triangles (3, m), theta per node, rho per node, index(k, j))."""
    thetas = np.linspace(0.0, math.pi / 2, n_theta + 1)
    if solid:
        rhos = np.linspace(0.0, r_out, n_rad + 1)[1:]
    else:
        rhos = np.linspace(r_in, r_out, n_rad + 1)
    nr = rhos.size
    th, rh = np.meshgrid(thetas, rhos, indexing="ij")
    pts = [np.column_stack([(rh * np.sin(th)).ravel(), (rh * np.cos(th)).ravel()])]
    idx = np.arange(th.size).reshape(th.shape)
    tris = []
    for k in range(n_theta):
        for j in range(nr - 1):
            a, b, c, d = idx[k, j], idx[k, j + 1], idx[k + 1, j + 1], idx[k + 1, j]
            tris += [(a, b, c), (a, c, d)]
    theta_n, rho_n = th.ravel(), rh.ravel()
    if solid:
        centre = th.size
        pts.append(np.array([[0.0, 0.0]]))
        for k in range(n_theta):
            tris.append((centre, idx[k, 0], idx[k + 1, 0]))
        theta_n = np.append(theta_n, 0.0)
        rho_n = np.append(rho_n, 0.0)
    p = np.vstack(pts)
    t = np.array(tris)
    # counter-clockwise in (r, z)
    v1, v2 = p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]
    neg = v1[:, 0] * v2[:, 1] - v1[:, 1] * v2[:, 0] < 0
    t[neg] = t[neg][:, [0, 2, 1]]
    return p.T.copy(), t.T.copy(), theta_n, rho_n, idx


def axisymmetric_stiffness(points: NDArray, triangles: NDArray, youngs: float, poisson: float) -> sp.csr_matrix:
    """Axisymmetric linear-elastic stiffness (2 DOFs per node: u_r = 2i, u_z = 2i + 1) [N/m]."""
    from ...extras import require
    fe = require("skfem", "fe", "the finite-element contact calibration")
    mesh = fe.MeshTri(points, triangles)
    basis = fe.Basis(mesh, fe.ElementVector(fe.ElementTriP1()), intorder=3)
    lam, mu = lame(youngs, poisson)

    @fe.BilinearForm
    def form(u, v, w):
        r = w.x[0]

        def eps(q):
            return q.grad[0][0], q.grad[1][1], q[0] / r, q.grad[0][1] + q.grad[1][0]
        eu, ev = eps(u), eps(v)
        tu, tv = eu[0] + eu[1] + eu[2], ev[0] + ev[1] + ev[2]
        return 2 * np.pi * r * (lam * tu * tv + 2 * mu * (eu[0] * ev[0] + eu[1] * ev[1] + eu[2] * ev[2])
                                + mu * eu[3] * ev[3])
    k = form.assemble(basis).tocsr()
    # scikit-fem orders vector DOFs node by node (u^1, u^2) for P1: check and keep that layout
    if not (np.array_equal(basis.nodal_dofs[0], 2 * np.arange(points.shape[1]))
            and np.array_equal(basis.nodal_dofs[1], 2 * np.arange(points.shape[1]) + 1)):
        raise RuntimeError("unexpected DOF layout from scikit-fem")
    return k


def surface_mass(r: NDArray, z: NDArray) -> NDArray:
    """Consistent P1 mass matrix of a polyline (r_i, z_i) with weight 2 pi r (dense, small)."""
    n = r.size
    m = np.zeros((n, n))
    for a in range(n - 1):
        b = a + 1
        length = math.hypot(r[b] - r[a], z[b] - z[a])
        f = 2 * math.pi * length / 12.0
        m[a, a] += f * (3 * r[a] + r[b])
        m[b, b] += f * (r[a] + 3 * r[b])
        m[a, b] += f * (r[a] + r[b])
        m[b, a] += f * (r[a] + r[b])
    return m


@dataclass
class ContactFE:
    """The assembled contact problem of one implant (see module docstring).

    Build with `ContactFE.build(params, spec, head="rigid"|"elastic")`; `solve(load)` gives the
    pressure profile at the contact nodes for an axial load [N]."""

    params: Any
    spec: FEMeshSpec
    head: str
    theta: NDArray[np.float64]            # polar angle of the contact nodes [rad]
    normal: NDArray[np.float64]           # (n_c, 2) outward normals (r, z)
    gap0: NDArray[np.float64]             # initial gaps [m]
    rigid_shift: NDArray[np.float64]      # gap change per unit head displacement (rigid head) [-]
    g: NDArray[np.float64]                # (n_c, n_c) B K^-1 B^T [m/N]
    h: NDArray[np.float64]                # gap change per unit base displacement (elastic head) [-]
    mass: NDArray[np.float64]             # surface mass matrix [m^2]
    chol: NDArray[np.float64] | None = field(repr=False, default=None)
    extra: dict = field(default_factory=dict)

    @classmethod
    def build(cls, params, spec: FEMeshSpec = FEMeshSpec(), head: str = "rigid") -> "ContactFE":
        if head not in ("rigid", "elastic"):
            raise ParameterError("head", head, "'rigid' or 'elastic'")
        rc, rh, tc = params.cup_radius, params.head_radius, params.cup_thickness
        pc, tcup, thc, rhoc, idxc = shell_mesh(rc, rc + tc, spec.n_theta, spec.n_thickness)
        kc = axisymmetric_stiffness(pc, tcup, params.cup_youngs_modulus, params.cup_poisson_ratio)
        nc = pc.shape[1]
        contact_c = idxc[:, 0]                      # inner-surface nodes, theta from 0 to pi/2
        theta = thc[contact_c]
        normal = np.column_stack([np.sin(theta), np.cos(theta)])
        fixed = [2 * i for i in idxc[:, -1]] + [2 * i + 1 for i in idxc[:, -1]]   # back
        fixed += [2 * i for i in idxc[0, :]]                                        # axis: u_r = 0
        blocks = [kc]
        ndof = 2 * nc
        prescribed: dict[int, float] = {}
        contact_h = None
        if head == "elastic":
            ph, th_, thh, rhoh, idxh = shell_mesh(0.0, rh, spec.n_theta, spec.n_head, solid=True)
            kh = axisymmetric_stiffness(ph, th_, params.head_youngs_modulus, params.head_poisson_ratio)
            off = nc
            blocks.append(kh)
            ndof += 2 * ph.shape[1]
            contact_h = off + idxh[:, -1]
            centre = off + ph.shape[1] - 1
            fixed += [2 * (off + i) for i in idxh[0, :]] + [2 * centre]              # axis
            for i in list(idxh[-1, :]) + [ph.shape[1] - 1]:                          # base: u_z = delta
                prescribed[2 * (off + i) + 1] = 1.0
        k = sp.block_diag(blocks, format="csr")
        fixed_set = set(fixed) | set(prescribed)
        free = np.array([d for d in range(ndof) if d not in fixed_set])
        # contact operator B: (n_c, ndof) rows u_n,cup - u_n,head
        nc_nodes = contact_c.size
        rows, cols, vals = [], [], []
        for i in range(nc_nodes):
            for comp in range(2):
                rows.append(i)
                cols.append(2 * contact_c[i] + comp)
                vals.append(normal[i, comp])
                if contact_h is not None:
                    rows.append(i)
                    cols.append(2 * contact_h[i] + comp)
                    vals.append(-normal[i, comp])
        b = sp.csr_matrix((vals, (rows, cols)), shape=(nc_nodes, ndof))
        kff = k[free][:, free].tocsc()
        lu = splu(kff)
        bf = b[:, free].toarray()
        w = lu.solve(bf.T.copy())                  # K^-1 B^T (free DOFs)
        g = bf @ w
        g = 0.5 * (g + g.T)
        if prescribed:
            e = np.zeros(ndof)
            for d, v in prescribed.items():
                e[d] = v
            f1 = -(k[free] @ e)                    # load of a unit base displacement
            u1 = lu.solve(f1)
            h = bf @ u1 + b[:, list(prescribed)].toarray() @ np.ones(len(prescribed))
            rigid_shift = np.zeros(nc_nodes)
        else:
            h = np.zeros(nc_nodes)
            rigid_shift = normal[:, 1].copy()      # rigid head: u_n,head = delta cos(theta)
        r_s = rc * normal[:, 0]
        z_s = rc * normal[:, 1]
        fe_obj = cls(params, spec, head, theta, normal, np.full(nc_nodes, params.radial_clearance), rigid_shift,
                     g, h, surface_mass(r_s, z_s))
        fe_obj.chol = np.linalg.cholesky(g)
        fe_obj.extra = {"k": k, "free": free, "lu": lu, "b": b, "prescribed": prescribed, "w": w,
                        "back": idxc[:, -1], "ndof": ndof, "cup_nodes": nc}
        return fe_obj

    # ---------------------------------------------------------------- contact solution
    def contact_forces(self, delta: float) -> NDArray[np.float64]:
        """Nodal contact forces [N] (rings) for a head displacement delta [m] along the axis."""
        q = self.gap0 - delta * self.rigid_shift + delta * self.h
        if np.all(q >= 0):
            return np.zeros_like(q)
        # min 1/2 l^T G l + q^T l, l >= 0  <=>  min || L^T l + L^-1 q ||, l >= 0  (G = L L^T)
        assert self.chol is not None  # set by build()
        lt = self.chol.T
        rhs = -np.linalg.solve(self.chol, q)
        lam, _ = nnls(lt, rhs, maxiter=50 * q.size)
        return lam

    def axial_load(self, lam: NDArray) -> float:
        return float(lam @ self.normal[:, 1])

    def solve(self, load: float, tol: float = 1e-10) -> dict:
        """Head displacement, nodal forces and pressure profile for an axial load [N] > 0."""
        cl = self.params.radial_clearance
        lo = cl * (1 - 1e-12)
        hi = cl * 1.5 + 1e-6
        while self.axial_load(self.contact_forces(hi)) < load:
            hi = cl + 2.0 * (hi - cl)
        delta = brentq(lambda d: self.axial_load(self.contact_forces(d)) - load, lo, hi, xtol=1e-15, rtol=tol)
        lam = self.contact_forces(delta)
        pressure = lam / self.mass.sum(axis=1)  # lam >= 0, so pressure >= 0
        return {"delta": delta, "forces": lam, "pressure": pressure,
                "load": self.axial_load(lam)}

    def displacement(self, delta: float, lam: NDArray) -> NDArray[np.float64]:
        """Full nodal displacement vector (for checks) [m]."""
        x = self.extra
        u = np.zeros(x["ndof"])
        rhs = x["b"][:, x["free"]].T @ lam
        if x["prescribed"]:
            e = np.zeros(x["ndof"])
            for d, v in x["prescribed"].items():
                e[d] = v * delta
            rhs = rhs - x["k"][x["free"]] @ e
            u += e
        u[x["free"]] += x["lu"].solve(np.asarray(rhs, dtype=float))
        return u

    def back_reaction(self, delta: float, lam: NDArray) -> float:
        """Axial reaction of the cup's fixed back [N] (equals the load by equilibrium)."""
        u = self.displacement(delta, lam)
        f = self.extra["k"] @ u
        return float(-f[2 * self.extra["back"] + 1].sum())


def fit_profile(theta: NDArray, pressure: NDArray, load: float, cup_radius: float) -> tuple[float, float, float, float]:
    """(p_max, psi_max, c, max |law - FE| / p_max): least squares of the law to an FE profile
    over (p_max, psi_max), with c from equilibrium (1) at the FE load. The node on the axis is left
    out: the axisymmetric P1 pressure there carries a discretisation spike (u_r / r at r = 0)."""
    from scipy.optimize import least_squares
    th, pr = theta[1:], pressure[1:]
    active = np.flatnonzero(pr > 1e-3 * pr.max())
    edge = th[active[-1]]

    def law(x: NDArray, where: NDArray) -> NDArray:
        p_max, psi_max = x
        c = max(equilibrium_exponent(load, p_max, psi_max, cup_radius), 1e-3)
        base = np.clip(1.0 - (np.sin(where) / math.sin(psi_max)) ** 2, 0.0, None)
        return p_max * base ** c

    x0 = np.array([pr[0], edge])
    res = least_squares(lambda x: (law(x, th) - pr) / pr[0], x0,
                        bounds=([0.5 * pr[0], 0.5 * edge], [2.0 * pr[0], min(1.5 * edge + 0.05, math.pi / 2)]),
                        xtol=1e-14, ftol=1e-14, gtol=1e-14)
    p_max, psi = map(float, res.x)
    c = equilibrium_exponent(load, p_max, psi, cup_radius)
    err = float(np.max(np.abs(law(res.x, th) - pr)) / p_max)
    return p_max, psi, c, err


def calibrate(params, loads: NDArray, spec: FEMeshSpec = FEMeshSpec(), head: str = "rigid",
              progress: Callable[[int, int], None] | None = None) -> dict:
    """Solve and fit at every load; returns the table columns plus diagnostics. progress, if
    given, is called as progress(loads_done, loads_total)."""
    bar = progress
    t0 = time.perf_counter()
    model = ContactFE.build(params, spec, head)
    out: dict[str, list[float]] = {"load": [], "p_max": [], "psi_max": [], "c": [], "fit_error": [], "delta": []}
    for k, f in enumerate(loads):
        if f <= 0:
            vals = (0.0, 0.0, 0.0, 0.0, 0.0, params.radial_clearance)
        else:
            sol = model.solve(float(f))
            pm, psi, c, err = fit_profile(model.theta, sol["pressure"], sol["load"], params.cup_radius)
            vals = (float(f), pm, psi, c, err, sol["delta"])
        for key, v in zip(out, vals):
            out[key].append(v)
        if bar is not None:
            bar(k + 1, len(loads))
    return {k: np.array(v) for k, v in out.items()} | {"model": model, "seconds": time.perf_counter() - t0}


def thick_shell_under_pressure(r_in: float, r_out: float, youngs: float, poisson: float, pressure: float,
                               spec: FEMeshSpec = FEMeshSpec()) -> dict:
    """Verification: the hemispherical shell under uniform inner pressure, free outside, symmetric
    about the rim plane (u_z = 0 there) and the axis, against Lame's exact solution
    u(rho) = p a^3 / (E (b^3 - a^3)) [(1 - 2 nu) rho + (1 + nu) b^3 / (2 rho^2)]."""
    pts, tri, theta, rho, idx = shell_mesh(r_in, r_out, spec.n_theta, spec.n_thickness)
    k = axisymmetric_stiffness(pts, tri, youngs, poisson)
    n = pts.shape[1]
    inner = idx[:, 0]
    th = theta[inner]
    mass = surface_mass(r_in * np.sin(th), r_in * np.cos(th)).sum(axis=1)
    f = np.zeros(2 * n)
    f[2 * inner] = pressure * mass * np.sin(th)
    f[2 * inner + 1] = pressure * mass * np.cos(th)
    fixed = set(2 * idx[0, :]) | set(2 * idx[-1, :] + 1)
    free = np.array([d for d in range(2 * n) if d not in fixed])
    u = np.zeros(2 * n)
    u[free] = splu(k[free][:, free].tocsc()).solve(f[free])
    ur = u[0::2] * np.sin(theta) + u[1::2] * np.cos(theta)   # radial (spherical) displacement
    a, b = r_in, r_out
    exact = pressure * a**3 / (youngs * (b**3 - a**3)) * ((1 - 2 * poisson) * rho + (1 + poisson) * b**3 / (2 * rho**2))
    return {"rho": rho, "theta": theta, "u_radial": ur, "u_exact": exact,
            "tangential": -u[0::2] * np.cos(theta) + u[1::2] * np.sin(theta)}
