import math

import numpy as np
import pytest

import hipwear as hw
from hipwear.model.cross_shear import cross_shear, cross_shear_bruteforce, principal_values

from conftest import constant_activity
from reference_runs import reference_run


def tensor(v, wdt):
    sp = np.hypot(v[:, 0], v[:, 1])
    k = wdt / sp
    return (np.sum(k * v[:, 0] ** 2), np.sum(k * v[:, 0] * v[:, 1]), np.sum(k * v[:, 1] ** 2))


def test_unidirectional_sliding_has_zero_cross_shear():
    th = 0.7
    v = np.outer(np.sin(np.linspace(0, 6, 50)) + 2.0, [math.cos(th), math.sin(th)])
    v[::3] *= -1  # reciprocating along one line is still unidirectional
    m = tensor(v, np.full(50, 0.02))
    assert cross_shear(*(np.array([x]) for x in m))[0] == pytest.approx(0.0, abs=1e-15)
    assert principal_values(*(np.array([x]) for x in m))[2][0] % math.pi == pytest.approx(th, abs=1e-12)


def test_uniformly_rotating_direction_has_cross_shear_one_half():
    a = 2 * math.pi * np.arange(360) / 360
    v = 0.03 * np.column_stack([np.cos(a), np.sin(a)])
    m = tensor(v, np.full(a.size, 1 / 360))
    assert cross_shear(*(np.array([x]) for x in m))[0] == pytest.approx(0.5, abs=1e-12)


def test_closed_form_equals_bruteforce_minimisation():
    rng = np.random.default_rng(1)
    for _ in range(20):
        n = 60
        v = rng.normal(size=(n, 2)) * rng.uniform(0.1, 3, size=(1, 2))
        wdt = rng.uniform(0.0, 1.0, n)
        m = tensor(v, wdt)
        cs_bf, ang = cross_shear_bruteforce(v, wdt)
        lmin, lmax, ang_cf = principal_values(*(np.array([x]) for x in m))
        assert cross_shear(*(np.array([x]) for x in m))[0] == pytest.approx(cs_bf, abs=1e-9)
        d = abs((ang_cf[0] - ang) % math.pi)
        assert min(d, math.pi - d) < 1e-5


@pytest.mark.parametrize("weighting", ["simplified", "pressure", "friction"])
def test_accumulated_cross_shear_map_equals_bruteforce_on_recomputed_velocities(iso, weighting):
    prm = hw.Parameters(cross_shear_weighting=weighting, mesh_resolution=math.radians(4))
    res = hw.simulate(iso, prm)
    mesh, dt, steps = reference_run(prm, iso)
    touched = res.cycle.touched
    idx = np.flatnonzero(touched)[:: max(1, touched.sum() // 25)]
    for i in idx:
        p = np.array([s[0][i] for s in steps])
        v = np.array([s[1][i] for s in steps])
        w = {"simplified": (p > 0).astype(float), "pressure": p, "friction": prm.friction_coefficient * p}[weighting]
        cs_bf, _ = cross_shear_bruteforce(v, w * dt)
        assert res.cycle.cross_shear[i] == pytest.approx(cs_bf, abs=1e-7)


def test_friction_weighting_with_constant_friction_equals_pressure_weighting(iso):
    a = hw.simulate(iso, hw.Parameters(cross_shear_weighting="pressure"))
    b = hw.simulate(iso, hw.Parameters(cross_shear_weighting="friction", friction_coefficient=0.03))
    np.testing.assert_allclose(a.cycle.cross_shear, b.cycle.cross_shear, rtol=1e-12, equal_nan=True)


def test_cross_shear_zero_for_constant_rotation_and_half_for_circular_sliding():
    # constant load on the pole and constant omega: every node slides along one line
    prm = hw.Parameters(cup_inclination=0.0, mesh_resolution=math.radians(1.0))
    res = hw.simulate(constant_activity([0, 0, 2000.0], [0.0, 1.5, 0.0]), prm)
    cs = res.cycle.cross_shear[res.cycle.touched]
    assert np.max(cs) < 1e-12
    # omega turning uniformly in the xy plane: the sliding direction at the pole turns uniformly
    n = 360
    a = 2 * math.pi * np.arange(n) / n
    act = hw.Activity("circle", np.arange(n) / n, np.tile([0, 0, 2000.0], (n, 1)),
                      np.column_stack([np.cos(a), np.sin(a), np.zeros(n)]), 1.0, source="synthetic")
    res = hw.simulate(act, prm)
    near_pole = res.mesh.theta < math.radians(1.0)
    np.testing.assert_allclose(res.cycle.cross_shear[near_pole], 0.5, atol=2e-3)


def test_nodes_never_in_contact_have_no_sliding_cross_shear_and_no_wear(iso):
    res = hw.simulate(iso, hw.Parameters(cross_shear_definition="sliding"))
    untouched = ~res.cycle.touched
    assert untouched.any()
    assert np.all(np.isnan(res.cycle.cross_shear[untouched]))
    assert np.all(np.isfinite(res.cycle.cross_shear[~untouched]))
    for law in res.laws:
        assert np.all(res.cycle.wear_depth[law][untouched] == 0.0)


def test_relative_definition_counts_the_whole_cycle(iso):
    s = hw.simulate(iso, hw.Parameters(cross_shear_definition="sliding"))
    r = hw.simulate(iso, hw.Parameters(cross_shear_definition="relative"))
    # nodes in contact for the whole cycle see the same motion under both definitions
    mesh, dt, steps = reference_run(hw.Parameters(), iso)
    always = np.all(np.array([st[0] > 0 for st in steps]), axis=0)
    assert always.any()
    np.testing.assert_allclose(s.cycle.cross_shear[always], r.cycle.cross_shear[always], rtol=1e-10)
    partly = s.cycle.touched & ~always
    assert np.max(np.abs(s.cycle.cross_shear[partly] - r.cycle.cross_shear[partly])) > 1e-3


def test_relative_cross_shear_is_defined_off_contact_and_wear_stays_zero_there(iso):
    """The paper's Fig. 14a: with the relative velocity CS covers the whole cup (maxima may lie
    outside the contact); with the sliding velocity it is undefined where a node never touched."""
    prm = hw.Parameters(mesh_resolution=math.radians(4))
    rel = hw.simulate(iso, prm.replace(cross_shear_definition="relative"))
    sld = hw.simulate(iso, prm)
    off = ~rel.cycle.touched
    assert off.sum() > 0.2 * off.size
    assert np.all(np.isfinite(rel.cycle.cross_shear))                   # the head moves over every node
    assert np.all((rel.cycle.cross_shear >= 0) & (rel.cycle.cross_shear <= 0.5))
    assert np.all(np.isnan(sld.cycle.cross_shear[off]))
    for law in rel.laws:
        assert np.all(rel.cycle.wear_depth[law][off] == 0.0)
