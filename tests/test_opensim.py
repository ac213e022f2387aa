import numpy as np
import pytest

import hipwear as hw
from hipwear.cli import main
from hipwear.io.opensim import (OPENSIM_TO_HIPWEAR, detect_cycle, detect_heel_strikes, import_opensim,
                             read_storage)

from conftest import OPENSIM_DATA as DATA

REACTION = DATA / "subject01_walk1_JointReaction_pelvis.sto"
COORDS = DATA / "subject01_walk1_Kinematics.sto"
HEEL_STRIKES = (0.6183, 1.8533)  # from the data's README


@pytest.fixture(scope="module")
def walk():
    return import_opensim(REACTION, COORDS, "right", cycle=HEEL_STRIKES)


def test_reads_storage_headers_and_units():
    k = read_storage(COORDS)
    assert k.in_degrees and k.data.shape[0] == 1500 and "hip_flexion_r" in k.columns
    r = read_storage(REACTION)
    assert not r.in_degrees and r.time[0] == pytest.approx(0.5)


def test_frame_map_is_a_proper_rotation():
    assert np.linalg.det(OPENSIM_TO_HIPWEAR) == pytest.approx(1.0)
    # OpenSim superior (+y) -> hipwear +z; OpenSim right (+z) -> hipwear -y (y is left)
    np.testing.assert_array_equal(OPENSIM_TO_HIPWEAR @ [0, 1, 0], [0, 0, 1])
    np.testing.assert_array_equal(OPENSIM_TO_HIPWEAR @ [0, 0, 1], [0, -1, 0])


def test_load_is_minus_the_force_on_the_femur_in_hipwear_frame(walk):
    r = read_storage(REACTION)
    t0, t1 = HEEL_STRIKES
    f = np.column_stack([np.interp(t0, r.time, r.column(f"hip_r_on_femur_r_in_pelvis_f{c}")) for c in "xyz"])[0]
    # first sample is the cycle start (drift removal leaves it untouched)
    np.testing.assert_allclose(walk.load[0], OPENSIM_TO_HIPWEAR @ (-f), rtol=1e-12)
    # the head pushes the cup superiorly, and medially: towards +y (left) for a right hip
    peak = walk.load[np.argmax(np.linalg.norm(walk.load, axis=1))]
    assert peak[2] > 0.7 * np.linalg.norm(peak) and peak[1] > 0
    assert walk.side == "right" and walk.period == pytest.approx(1.235)


def test_angular_velocity_integrates_back_to_the_hip_angles(walk):
    # flexion rate about the hip's flexion axis: for small adduction/rotation omega_y ~ -d(flexion)/dt
    k = read_storage(COORDS)
    t0, t1 = HEEL_STRIKES
    grid = t0 + walk.time
    flex = np.radians(np.interp(grid, k.time, k.column("hip_flexion_r")))
    dflex = np.gradient(flex, walk.time)
    # correlate: omega_y is minus the flexion rate (flexion is about the subject's right, -y)
    c = np.corrcoef(walk.omega[:, 1], -dflex)[0, 1]
    assert c > 0.98
    # total flexion excursion recovered by integrating -omega_y over the stance-to-swing half
    i = int(np.argmax(flex)), int(np.argmin(flex))
    a, b = sorted(i)
    integral = -np.sum(walk.omega[a:b, 1]) * (walk.period / walk.size)
    assert integral == pytest.approx(flex[b] - flex[a], rel=0.1)


def test_cycle_is_periodic_and_runs(walk):
    # no jump from the last sample to the first beyond the sample-to-sample variation
    steps = np.linalg.norm(np.diff(walk.load, axis=0), axis=1)
    assert np.linalg.norm(walk.load[0] - walk.load[-1]) < 3 * steps.max()
    res = hw.simulate(walk, hw.Parameters(side="right", cycle_period=walk.period), cycles=1e6)
    assert res.wear_volume("liu_cross_shear") > 0
    # a left hip with the mirrored walk wears the same
    left = hw.simulate(walk, hw.Parameters(side="left", cycle_period=walk.period), cycles=1e6)
    assert left.wear_volume("liu_cross_shear") == pytest.approx(res.wear_volume("liu_cross_shear"), rel=1e-12)


def test_heel_strike_detection_close_to_the_given_ones():
    hs = detect_heel_strikes(read_storage(COORDS), "right")
    assert len(hs) == 2
    for got, want in zip(hs, HEEL_STRIKES):
        assert abs(got - want) < 0.04
    t0, t1 = detect_cycle(read_storage(COORDS), "right")
    assert t1 - t0 == pytest.approx(HEEL_STRIKES[1] - HEEL_STRIKES[0], abs=0.01)


def test_shipped_opensim_activity_is_what_the_importer_makes():
    shipped = hw.load_activity("opensim-gait2392-walk")
    assert "CC BY 3.0" in shipped.meta["license"]
    ref = import_opensim(REACTION, COORDS, "right", cycle=HEEL_STRIKES)
    np.testing.assert_allclose(shipped.load, ref.load, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(shipped.omega, ref.omega, rtol=1e-12, atol=1e-12)


def test_cli_import(tmp_path, capsys):
    out = tmp_path / "walk.csv"
    assert main(["import-opensim", "--reaction", str(REACTION), "--coordinates", str(COORDS), "--side", "right",
                 "--output", str(out)]) == 0
    act = hw.load_activity(out)
    assert act.side == "right" and act.size == 100
    assert act.period == pytest.approx(1.823 - 0.592, abs=1e-9)


def test_import_errors_are_clear(tmp_path):
    bad = tmp_path / "r.sto"
    bad.write_text("x\nendheader\ntime\tfoo\n0\t1\n1\t2\n")
    with pytest.raises(hw.ActivityError, match="hip_r_on_femur_r_in_pelvis_fx.*express_in_frame pelvis"):
        import_opensim(bad, COORDS, "right", cycle=HEEL_STRIKES)
    coords = tmp_path / "c.mot"
    coords.write_text("Coordinates\ninDegrees=yes\nendheader\ntime\tknee_angle_r\n0\t1\n1\t2\n")
    with pytest.raises(hw.ActivityError, match="no column 'hip_flexion_r'"):
        import_opensim(REACTION, coords, "right", cycle=HEEL_STRIKES)
    with pytest.raises(hw.ActivityError, match="outside the data's time range"):
        import_opensim(REACTION, COORDS, "right", cycle=(0.1, 1.3))
    with pytest.raises(hw.ActivityError, match="endheader"):
        p = tmp_path / "n.sto"
        p.write_text("time\n0\n")
        read_storage(p)
    # the left hip of the same trial imports too (both hips are in the files)
    assert import_opensim(REACTION, COORDS, "left", cycle=HEEL_STRIKES).side == "left"


def _needs_opensim():
    import importlib.util
    if importlib.util.find_spec("opensim") is None:  # found without importing it into this process
        pytest.skip("the opensim package is not installed")


def _through_opensim(code: str, tmp_path):
    """Run `code` in a fresh interpreter: the opensim package's C++ libraries and libcosim's, loaded
    in one process, have aborted it at exit (glibc heap corruption during static teardown)."""
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]


@pytest.mark.parametrize("path", [REACTION, COORDS])
def test_reading_through_the_opensim_api_gives_the_same_tables(path, tmp_path):
    _needs_opensim()
    _through_opensim(f"""
import json, numpy as np
from hipwear.io.opensim import read_storage_opensim
a = read_storage_opensim({str(path)!r})
np.save("data.npy", a.data)
json.dump({{"columns": a.columns, "in_degrees": a.in_degrees}}, open("meta.json", "w"))
""", tmp_path)
    import json
    meta = json.loads((tmp_path / "meta.json").read_text())
    b = read_storage(path)
    assert meta["columns"] == b.columns and meta["in_degrees"] == b.in_degrees
    np.testing.assert_allclose(np.load(tmp_path / "data.npy"), b.data, rtol=1e-12, atol=1e-12)


def test_import_through_the_opensim_api_equals_the_builtin_reader(tmp_path):
    _needs_opensim()
    _through_opensim(f"""
import numpy as np
from hipwear.io.opensim import import_opensim
a = import_opensim({str(REACTION)!r}, {str(COORDS)!r}, "right", cycle={HEEL_STRIKES!r}, reader="opensim")
np.save("load.npy", a.load)
np.save("omega.npy", a.omega)
""", tmp_path)
    b = import_opensim(REACTION, COORDS, "right", cycle=HEEL_STRIKES)
    np.testing.assert_allclose(np.load(tmp_path / "load.npy"), b.load, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(np.load(tmp_path / "omega.npy"), b.omega, rtol=1e-12, atol=1e-12)
