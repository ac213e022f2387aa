import math

import numpy as np
import pytest

import hipwear as hw
from hipwear.model.laws import MM3_PER_N_M, LawInputs, WearLaw, get_law, register_law, unregister_law

from conftest import constant_activity
from reference_runs import reference_run


def test_archard_constant_volume_is_k_times_integral_of_p_v(iso):
    prm = hw.Parameters()
    res = hw.simulate(iso, prm, cycles=1.0)
    mesh, dt, steps = reference_run(prm, iso)
    integral = sum(float((p * np.hypot(v[:, 0], v[:, 1])) @ mesh.area) * dt for p, v in steps)  # [N m]
    k = 1.066e-6 * 1e-9  # mm^3/(N m) -> m^3/(N m)
    assert res.wear_volume("archard_constant") == pytest.approx(k * integral, rel=1e-9)


def test_liu_hmax_is_kc_times_sliding_distance_of_most_travelled_node():
    prm = hw.Parameters(cup_inclination=0.0)
    omega = np.array([0.4, 1.2, -0.3])
    res = hw.simulate(constant_activity([100.0, -200.0, 2000.0], omega), prm)
    s = res.cycle.sliding_distance
    # CS = 0 (one sliding line per node), so the clamp gives k_c(0.06) = (1.9 * 0.06 + 1.6)e-9
    kc = (1.9 * 0.06 + 1.6) * 1e-9
    assert res.wear_depth_max("liu_cross_shear") == pytest.approx(kc * s.max(), rel=1e-12)
    # the most-travelled node's sliding distance is |omega x O_hQ|_tangential * T with the head at rest
    i = int(np.argmax(s))
    patch = hw.make_contact_model(prm).patch(np.linalg.norm([100.0, -200.0, 2000.0]))
    u = np.array([100.0, -200.0, 2000.0]) / patch.load
    n = res.mesh.normal[i]
    v = np.cross(omega, res.mesh.radius * n - patch.eccentricity * u)
    v_t = v - (v @ n) * n
    assert s[i] == pytest.approx(np.linalg.norm(v_t) * 1.0, rel=1e-9)


def test_literature_factor_units_enter_as_1e9_per_mm3():
    x = LawInputs(np.array([0.1]), np.array([2e6]), 0.02e-6)
    assert get_law("archard_constant").evaluate(x)[0] == pytest.approx(1.066e-6 * 1e-9, rel=1e-15)
    assert get_law("archard_roughness").evaluate(x)[0] == pytest.approx((8.68e-6 * 0.02 + 1.51e-6) * 1e-9)
    assert get_law("archard_cross_shear").evaluate(x)[0] == pytest.approx((3.28e-7 * math.log(0.1) + 1.62e-6) * 1e-9)
    kf = math.exp(-13.1 + 0.19 * math.log(0.1) - 0.29 * 2.0) * 1e-9
    assert get_law("archard_cross_shear_pressure").evaluate(x)[0] == pytest.approx(kf)
    assert get_law("liu_cross_shear").evaluate(x)[0] == pytest.approx((1.9 * 0.1 + 1.6) * 1e-9)
    # k_c = k_f p is dimensionless: m^3/(N m) * N/m^2
    assert get_law("liu_cross_shear_pressure").evaluate(x)[0] == pytest.approx(kf * 2e6)
    low = LawInputs(np.array([0.02]), np.array([1e6]), 0.0)
    assert get_law("liu_cross_shear").evaluate(low)[0] == pytest.approx((32 * 0.02 + 0.3) * 1e-9)


def test_liu_law_jumps_six_percent_at_its_branch_point_as_published():
    # 32 * 0.04 + 0.3 = 1.58 and 1.9 * 0.04 + 1.6 = 1.676: the published fit jumps by 6 %
    f = get_law("liu_cross_shear").factor
    lo = f(LawInputs(np.array([0.04]), np.array([0.0]), 0.0))[0]
    hi = f(LawInputs(np.array([0.04 + 1e-12]), np.array([0.0]), 0.0))[0]
    assert lo == pytest.approx(1.58e-9) and hi == pytest.approx(1.676e-9, rel=1e-9)


def test_one_pass_gives_all_laws_consistent_with_single_law_runs(iso):
    allr = hw.simulate(iso)
    for law in hw.BUILTIN_LAWS:
        one = hw.simulate(iso, laws=[law])
        np.testing.assert_array_equal(one.cycle.wear_depth[law], allr.cycle.wear_depth[law])


def test_cross_shear_clamp_applies_where_factors_are_evaluated(iso):
    a = hw.simulate(iso, hw.Parameters(cross_shear_min=0.06))
    b = hw.simulate(iso, hw.Parameters(cross_shear_min=1e-3))
    assert a.wear_volume("archard_constant") == pytest.approx(b.wear_volume("archard_constant"), rel=1e-14)
    low = a.cycle.touched & (a.cycle.cross_shear < 0.06)
    assert low.any()
    kc = (1.9 * 0.06 + 1.6) * 1e-9
    np.testing.assert_allclose(a.cycle.wear_depth["liu_cross_shear"][low], kc * a.cycle.sliding_distance[low],
                               rtol=1e-12)


@pytest.fixture
def user_laws():
    """Names of laws a test registers; removed afterwards so that no test leaves one behind."""
    names: list[str] = []
    yield names
    for n in names:
        unregister_law(n)


def test_user_registered_law_of_cs_and_pressure(iso, user_laws):
    law = register_law(WearLaw(
        name="test_linear_cs", kind="archard", expression="k_f = 1e-6 (1 + CS) mm^3/(N m)", units="m^3/(N m)",
        references=("mattei2012",), factor=lambda x: 1e-6 * MM3_PER_N_M * (1 + x.cross_shear + 0 * x.pressure_mean)),
        replace=True)
    user_laws.append(law.name)
    res = hw.simulate(iso, laws=["archard_constant", law.name])
    cs = np.maximum(res.cycle.cross_shear, 0.06)
    t = res.cycle.touched
    np.testing.assert_allclose(res.cycle.wear_depth[law.name][t],
                               1e-15 * (1 + cs[t]) * res.cycle.pressure_velocity[t], rtol=1e-12)


def test_bad_law_output_is_an_error_not_a_nan(iso, user_laws):
    register_law(WearLaw(name="test_nan_law", kind="liu", expression="NaN", units="1", references=("mattei2012",),
                         factor=lambda x: np.full_like(x.cross_shear, np.nan)), replace=True)
    user_laws.append("test_nan_law")
    with pytest.raises(ValueError, match="test_nan_law.*factor = nan"):
        hw.simulate(iso, laws=["test_nan_law"])


def test_left_right_mirror_symmetry(iso):
    left = hw.simulate(iso, hw.Parameters(side="left"))
    right = hw.simulate(iso, hw.Parameters(side="right"))  # the activity is mirrored to the right hip
    assert right.activity.side == "right"
    pos_l = left.mesh.positions * [1, -1, 1]
    pos_r = right.mesh.positions
    # node-by-node correspondence through the mirror
    order = np.lexsort(np.round(pos_r.T * 1e9))
    order_l = np.lexsort(np.round(pos_l.T * 1e9))
    np.testing.assert_allclose(pos_r[order], pos_l[order_l], atol=1e-12)
    for law in left.laws:
        np.testing.assert_allclose(right.cycle.wear_depth[law][order], left.cycle.wear_depth[law][order_l],
                                   rtol=1e-9, atol=1e-22)
        assert right.wear_volume(law) == pytest.approx(left.wear_volume(law), rel=1e-12)


def test_mesh_convergence_of_volume_and_hmax(iso):
    coarse = hw.simulate(iso, hw.Parameters(mesh_resolution=math.radians(2.0)))
    fine = hw.simulate(iso, hw.Parameters(mesh_resolution=math.radians(1.0)))
    for law in coarse.laws:
        assert coarse.wear_volume(law) == pytest.approx(fine.wear_volume(law), rel=0.01)
        assert coarse.wear_depth_max(law) == pytest.approx(fine.wear_depth_max(law), rel=0.01)


def test_time_step_convergence(iso):
    runs = [hw.simulate(iso, steps_per_cycle=n) for n in (50, 200, 800)]
    for law in runs[0].laws:
        v = [r.wear_volume(law) for r in runs]
        h = [r.wear_depth_max(law) for r in runs]
        assert abs(v[1] - v[2]) <= abs(v[0] - v[2]) + 1e-3 * v[2]
        assert abs(v[1] - v[2]) / v[2] < 0.005 and abs(h[1] - h[2]) / h[2] < 0.005


def test_results_scale_linearly_with_cycles(iso):
    one = hw.simulate(iso, cycles=1.0)
    mc = hw.simulate(iso, cycles=1e6)
    for law in one.laws:
        assert mc.wear_volume(law) == pytest.approx(1e6 * one.wear_volume(law), rel=1e-12)


def test_body_weight_scaling_increases_archard_wear_proportionally(iso):
    base = hw.simulate(iso, hw.Parameters(contact_model="elastic_foundation"))
    heavy = hw.simulate(iso.scaled_load(1.2), hw.Parameters(contact_model="elastic_foundation"))
    # Archard constant: V = k integral p |v| dA dt; p scales with load but |v| also changes slightly
    # through the eccentricity, so the ratio is close to 1.2, not exact
    assert heavy.wear_volume("archard_constant") / base.wear_volume("archard_constant") == pytest.approx(1.2, rel=0.01)


@pytest.mark.parametrize("contact", ["fitted", "elastic_foundation"])
@pytest.mark.parametrize("definition,weighting", [("sliding", "simplified"), ("relative", "simplified"),
                                                  ("sliding", "pressure"), ("relative", "friction")])
def test_numba_and_numpy_backends_give_the_same_numbers(iso, contact, definition, weighting):
    pytest.importorskip("numba")
    prm = hw.Parameters(contact_model=contact, cross_shear_definition=definition, cross_shear_weighting=weighting,
                        cup_inclination=math.radians(50))  # with edge loading
    t, loads, omegas = iso.samples()
    accs = [hw.WearAccumulator(prm, backend=b) for b in ("numpy", "numba")]
    assert [a.backend for a in accs] == ["numpy", "numba"]
    for a in accs:
        for k in range(130):
            a.step(0.01, loads[k % 100], omegas[k % 100])
    n, m = accs
    np.testing.assert_array_equal(n.cycle_integrals.touched, m.cycle_integrals.touched)
    # to rounding: BLAS and the compiled loop sum the 9-term products in different orders, so
    # elements that are small differences of large terms (M12) are compared to their row's scale
    for a, b in zip(m.cycle_integrals.integrals, n.cycle_integrals.integrals):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    for a, b in zip(m.wear_depth, n.wear_depth):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())
    assert m.current.contact_area == pytest.approx(n.current.contact_area, rel=1e-12)
    assert m.last_cycle.trace_rim_load.max() == pytest.approx(n.last_cycle.trace_rim_load.max(), rel=1e-9)


def test_nominal_mean_pressure_is_the_load_over_the_contact_area(iso):
    """pressure_mean_definition = 'nominal': the pressure-dependent laws see one pressure for the
    cup, the cycle mean of |L| / A(t); under a constant load that is exactly |L| / A."""
    from conftest import constant_activity
    act = constant_activity([0.0, 0.0, 2000.0], [0.0, 1.5, 0.3])
    prm = hw.Parameters(pressure_mean_definition="nominal", cup_inclination=0.0, mesh_resolution=math.radians(3))
    res = hw.simulate(act, prm)
    area = res.cycle.trace_contact_area[0]
    nominal = 2000.0 / area
    law = get_law("archard_cross_shear_pressure")
    t = res.cycle.touched
    cs = np.maximum(res.cycle.cross_shear[t], 0.06)
    want = law.factor(LawInputs(cs, np.full(cs.size, nominal), 0.0)) * res.cycle.pressure_velocity[t]
    np.testing.assert_allclose(res.cycle.wear_depth["archard_cross_shear_pressure"][t], want, rtol=1e-12)
    # laws that do not depend on pressure are unchanged; the maps keep the nodal cycle mean
    node = hw.simulate(act, prm.replace(pressure_mean_definition="node"))
    np.testing.assert_array_equal(res.cycle.wear_depth["liu_cross_shear"], node.cycle.wear_depth["liu_cross_shear"])
    np.testing.assert_array_equal(res.cycle.pressure_mean, node.cycle.pressure_mean)
    # the nominal pressure is below the peak and above the mean over the whole cup
    assert res.cycle.pressure_mean.max() > nominal > 2000.0 / (2 * math.pi * prm.cup_radius ** 2)
