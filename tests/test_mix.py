"""Issue 15: a mix of activities, wear per year (API, CLI, study, FMU)."""
import json
import math
import warnings

import numpy as np
import pytest

import hipwear as hw
from hipwear.cli import main
from hipwear.studies.mix import Mix, load_mix, simulate_mix

MIX = Mix({"iso14242-1": 7.0e5, "opensim-gait2392-walk": 3.0e5}, "test counts")
FAST = hw.Parameters(mesh_resolution=math.radians(4))


@pytest.fixture(autouse=True)
def _quiet():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hw.HipwearWarning)
        yield


def test_without_update_the_mix_is_the_sum_of_its_activities_times_their_counts():
    res = simulate_mix(MIX, FAST, years=2.0)
    singles = {}
    for name in MIX.events:
        act = hw.load_activity(name)
        singles[name] = hw.simulate(act, FAST.replace(cycle_period=act.period), cycles=1.0)   # one cycle
    for law in res.laws:
        want = sum(2.0 * n * singles[a].wear_depth(law) for a, n in MIX.events.items())
        np.testing.assert_allclose(res.wear_depth(law), want, rtol=1e-12, atol=0)
        assert res.wear_volume(law) == pytest.approx(float(want @ res.mesh.area), rel=1e-12)
        assert max(2.0 * n * singles[a].wear_depth_max(law) for a, n in MIX.events.items()) <= \
            res.wear_depth_max(law) <= sum(2.0 * n * singles[a].wear_depth_max(law) for a, n in MIX.events.items())
        assert sum(res.shares(law).values()) == pytest.approx(1.0, rel=1e-12)
    s = res.summary()
    assert s["laws"]["liu_cross_shear"]["wear_volume_m3_per_year"] == pytest.approx(
        res.wear_volume("liu_cross_shear") / 2.0, rel=1e-12)
    assert "delp2007" in [r["key"] for r in s["references"]] and "iso14242-1" in res.references
    json.dumps(s)


def test_one_update_interval_equals_the_unworn_mix_and_the_update_converges():
    worn = FAST.replace(contact_model="worn_elastic_foundation")
    plain = simulate_mix(MIX, worn, years=1.0)
    one = simulate_mix(MIX, FAST, years=1.0, update_every_years=1.0)     # the first interval sees the new cup
    for law in one.laws:
        assert one.wear_volume(law) == pytest.approx(plain.wear_volume(law), rel=1e-9)
    coarse = simulate_mix(MIX, FAST, years=4.0, update_every_years=1.0)
    fine = simulate_mix(MIX, FAST, years=4.0, update_every_years=0.5)
    finer = simulate_mix(MIX, FAST, years=4.0, update_every_years=0.25)
    law = "liu_cross_shear"
    d1 = abs(fine.wear_volume(law) - coarse.wear_volume(law))
    d2 = abs(finer.wear_volume(law) - fine.wear_volume(law))
    assert d2 < d1 and d2 / finer.wear_volume(law) < 0.02                  # converges in the interval
    assert [h["years"] for h in finer.history] == pytest.approx([0.25 * (k + 1) for k in range(16)])
    # the worn cup conforms: four years wear less deep than four times the first year
    assert coarse.wear_depth_max("archard_constant") < 4 * plain.wear_depth_max("archard_constant")


@pytest.mark.parametrize("text,fragment", [
    ("[mix]\n", "at least one"), ("[mix]\niso14242-1 = 'often'\n", "mix.iso14242-1 = 'often'"),
    ("[mix]\niso14242-1 = -5\n", "mix.iso14242-1 = -5"), ("[mix]\niso14242-1 = 1e30\n", "1e+10"),
    ("[mix]\nnowhere = 5\n", "activity = 'nowhere'"), ("mix = 3\n", "mix = 3"),
    ("colour = 1\n[mix]\niso14242-1 = 1e6\n", "colour"), ("references = ['nobody2099']\n[mix]\niso14242-1 = 1\n",
                                                          "nobody2099"),
    ("source = 5\n[mix]\niso14242-1 = 1\n", "source = 5"),
])
def test_bad_mix_files(tmp_path, capsys, text, fragment):
    p = tmp_path / "m.toml"
    p.write_text(text)
    assert main(["run", "--mix", str(p)]) == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err and err.count("\n") == 1, err


def test_run_mix_and_daily_life_commands(tmp_path, capsys):
    p = tmp_path / "m.toml"
    p.write_text('source = "test"\n[mix]\n"iso14242-1" = 7.0e5\n"opensim-gait2392-walk" = 3.0e5\n')
    js = tmp_path / "mix.json"
    assert main(["run", "--mix", str(p), "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "h_max [mm/year]" in out and "opensim-gait2392-walk" in out
    data = json.loads(js.read_text())
    ref = simulate_mix(load_mix(p), hw.Parameters())
    assert data["laws"]["archard_constant"]["wear_volume_m3_per_year"] == pytest.approx(
        ref.wear_volume("archard_constant"), rel=1e-12)
    assert main(["daily-life", "--mix", str(p), "--output", str(tmp_path / "dl")]) == 0
    for f in ("daily-life.json", "daily-life_wear_maps.png", "daily-life_bars.png"):
        assert (tmp_path / "dl" / f).stat().st_size > 1000
    assert main(["run", "--mix", str(p), "--activity", "prosim"]) == 2


@pytest.mark.fmu
@pytest.mark.parametrize("cycle_mode", ["period", "master"])
def test_a_year_of_the_mix_through_the_fmu_equals_the_core(fmu_path, cycle_mode):
    """The FMU's clock cuts the cycle, or the master marks it with cycle_index as a gait model does."""
    from hipwear.fmi.cosim import run_fmu_mix
    got = run_fmu_mix(fmu_path, MIX, hw.Parameters(), cycle_mode=cycle_mode)
    ref = simulate_mix(MIX, hw.Parameters())
    for law in hw.BUILTIN_LAWS:
        assert got["laws"][law]["wear_volume_m3"] == pytest.approx(ref.wear_volume(law), rel=1e-9)
        assert got["laws"][law]["wear_depth_max_m"] == pytest.approx(ref.wear_depth_max(law), rel=1e-9)


def test_a_run_file_s_activity_is_refused_with_a_mix(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text('activity = "prosim"\n[parameters]\ncup_inclination = 0.7\n')
    mix = tmp_path / "m.toml"
    mix.write_text('[mix]\n"iso14242-1" = 1e6\n')
    assert main(["run", "--mix", str(mix), "--config", str(cfg)]) == 2
    assert "activity = 'prosim' is invalid: valid is absent from a --config used with --mix" in capsys.readouterr().err


def test_the_default_mix_is_a_year_of_walking_at_kinkels_count(tmp_path, capsys):
    from hipwear.studies.clinical import CONVENTIONAL_UHMWPE_RATES
    from hipwear.io.data import DEFAULT_MIX
    mix = load_mix(DEFAULT_MIX)
    # Kinkel et al. 2009: 6144 walking cycles a day, 2.24 million a year
    assert mix.events == {"invivo-walk-surrogate": pytest.approx(6144 * 365.25, rel=0.01)}
    assert mix.references == ("kinkel2009",)
    assert main(["daily-life", "--output", str(tmp_path / "dl")]) == 0
    out = capsys.readouterr().out
    data = json.loads((tmp_path / "dl" / "daily-life.json").read_text())
    # the clinical rates are printed in mm/year and saved in SI, each with its reference
    for rate in CONVENTIONAL_UHMWPE_RATES:
        assert f"{1e3 * rate.rate:.3f} mm/year" in out and f"[{rate.key}]" in out
    assert [r["reference"] for r in data["clinical_penetration_rates"]] == [r.key for r in CONVENTIONAL_UHMWPE_RATES]
    keys = [r["key"] for r in data["references"]]
    assert {"kinkel2009", "bergmann2016", "fischer2021", "bergvinsson2021", "mutimer2010"} <= set(keys)
    # a year of the mix is 2.24e6 cycles of invivo-walk-surrogate: V is the one-cycle run times the count
    one = hw.simulate(hw.load_activity("invivo-walk-surrogate"), hw.Parameters(cycle_period=1.235), cycles=2.24e6)
    assert data["laws"]["archard_constant"]["wear_volume_m3_per_year"] == pytest.approx(
        one.wear_volume("archard_constant"), rel=1e-9)


def test_an_unknown_mix_name_lists_the_shipped_ones(capsys):
    assert main(["daily-life", "--mix", "no-such-mix"]) == 2
    err = capsys.readouterr().err
    assert "mix = 'no-such-mix' is invalid: valid is a mix TOML file, or a shipped mix: hip-patient-walking" in err


def test_clinical_rates_are_si_and_cited():
    from hipwear.citations import reference
    from hipwear.studies.clinical import CONVENTIONAL_UHMWPE_RATES
    for rate in CONVENTIONAL_UHMWPE_RATES:
        assert 1e-5 < rate.rate < 1e-3            # m/year: 0.01 to 1 mm a year
        assert reference(rate.key).doi


def _python_only(monkeypatch):
    """The mix's geometry update on the Python core: the native core's accumulator entry taken away."""
    from hipwear.model import simulation
    simulation.native_entry("accumulator")   # installed first, then removed
    monkeypatch.setitem(simulation._NATIVE, "accumulator", None)


def _same_mix(a, b) -> None:
    assert a.laws == b.laws and a.warnings == b.warnings and a.references == b.references
    for name in b.depth:
        for law in b.laws:
            x, y = a.depth[name][law], b.depth[name][law]
            assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(y)), (name, law)
    assert len(a.history) == len(b.history)
    for h, g in zip(a.history, b.history):
        assert h["years"] == g["years"]
        for law in b.laws:
            assert h["wear_volume_m3"][law] == pytest.approx(g["wear_volume_m3"][law], rel=1e-12)


def test_the_mix_geometry_update_on_the_native_core_equals_the_python_core(monkeypatch):
    """Each activity's accumulator on the C core (hipwear.fmi.native_core.NativeCycles: the surface set
    between intervals, a cycle a call), against the Python core's WearAccumulator: every map, the
    history, the warnings and the references to 1e-12."""
    from hipwear.fmi import native_core
    if native_core.library() is None:
        pytest.skip(native_core.why() or "no native core")
    native = simulate_mix(MIX, FAST, years=2.0, update_every_years=0.5)
    _python_only(monkeypatch)
    _same_mix(native, simulate_mix(MIX, FAST, years=2.0, update_every_years=0.5))


def test_an_error_the_native_core_meets_in_a_mix_is_rerun_on_the_python_core(monkeypatch):
    from hipwear.fmi import native_core
    from hipwear.model.simulation import NativeStopped
    if native_core.library() is None:
        pytest.skip(native_core.why() or "no native core")

    def stop(self, *a):
        raise NativeStopped("a test's error")
    monkeypatch.setattr(native_core.NativeCycles, "run_cycle", stop)
    rerun = simulate_mix(MIX, FAST, years=1.0, update_every_years=0.5)
    monkeypatch.undo()
    _python_only(monkeypatch)
    _same_mix(rerun, simulate_mix(MIX, FAST, years=1.0, update_every_years=0.5))
