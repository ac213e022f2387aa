"""Cycles as a gait model walks them (#31): cut by the master, by the load's heel strikes or by the
clock, of any length one after another; the fixed clock says when the input is not periodic with it.

Physics and contracts checked: a trial of time-warped ISO strides booked per cycle equals each
stride simulated alone (the ISO load keeps its direction, so no head-centre motion couples the
strides: exact to rounding); a periodic input cut at any phase (the load's heel strikes) books the
same wear per cycle as the clock (a whole period of the same samples); totals are the sum of the
cycles; the FMU (native FMI 2 and 3, Python runtime) driven with the master's cycle_index equals
simulate_trial to 1e-9; every bad cycle input is one line."""
from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

import hipwear as hw
from hipwear.errors import HipwearWarning, ParameterError
from hipwear.model.trial import Trial, simulate_trial

from fmu_driver import Driver

STRIDES = (0.9, 1.1, 1.3, 1.0)
COARSE = dict(mesh_resolution=np.radians(4.0))   # the cycle logic is mesh-independent: a quick mesh


def warped(iso, periods=STRIDES) -> Trial:
    """ISO 14242-1 strides time-warped to the given lengths [s]: the same angles and loads, slower or faster."""
    return Trial.from_activities([replace(iso, time=iso.time * T, omega=iso.omega / T, period=T, name=f"iso x{T}")
                                  for T in periods], "warped-iso")


def quiet(fn, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", HipwearWarning)
        return fn(*a, **k)


def test_strides_of_any_length_each_booked_over_its_own_window(iso):
    trial = warped(iso)
    res = quiet(simulate_trial, trial, hw.Parameters(cycle_mode="master", **COARSE))
    assert [round(c.duration, 12) for c in res.cycles] == list(STRIDES[:3])   # the last stride has no end mark
    assert [c.start for c in res.cycles] == pytest.approx([0.0, 0.9, 2.0], abs=1e-12)
    for k, cyc in enumerate(res.cycles):
        alone = quiet(hw.simulate, trial.cycle_activity(k), hw.Parameters(**COARSE))
        for law in res.laws:
            assert cyc.wear_volume[law] == pytest.approx(alone.wear_volume(law), rel=1e-12)
            assert cyc.wear_depth_max[law] == pytest.approx(alone.wear_depth_max(law), rel=1e-12)
        assert cyc.cross_shear_mean == pytest.approx(alone.cross_shear_mean, rel=1e-12)
    for law in res.laws:   # the totals are the cycles' sum
        assert res.wear_volume(law) == pytest.approx(sum(c.wear_volume[law] for c in res.cycles), rel=1e-12)
    # a slower stride slides the same angles more slowly: the same sliding distance, and with Archard's
    # constant factor the same wear (pressure x distance), whatever the stride's length
    v = [c.wear_volume["archard_constant"] for c in res.cycles]
    assert max(v) / min(v) - 1 < 1e-9


def test_a_periodic_input_cut_at_its_heel_strikes_books_what_the_clock_books(iso):
    trial = warped(iso, (1.0,) * 5)
    clock = quiet(simulate_trial, trial, hw.Parameters(cycle_mode="period", **COARSE))
    load = quiet(simulate_trial, trial, hw.Parameters(cycle_mode="load", **COARSE))
    # the ISO cycle starts with the load rising: the detector has seen no swing yet, so the first strike
    # it finds is the second cycle's rise (in the ISO load's first 13 %), and the last cycle has no end
    assert len(clock.cycles) == 5 and len(load.cycles) == 3
    assert 1.0 < load.cycles[0].start < 1.13
    assert load.partial_time == pytest.approx(load.cycles[0].start)
    for cyc in load.cycles:
        assert cyc.duration == pytest.approx(1.0, rel=1e-12)
        for law in load.laws:
            assert cyc.wear_volume[law] == pytest.approx(clock.cycles[0].wear_volume[law], rel=1e-9)


def test_the_fixed_clock_says_when_the_gait_is_not_periodic_with_it(iso):
    slow = warped(iso, (1.1,) * 3)
    with pytest.warns(HipwearWarning, match=r"cycle_period = 1 s, but the load rises at heel strike every 1\.1 s"):
        simulate_trial(slow, hw.Parameters(cycle_mode="period", **COARSE))
    with warnings.catch_warnings():    # periodic with the clock: not a word about the period
        warnings.simplefilter("error", HipwearWarning)
        try:
            simulate_trial(warped(iso, (1.0,) * 3), hw.Parameters(cycle_mode="period", **COARSE))
        except HipwearWarning as w:
            assert "heel strike" not in str(w)


def test_the_first_partial_cycle_is_said_and_not_booked(iso):
    trial = warped(iso, (1.0,) * 3)
    late = replace(trial, cycle_starts=(0.5, 1.5, 2.5))
    with pytest.warns(HipwearWarning, match=r"the first 0\.5 s, before the first cycle start at t = 0\.5 s"):
        res = simulate_trial(late, hw.Parameters(cycle_mode="master", **COARSE))
    assert len(res.cycles) == 2 and res.partial_time == pytest.approx(0.5)


def test_bad_cycle_inputs_get_one_line(iso):
    acc = hw.WearAccumulator(hw.Parameters(cycle_mode="master", **COARSE))
    load, omega = [0, 0, 1500.0], [0.0, 1.0, 0.0]
    acc.step(0.01, load, omega, new_cycle=True)
    with pytest.raises(ParameterError, match="cycle_index.*at least two steps"):
        acc.step(0.01, load, omega, new_cycle=True)
    with pytest.raises(ParameterError, match="new_cycle"):
        acc.step(0.01, load, omega, new_cycle="yes")
    for _ in range(2):
        acc.step(40.0, load, omega)
    with pytest.raises(ParameterError, match=r"no new cycle for 120\.01 s.*is it connected"):
        acc.step(40.0, load, omega)
    acc.step(0.01, load, omega, new_cycle=True)   # the refusal changed nothing: the master can go on
    assert acc.cycles_completed == 1 and acc.last_cycle_duration == pytest.approx(80.01)
    with pytest.raises(ParameterError, match="cycle_starts"):
        simulate_trial(replace(warped(iso, (1.0,)), cycle_starts=()), hw.Parameters(cycle_mode="master"))
    idle = hw.WearAccumulator(hw.Parameters(cycle_mode="master", **COARSE))   # a cycle input that never fires
    for _ in range(3):
        idle.step(40.0, load, omega)
    said = [n for n in idle.notices if "no cycle has begun" in n]
    assert len(said) == 1 and "cycle_index has not risen from 0" in said[0] and idle.cycles_completed == 0
    with pytest.raises(ParameterError, match="none was booked"):
        quiet(simulate_trial, warped(iso, (1.0,)), hw.Parameters(cycle_mode="load", **COARSE))


# ------------------------------------------------------------------ the FMU with the master's cycle input
def drive(driver: Driver, trial: Trial) -> None:
    index = trial.cycle_index()
    dts = np.diff(trial.time)
    for k in range(trial.steps):
        driver.inputs(trial.load[k], trial.omega[k])
        driver.set("cycle_index", int(index[k]))
        assert driver.step(float(dts[k])) == 0, driver.messages[-3:]


@pytest.mark.parametrize("runtime", ["native", "python"])
def test_the_fmu_with_the_masters_cycles_equals_simulate_trial(iso, fmu_path, python_fmu_path, runtime):
    trial = warped(iso)
    prm = hw.Parameters(cycle_mode="master", **COARSE)
    ref = quiet(simulate_trial, trial, prm)
    path = fmu_path if runtime == "native" else python_fmu_path
    d = Driver(str(path), start_values={"cycle_mode": "master", "mesh_resolution": COARSE["mesh_resolution"]})
    drive(d, trial)
    assert d.get("cycles_completed") == len(ref.cycles) == 3
    assert d.get("last_cycle_duration") == pytest.approx(ref.cycles[-1].duration, rel=1e-12)
    for law in ref.laws:
        assert d.get(f"wear_volume_{law}") == pytest.approx(ref.wear_volume(law), rel=1e-9)
        assert d.get(f"wear_depth_max_{law}") == pytest.approx(ref.wear_depth_max(law), rel=1e-9)
    d.close()


def test_the_fmu_refuses_a_cycle_index_that_jumps_and_says_when_it_is_ignored(fmu_path, python_fmu_path):
    for path in (fmu_path, python_fmu_path):
        d = Driver(str(path), start_values={"cycle_mode": "master", **COARSE})
        d.inputs([0, 0, 1500.0], [0, 1.0, 0])
        d.set("cycle_index", 2)
        assert d.step(0.01) == 3
        assert "cycle_index = 2 is invalid: valid is 0 (the cycle goes on) or 1" in d.messages[-1][1]
        d.set("cycle_index", 1)
        assert d.step(0.01) == 0     # nothing changed by the refusal
        d.close()
        d = Driver(str(path), start_values=COARSE)
        d.inputs([0, 0, 1500.0], [0, 1.0, 0])
        for k in range(3):
            d.set("cycle_index", k)
            assert d.step(0.01) == 0
        said = [m for st, m in d.messages if "cycle_mode = 'period'" in m]
        assert len(said) == 1 and "ignored" in said[0]
        d.close()
        d = Driver(str(path), start_values={"cycle_mode": "master", **COARSE})   # cycle_index never connected
        d.inputs([0, 0, 1500.0], [0, 1.0, 0])
        for _ in range(3):
            assert d.step(40.0) == 0
        said = [m for st, m in d.messages if st == 1 and "no cycle has begun in" in m]
        assert len(said) == 1 and "cycle_index has not risen from 0" in said[0]
        d.close()


def test_the_fmu_warns_once_with_the_period_it_sees(iso, fmu_path, python_fmu_path):
    slow = warped(iso, (1.1,) * 3)
    for path in (fmu_path, python_fmu_path):
        d = Driver(str(path), start_values=COARSE)       # cycle_period left at its default, 1 s
        dts = np.diff(slow.time)
        for k in range(slow.steps):
            d.inputs(slow.load[k], slow.omega[k])
            assert d.step(float(dts[k])) == 0
        said = [m for st, m in d.messages if st == 1 and "heel strike every" in m]
        assert len(said) == 1 and "every 1.1 s" in said[0] and "cycle_mode = 'master'" in said[0]
        d.close()


def test_the_fmi3_fmu_with_the_masters_cycles_equals_simulate_trial(iso, fmu3_path):
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Slave
    path = str(fmu3_path)
    trial = warped(iso)
    ref = quiet(simulate_trial, trial, hw.Parameters(cycle_mode="master", **COARSE))
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="t")
    fmu.instantiate(loggingOn=True)
    fmu.setString([vr["cycle_mode"]], ["master"])
    fmu.setFloat64([vr["mesh_resolution"]], [COARSE["mesh_resolution"]])
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    index, dts, t = trial.cycle_index(), np.diff(trial.time), 0.0
    names = [vr[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")]
    for k in range(trial.steps):
        fmu.setFloat64(names, [*map(float, trial.load[k]), *map(float, trial.omega[k])])
        fmu.setInt32([vr["cycle_index"]], [int(index[k])])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=float(dts[k]))
        t += float(dts[k])
    assert fmu.getInt32([vr["cycles_completed"]])[0] == 3
    for law in ref.laws:
        assert fmu.getFloat64([vr[f"wear_volume_{law}"]])[0] == pytest.approx(ref.wear_volume(law), rel=1e-9)
        assert fmu.getFloat64([vr[f"wear_depth_max_{law}"]])[0] == pytest.approx(ref.wear_depth_max(law), rel=1e-9)
    fmu.terminate()
    fmu.freeInstance()


def test_a_trial_file_round_trips_and_bad_cycle_columns_are_one_line(iso, tmp_path):
    from hipwear.io.trials import load_trial, save_trial
    trial = warped(iso)
    path = save_trial(trial, tmp_path / "t.csv")
    back = load_trial(path)
    assert np.array_equal(back.time, trial.time) and np.array_equal(back.load, trial.load)
    assert back.cycle_starts == pytest.approx(trial.cycle_starts, abs=1e-12)
    assert np.array_equal(back.cycle_index(), trial.cycle_index())
    text = path.read_text().splitlines()
    head = next(i for i, ln in enumerate(text) if ln.startswith("time"))
    row = text[head + 5].split(",")
    row[-1] = "3"
    text[head + 5] = ",".join(row)
    (tmp_path / "bad.csv").write_text("\n".join(text) + "\n")
    with pytest.raises(hw.ActivityError, match=r"cycle_index goes from 1 to 3 at data row 5"):
        load_trial(tmp_path / "bad.csv")


def test_run_trial_prints_each_cycle_and_refuses_a_trial_without_cycles(iso, tmp_path, capsys):
    from hipwear.cli import main
    from hipwear.io.trials import save_trial
    path = save_trial(warped(iso), tmp_path / "t.csv")
    assert main(["run-trial", "--trial", str(path), "--json", str(tmp_path / "s.json")]) == 0
    out = capsys.readouterr().out
    assert "3 cycle(s) booked (cycle_mode 'master')" in out
    import json
    summary = json.loads((tmp_path / "s.json").read_text())
    assert [c["duration_s"] for c in summary["cycles"]] == pytest.approx([0.9, 1.1, 1.3])
    single = save_trial(replace(warped(iso, (1.0,)), cycle_starts=(0.0,)), tmp_path / "one.csv")
    assert main(["run-trial", "--trial", str(single)]) == 2
    assert "none was booked" in capsys.readouterr().err


def test_a_state_saved_mid_cycle_restores_the_cycle_marks(iso, fmu_path, python_fmu_path):
    """The master's cycle count and the running cycle travel with the FMU state: restored (also from
    bytes) mid-stride, the rest of the trial books what it booked the first time."""
    trial = warped(iso)
    index, dts = trial.cycle_index(), np.diff(trial.time)
    for path in (fmu_path, python_fmu_path):
        d = Driver(str(path), start_values={"cycle_mode": "master", **COARSE})
        half = 150    # inside the second stride

        def run(frm, d=d):
            for k in range(frm, trial.steps):
                d.inputs(trial.load[k], trial.omega[k])
                d.set("cycle_index", int(index[k]))
                assert d.step(float(dts[k])) == 0, d.messages[-2:]
            return [d.get(n) for n in ("cycles_completed", "last_cycle_duration", "wear_volume_liu_cross_shear")]
        for k in range(half):
            d.inputs(trial.load[k], trial.omega[k])
            d.set("cycle_index", int(index[k]))
            assert d.step(float(dts[k])) == 0
        st = d.fmu.getFMUstate()
        blob = d.fmu.serializeFMUstate(st)
        t_saved = d.t
        first = run(half)
        d.fmu.setFMUstate(st)
        d.t = t_saved
        assert run(half) == first
        d.fmu.setFMUstate(d.fmu.deSerializeFMUstate(blob))
        d.t = t_saved
        assert run(half) == first and first[0] == 3
        d.close()


def test_a_python_runtime_state_carries_a_checksum_over_all_it_holds():
    """#32, item 5: the state codec's header holds a SHA-256 over the tree and every array; a state whose
    array or tree was changed (its header kept) is refused with a line, before anything is rebuilt."""
    import io
    from hipwear.errors import StateFormatError
    from hipwear.io.state_codec import decode, encode
    blob = encode({"x": np.arange(4.0), "n": 3}, {"model": "t"})
    header, tree = decode(blob)
    assert tree["n"] == 3 and np.array_equal(tree["x"], np.arange(4.0)) and len(header["digest"]) == 64
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        members = {k: z[k] for k in z.files}
    for change in ("array", "tree"):
        forged = dict(members)
        if change == "array":
            forged["a0"] = members["a0"] + 1.0
        else:
            forged["tree"] = np.frombuffer(members["tree"].tobytes().replace(b"3", b"4"), dtype=np.uint8)
        buf = io.BytesIO()
        np.savez(buf, **forged)
        with pytest.raises(StateFormatError, match="checksum does not match"):
            decode(buf.getvalue())


@pytest.mark.parametrize("mode", ["master", "load"])
def test_one_periodic_activity_refuses_the_trial_modes_with_a_line(iso, mode, tmp_path, capsys):
    """simulate (and run, mixes, long-term runs over it) cuts one periodic activity by its period; a
    trial's modes are refused with one line that names where they belong, never an internal error."""
    with pytest.raises(ParameterError, match=r"cycle_mode = '\w+' is invalid: valid is 'period' .*simulate_trial"):
        hw.simulate(iso, hw.Parameters(cycle_mode=mode))
    from hipwear.cli import main
    cfg = tmp_path / "run.toml"
    cfg.write_text(f'[parameters]\ncycle_mode = "{mode}"\n')
    assert main(["run", "--activity", "iso14242-1", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    assert "cycle_mode" in err and "Traceback" not in err
