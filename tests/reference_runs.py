"""Reference computations shared by tests (not a test module): the per-step pressure and sliding
velocity from the plain formulas, without the accumulator's optimisations."""
import numpy as np

import hipwear as hw
from hipwear.model.kinematics import sliding_velocity


def reference_run(params, activity):
    """Per-step pressure and tangential sliding velocity from the reference (unoptimised) formulas,
    a patch cut at the rim rescaled to carry the load where `params.rim_pressure` says so."""
    mesh = hw.CupMesh.for_parameters(params)
    model = hw.make_contact_model(params)
    t, loads, omegas = activity.samples()
    dt = activity.period / t.size
    prev = None
    out = []
    for load, w in zip(loads, omegas):
        f = np.linalg.norm(load)
        u = load / f
        patch = model.patch(f)
        centre = patch.eccentricity * u
        vc = np.zeros(3) if prev is None else (centre - prev) / dt
        prev = centre
        p = model.pressure(mesh.normal @ u, patch)
        from_pole = np.arccos(np.clip(u @ mesh.frame[:, 2], -1.0, 1.0))
        if params.rim_pressure == "rescale" and from_pole + patch.psi_max > mesh.coverage >= from_pole:
            p = p * f / (((p * mesh.area) @ mesh.normal) @ u)     # the cut patch carries |L| again
        v = sliding_velocity(mesh.normal, w, mesh.radius, u, patch.eccentricity, vc)
        out.append((p, np.column_stack([np.sum(v * mesh.tangent1, 1), np.sum(v * mesh.tangent2, 1)])))
    return mesh, dt, out
