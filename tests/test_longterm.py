"""Issue 5: long-term wear with geometry update, creep and edge loading."""
import math

import numpy as np
import pytest

import hipwear as hw
from hipwear.cli import main
from hipwear.model.contact import ElasticFoundation, WornElasticFoundation
from hipwear.fmi.cosim import run_fmu
from hipwear.studies.longterm import history_columns
from hipwear.model.simulation import simulate_long_term

from conftest import constant_activity

LAW = "archard_constant"


@pytest.fixture(scope="module")
def constant():
    # constant load on the pole, flexion-extension-like constant rotation: no rim, no cycle-to-cycle change
    return constant_activity([0.0, 0.0, 2000.0], [0.3, 1.5, 0.2], steps=40)


PRM0 = hw.Parameters(cup_inclination=0.0)


def test_worn_foundation_equilibrium_and_unworn_limit():
    prm = PRM0.replace(mesh_resolution=math.radians(1.0))
    mesh = hw.CupMesh.for_parameters(prm)
    worn, ef = WornElasticFoundation(prm), ElasticFoundation(prm)
    load = np.array([150.0, -250.0, 2400.0])
    p, e = worn.solve_field(load, mesh, np.zeros(mesh.size))
    np.testing.assert_allclose((p * mesh.area) @ mesh.normal, load, rtol=1e-9)
    # unworn, it is the axisymmetric elastic foundation (to the mesh's discretisation)
    assert p.max() == pytest.approx(ef.patch(np.linalg.norm(load)).p_max, rel=0.01)
    np.testing.assert_allclose(e / np.linalg.norm(e), load / np.linalg.norm(load), atol=1e-3)
    # a worn pocket under the load spreads the pressure: lower peak, same resultant
    pocket = np.clip(mesh.normal @ (load / np.linalg.norm(load)) - 0.9, 0, None) * 2e-4
    p2, _ = worn.solve_field(load, mesh, pocket)
    np.testing.assert_allclose((p2 * mesh.area) @ mesh.normal, load, rtol=1e-9)
    assert p2.max() < 0.95 * p.max()


def test_volume_removed_equals_the_integral_of_the_depth_map(constant):
    res = simulate_long_term(constant, PRM0, cycles=2e6, update_every=0.5e6, geometry_law=LAW)
    for law in res.laws:
        assert res.history[-1]["wear_volume_m3"][law] == pytest.approx(res.wear_depth(law) @ res.mesh.area, rel=1e-12)
        assert res.wear_volume(law) == pytest.approx(res.wear_depth(law) @ res.mesh.area, rel=1e-12)
    assert [h["cycles"] for h in res.history] == pytest.approx([0.5e6, 1e6, 1.5e6, 2e6])


def test_penetration_rate_falls_as_the_contact_conforms_and_archard_volume_rate_holds(constant):
    # explicit update: the wear booked per interval must stay below the elastic interference
    # (about 80 um here), else the first intervals overshoot and oscillate (they do at 0.5 Mc)
    res = simulate_long_term(constant, PRM0, cycles=10e6, update_every=0.25e6, geometry_law=LAW)
    cols = history_columns(res)
    rate = cols["penetration_rate"][1]
    assert np.all(np.diff(rate) < 0)
    assert rate[-1] < 0.8 * rate[0]
    v = cols[f"wear_volume_{LAW}"][1]
    dv = np.diff(np.concatenate([[0.0], v]))
    h = cols[f"wear_depth_max_{LAW}"][1]
    dh = np.diff(np.concatenate([[0.0], h]))
    # h_max per Mc falls by half as the pocket conforms, while V per Mc changes little: it even
    # grows slightly, since the scalar integral of p dA exceeds |L| by the 1/cos(psi) of a wider patch
    fall_h = 1 - dh[-1] / dh[0]
    change_v = abs(dv[-1] / dv[0] - 1)
    assert fall_h > 0.4
    assert change_v < 0.1 and change_v < fall_h / 4


@pytest.mark.slow
def test_converges_in_the_update_interval(iso):
    runs = [simulate_long_term(iso, hw.Parameters(), cycles=10e6, update_every=u, geometry_law=LAW)
            for u in (1e6, 0.5e6, 0.25e6)]
    v = [r.wear_volume(LAW) for r in runs]
    h = [r.wear_depth_max(LAW) for r in runs]
    assert abs(v[2] / v[1] - 1) < 0.02 and abs(h[2] / h[1] - 1) < 0.02
    assert abs(v[2] - v[1]) <= abs(v[1] - v[0]) + 1e-12 * v[2]


def test_without_update_long_term_is_n_times_one_cycle(constant):
    # an update interval as long as the run = no feedback: the same as scaling one cycle
    res = simulate_long_term(constant, PRM0.replace(contact_model="worn_elastic_foundation"), cycles=1e6,
                             update_every=1e6, geometry_law=LAW)
    one = hw.simulate(constant, PRM0.replace(contact_model="worn_elastic_foundation"), cycles=1e6)
    assert res.wear_volume(LAW) == pytest.approx(one.wear_volume(LAW), rel=1e-12)


def test_creep_is_reported_apart_and_adds_up(iso):
    off = simulate_long_term(iso, hw.Parameters(), cycles=2e6, update_every=0.5e6, geometry_law=LAW)
    on = simulate_long_term(iso, hw.Parameters(creep=True), cycles=2e6, update_every=0.5e6, geometry_law=LAW)
    assert all(h["penetration_creep_m"] == 0.0 for h in off.history)
    last = on.history[-1]
    assert last["penetration_creep_m"] > 0
    # total = wear + creep at the node of largest penetration
    acc_like = on.wear_depth(LAW)
    assert last["penetration_total_m"] >= acc_like.max()
    first_mc = on.history[1]
    share = first_mc["penetration_creep_m"] / first_mc["penetration_total_m"]
    assert 0.01 < share < 0.2  # of the order of the few per cent the paper quotes


def test_edge_loading_with_a_shallow_cup(iso, capsys, tmp_path):
    prm = hw.Parameters(cup_coverage=math.radians(60))
    res = hw.simulate(iso, prm)
    assert res.cycle.edge_loading_fraction > 0.5
    assert res.summary()["rim_load_max_n"] > 100
    assert main(["run", "--activity", "iso14242-1", "--config", _toml(prm, tmp_path)]) == 0
    assert "edge loading" in capsys.readouterr().err


def _toml(prm, folder):
    f = folder / "shallow.toml"
    f.write_text(f"[parameters]\ncup_coverage = {prm.cup_coverage!r}\n")
    return str(f)


def test_cli_long_term(tmp_path, capsys):
    hist = tmp_path / "h.csv"
    assert main(["run", "--activity", "iso14242-1", "--cycles", "2e6", "--update-every", "0.5e6", "--creep",
                 "--geometry-law", LAW, "--history", str(hist), "--figures", str(tmp_path)]) == 0
    out = capsys.readouterr()
    assert "rate [mm/Mc]" in out.out and "worn_elastic_foundation" in out.err
    from hipwear.io.tables import read_table
    tab = read_table(hist)
    assert tab.columns["cycles"][-1] == 2e6 and np.all(tab.columns["penetration_creep"] > 0)
    assert (tmp_path / "long_term.png").exists()


def test_fmu_long_term_equals_batch(fmu_path, iso):
    prm = hw.Parameters(contact_model="worn_elastic_foundation", update_interval=0.5e6, creep=True)
    res = run_fmu(fmu_path, iso, prm, cycles=4, cycles_per_period=0.5e6, wear_law=LAW,
                  outputs=["wear_volume", "wear_depth_max", "penetration_total", "penetration_creep",
                           "cycles_completed"])
    ref = simulate_long_term(iso, prm, cycles=2e6, update_every=0.5e6, geometry_law=LAW)
    assert res["cycles_completed"][-1] == 4
    assert res["wear_volume"][-1] == pytest.approx(ref.wear_volume(LAW), rel=1e-9)
    assert res["penetration_total"][-1] == pytest.approx(ref.history[-1]["penetration_total_m"], rel=1e-9)
    assert res["penetration_creep"][-1] == pytest.approx(ref.history[-1]["penetration_creep_m"], rel=1e-9)


def test_update_needs_a_worn_surface_model():
    with pytest.raises(hw.ParameterError, match="worn_elastic_foundation"):
        hw.WearAccumulator(hw.Parameters(update_interval=1e5))


def test_a_long_term_run_that_wears_through_keeps_what_it_computed(iso, capsys, tmp_path):
    """A cup worn through ends the contact; the intervals booked until then are kept and said."""
    prm = hw.Parameters(cup_thickness=0.1e-3, mesh_resolution=math.radians(4))
    with pytest.warns(hw.HipwearWarning) as said:
        res = simulate_long_term(iso, prm, cycles=20e6, update_every=1e6)
    assert any("stopped after" in str(w.message) for w in said) and any("worn through" in str(w.message) for w in said)
    assert 0 < res.cycles < 20e6 and len(res.history) == res.cycles / 1e6
    assert res.wear_volume(LAW) == pytest.approx(res.history[-1]["wear_volume_m3"][LAW], rel=1e-12)
    assert "worn_through_laws" in res.summary() and LAW in res.summary()["worn_through_laws"]
    from hipwear.cli import main
    cfg = tmp_path / "thin.toml"
    cfg.write_text(f"[parameters]\ncup_thickness = {prm.cup_thickness!r}\nmesh_resolution = {prm.mesh_resolution!r}\n")
    assert main(["run", "--activity", "iso14242-1", "--cycles", "20e6", "--update-every", "1e6", "--config",
                 str(cfg)]) == 0
    out = capsys.readouterr()
    assert "stopped after" in out.err and f"after {res.cycles / 1e6:g} Mc" in out.out

